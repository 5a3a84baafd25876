"""The docs blocks of the corrected lubrication: the box-shape check and the correction campaigns.

``granmix.reports.readings.lubrication_fix [--docs docs/dem.md]``: from
``campaigns/checks/box-shape-nu0.50-St5.json`` and ``campaigns/*-v7`` (their plans and results).
"""

from __future__ import annotations

from granmix._repository import ROOT
from granmix.analysis.lubrication_fix import ST5_KEY, box_shape_markdown, box_shape_summary, correction_markdown
from granmix.dem.rerun import correction_comparison

BOX = ROOT / "campaigns" / "checks" / "box-shape-nu0.50-St5.json"
CORRECTIONS = ("viscous-v7", "suspension-v7", "ceta-v7")


def box_block() -> str:
    """The box-shape check of the corrected lubrication, as Markdown."""
    return box_shape_markdown(box_shape_summary(BOX))


def corrections_block() -> str:
    """The table of the correction campaigns against the runs they replace."""
    comps = {c: correction_comparison(ROOT / "campaigns" / c) for c in CORRECTIONS}
    return correction_markdown(comps, highlight=("viscous-v7", ST5_KEY))


#: the blocks of ``docs/dem.md`` this module writes: marker name -> the function making its Markdown
DOCS_BLOCKS = {"lubrication-box-shape": box_block, "lubrication-corrections": corrections_block}
