"""What our DEM data say about the corrected lubrication (data checks: nothing is fitted).

The law that must hold if the lubrication is right: spheres carried by the flow turn with its
vorticity, and the liquid's excess stress over the dry partner does not depend on the box height
(the control varied: ``L_y`` from 5 to 20, at fixed ``nu = 0.5``, ``St = 5``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from granmix._errors import GranmixError
from granmix.analysis.lubrication_fix import SPIN_TOLERANCE, box_shape_markdown, box_shape_summary

ROOT = Path(__file__).resolve().parents[2]
BOX = ROOT / "campaigns" / "checks" / "box-shape-nu0.50-St5.json"


def test_corrected_spheres_turn_with_the_flow_and_the_excess_does_not_depend_on_the_box_height():
    runs = json.loads(BOX.read_text())["runs"]
    for ly in (5, 20):
        assert abs(runs[f"corrected_Ly{ly}"]["spin_ratio"] - 1) <= SPIN_TOLERANCE
        assert runs[f"corrected_Ly{ly}"]["lammps_patch"] and not runs[f"corrected_Ly{ly}"]["stock_lubrication"]
    ex = {ly: runs[f"corrected_Ly{ly}"]["tau_star"] - runs[f"dry_Ly{ly}"]["tau_star"] for ly in (5, 20)}
    se = {
        ly: math.hypot(runs[f"corrected_Ly{ly}"]["tau_star_sem"], runs[f"dry_Ly{ly}"]["tau_star_sem"]) for ly in (5, 20)
    }
    assert abs(ex[20] - ex[5]) <= 2 * math.hypot(se[5], se[20])
    s = box_shape_summary(BOX)
    assert s["failed"] is None and s["excess_shift_z"]["corrected"] == pytest.approx(
        (ex[20] - ex[5]) / math.hypot(se[5], se[20])
    )


def test_the_stock_style_fails_the_same_check_on_the_same_state():
    s = box_shape_summary(BOX)
    lo, hi = s["spin_ratio"]["stock"]
    assert lo > 1 + SPIN_TOLERANCE and hi / lo == pytest.approx(20 / 5, rel=0.1)  # spin grows as L_y
    assert abs(s["excess_shift_z"]["stock"]) > 2


def test_a_failing_check_says_which_law_failed_and_that_the_deck_failed(tmp_path):
    runs = json.loads(BOX.read_text())["runs"]
    runs["corrected_Ly20"] = dict(runs["corrected_Ly20"], spin_ratio=1.5)
    bad = tmp_path / "box.json"
    bad.write_text(json.dumps({"runs": runs}))
    s = box_shape_summary(bad)
    assert "do not turn with the flow" in s["failed"] and "LAMMPS deck" in s["failed"]
    assert "fail the check" in box_shape_markdown(s)
    bad.write_text("{")
    with pytest.raises(GranmixError, match="not a box-shape check file"):
        box_shape_summary(bad)


def _block(doc: str, name: str) -> str:
    start = doc.index("-->", doc.index(f"<!-- {name}")) + 3
    return doc[start : doc.index(f"<!-- /{name} -->")].strip()


def test_the_docs_blocks_of_the_correction_are_rendered_from_the_stored_runs():
    """A correction point committed without its docs rebuilt fails here (run
    ``python granmix.reports.readings.lubrication_fix (granmix pipeline run --step docs)``)."""
    from granmix.analysis.lubrication_fix import ST5_KEY, correction_markdown
    from granmix.dem.rerun import correction_comparison

    doc = (ROOT / "docs" / "dem.md").read_text()
    assert _block(doc, "lubrication-box-shape") == box_shape_markdown(box_shape_summary(BOX))
    comps = {c: correction_comparison(ROOT / "campaigns" / c) for c in ("viscous-v7", "suspension-v7", "ceta-v7")}
    assert _block(doc, "lubrication-corrections") == correction_markdown(comps, highlight=("viscous-v7", ST5_KEY))
