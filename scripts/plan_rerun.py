"""Plan the re-run of a campaign at protocol version 6 (``campaigns/<name>-v6``): its errors by the current rule.

``python scripts/plan_rerun.py campaigns/dry [campaigns/suspension ...]``; then
``granmix dem run campaigns/<name>-v6``. Planning again adds nothing already planned.

Why: the points of the campaigns run before protocol version 6 were reduced before the standard
errors came from ``emcee.autocorr.integrated_time`` with batch means over blocks of at least five
autocorrelation times, and their series were not kept, so they cannot be reduced again
(``docs/dem.md``, "Standard errors"). The same states (concentration, rate, seed, size, strains,
time step) run again at version 6: the drift at segment boundaries fixed (version 5), the contact
overlaps and the stress by channel recorded, and the series kept in ``work/``. The original's plan
gains ``superseded_by``; from then on each of its points the re-run has finished is shipped with
the re-run's result (:mod:`granmix.dem.rerun`), and nothing else of the original changes.
"""

from __future__ import annotations

from pathlib import Path

from granmix.dem.plan import load_plan
from granmix.dem.rerun import RERUN_VERSION, plan_rerun


def main(argv: list[str] | None = None) -> int:
    import argparse

    ap = argparse.ArgumentParser(description="plan a re-run of campaigns at the current re-run protocol version")
    ap.add_argument("campaigns", nargs="+", type=Path, metavar="CAMPAIGN_FOLDER")
    for source in ap.parse_args(argv).campaigns:
        path = plan_rerun(source, RERUN_VERSION)
        n = len(load_plan(path.parent)["points"])
        print(f"{path}: {n} points of {source} at protocol version {RERUN_VERSION}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
