"""Plan the re-run of the dry campaign at protocol version 6 (``campaigns/dry-v6``): its errors by the current rule.

``python scripts/plan_dry_rerun.py``; then ``granmix dem run campaigns/dry-v6``. Re-running it adds
nothing already planned.

Why: the points of ``campaigns/dry`` (protocol versions 1, 2 and 5) were reduced before the
standard errors came from ``emcee.autocorr.integrated_time`` with batch means over blocks of at
least five autocorrelation times, and their series were not kept, so they cannot be reduced
again (``docs/dem.md``, "Standard errors"). The same states (concentration, rate, seed, size,
strains, time step) run again at version 6: the drift at segment boundaries fixed (version 5),
the contact overlaps and the stress by channel recorded, and the series kept in ``work/`` for a
later reduction. A separate campaign, because a point's key does not hold its version: the
re-run and the original would share a result file. Nothing of ``campaigns/dry`` is changed; the
``dry`` pipeline step keeps shipping it until the re-run is complete and the switch is made.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from granmix.dem.plan import load_plan, plan_campaign
from granmix.dem.protocols import StatePoint

ROOT = Path(__file__).resolve().parent.parent
SOURCE = ROOT / "campaigns" / "dry"
FOLDER = ROOT / "campaigns" / "dry-v6"
VERSION = 6


def rerun_points() -> list[StatePoint]:
    """Every point of the dry campaign, at protocol version 6."""
    return [replace(StatePoint(**p), protocol_version=VERSION) for p in load_plan(SOURCE)["points"]]


def main() -> None:
    if (FOLDER / "campaign.json").exists():
        load_plan(FOLDER)
    plan = load_plan(SOURCE)
    path = plan_campaign(FOLDER, rerun_points(), name="dry-v6", time_limit_s=plan.get("time_limit_s"))
    print(f"{path}: planned {len(rerun_points())} points; cheapest first")


if __name__ == "__main__":
    main()
