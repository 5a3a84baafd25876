"""The docs blocks of the corrected lubrication: the box-shape check and the correction campaigns.

``python scripts/lubrication_fix_tables.py [--docs docs/dem.md]``: from
``campaigns/checks/box-shape-nu0.50-St5.json`` and ``campaigns/*-v7`` (their plans and results).
"""

from __future__ import annotations

from pathlib import Path

from doc_blocks import write_or_print

from granmix.analysis.lubrication_fix import ST5_KEY, box_shape_markdown, box_shape_summary, correction_markdown
from granmix.dem.rerun import correction_comparison

ROOT = Path(__file__).resolve().parents[1]
BOX = ROOT / "campaigns" / "checks" / "box-shape-nu0.50-St5.json"
CORRECTIONS = ("viscous-v7", "suspension-v7", "ceta-v7")


def box_block() -> str:
    return box_shape_markdown(box_shape_summary(BOX))


def corrections_block() -> str:
    comps = {c: correction_comparison(ROOT / "campaigns" / c) for c in CORRECTIONS}
    return correction_markdown(comps, highlight=("viscous-v7", ST5_KEY))


if __name__ == "__main__":
    raise SystemExit(write_or_print({"lubrication-box-shape": box_block, "lubrication-corrections": corrections_block}))
