"""The campaigns re-run at protocol version 6 against their originals, for docs/dem.md.

``python scripts/rerun_tables.py [--docs docs/dem.md]``: prints the block, or with ``--docs`` writes
it between the ``dry-rerun`` markers of that file. Read from the committed points of each campaign
whose plan names a re-run (``superseded_by``), by :func:`granmix.dem.rerun.rerun_comparison`.
"""

from __future__ import annotations

import sys
from pathlib import Path

from granmix.dem.plan import load_plan
from granmix.dem.rerun import rerun_comparison

ROOT = Path(__file__).resolve().parent.parent
CAMPAIGNS = ROOT / "campaigns"


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.2f}"


def rerun_text(campaigns: Path = CAMPAIGNS) -> str:
    """A table: per re-run campaign, points re-run, the median new/old standard error, the RMS shift."""
    rows = []
    for plan_file in sorted(campaigns.glob("*/campaign.json")):
        if not load_plan(plan_file.parent).get("superseded_by"):
            continue
        c = rerun_comparison(plan_file.parent)
        if c is None:
            continue
        med, rms = c.get("median_sem_ratio", {}), c.get("rms_shift_z", {})
        rows.append(
            f"| `{plan_file.parent.name}` | `{c['rerun']}` | {c['n_rerun']} of {c['n_points']} | "
            f"{c.get('n_steady_in_both', 0)} | {_num(med.get('tau_star'))} | {_num(med.get('p_star'))} | "
            f"{_num(rms.get('tau_star'))} | {_num(rms.get('p_star'))} |"
        )
    if not rows:
        return "No campaign has a re-run yet."
    head = (
        "| campaign | re-run | points re-run | steady in both runs | new / old sem, `tau*` (median) | "
        "new / old sem, `p*` | RMS shift, `tau*` (combined se) | RMS shift, `p*` |\n"
        "|---|---|---|---|---|---|---|---|\n"
    )
    return (
        head
        + "\n".join(rows)
        + "\n\nThe shipped datasets carry each finished re-run point in place of the original (`sem_method` "
        "`acf`), and the original elsewhere (`blocks-1tau`). The two runs of a state are independent "
        "trajectories: with honest errors the RMS of their shift in combined standard errors is about 1, "
        "and the old half of each combination is too small."
    )


def main() -> None:
    if "--docs" in sys.argv:
        doc = Path(sys.argv[sys.argv.index("--docs") + 1])
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from doc_blocks import replace_block

        replace_block(doc, "dry-rerun", "\n" + rerun_text() + "\n")
    else:
        print(rerun_text())


if __name__ == "__main__":
    main()
