"""The campaigns re-run at protocol version 6 against their originals, for docs/dem.md.

``python scripts/rerun_tables.py [--docs docs/dem.md]``: prints the block, or with ``--docs`` writes
it between the ``dry-rerun`` markers of that file. For each campaign whose plan names a re-run
(``superseded_by``), from the comparisons the shipped datasets carry (``provenance.rerun``, written
by :func:`granmix.dem.rerun.rerun_comparison` when the dataset was collected).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import granmix.data as gd
from granmix.dem.plan import load_plan

ROOT = Path(__file__).resolve().parent.parent
CAMPAIGNS = ROOT / "campaigns"


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.2f}"


def shipped_rerun_states() -> dict[str, dict[str, dict]]:
    """``{re-run name: {point key: state}}`` from the ``provenance.rerun`` of every shipped dataset.

    Read from the datasets, not the campaigns: the table then describes the points shipped, even
    while a re-run writes new ones.
    """
    out: dict[str, dict[str, dict]] = {}
    for info in gd.list_datasets():
        did = info["id"] if isinstance(info, dict) else info
        rerun = (gd.load(did).metadata.get("provenance") or {}).get("rerun")
        if rerun:
            out.setdefault(rerun["rerun"], {}).update({s["key"]: s for s in rerun.get("states", [])})
    return out


def rerun_text(campaigns: Path = CAMPAIGNS) -> str:
    """A table: per re-run campaign, points re-run, the median new/old standard error, the RMS shift."""
    shipped = shipped_rerun_states()
    rows = []
    for plan_file in sorted(campaigns.glob("*/campaign.json")):
        plan = load_plan(plan_file.parent)
        if not plan.get("superseded_by"):
            continue
        states = list(shipped.get(plan["superseded_by"], {}).values())
        steady = [s for s in states if s["steady_in_both"]]
        independent = [s for s in steady if not s.get("same_trajectory")]

        def med(q: str) -> float | None:
            return float(np.median([s[f"{q}_sem_ratio"] for s in steady])) if steady else None

        def rms(q: str) -> float | None:
            return float(np.sqrt(np.mean([s[f"{q}_shift_z"] ** 2 for s in independent]))) if independent else None

        rows.append(
            f"| `{plan_file.parent.name}` | `{plan['superseded_by']}` | {len(states)} of {len(plan['points'])} | "
            f"{len(steady)} | {len(independent)} | {_num(med('tau_star'))} | {_num(med('p_star'))} | "
            f"{_num(rms('tau_star'))} | {_num(rms('p_star'))} |"
        )
    if not rows:
        return "No campaign has a re-run yet."
    head = (
        "| campaign | re-run | points re-run and shipped | steady in both runs | of them independent trajectories | "
        "new / old sem, `tau*` (median) | new / old sem, `p*` | RMS shift, `tau*` (combined se) | RMS shift, `p*` |\n"
        "|---|---|---|---|---|---|---|---|---|\n"
    )
    return (
        head
        + "\n".join(rows)
        + "\n\nThe shipped datasets carry each finished re-run point in place of the original (`sem_method` "
        "`acf`), and the original elsewhere (`blocks-1tau`). The two runs of a state are independent "
        "trajectories where the deck's dynamics changed between the versions (1, 2 and 4 to 6): with honest "
        "errors the RMS of their shift in combined standard errors is about 1, and the old half of each "
        "combination is too small. A version 5 point re-run at version 6 (which adds outputs only) repeats "
        "its trajectory bit for bit: the ratio of its errors is the two rules on one series, and its shift "
        "(zero) is left out of the RMS."
    )


def main() -> int:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from doc_blocks import write_or_print

    return write_or_print({"dry-rerun": rerun_text})


if __name__ == "__main__":
    raise SystemExit(main())
