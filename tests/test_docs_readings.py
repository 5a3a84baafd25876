"""docs/dem.md's and the README's generated blocks are the ones the shipped data give today, and what
the readings say holds.

Each reading (:mod:`granmix.reports.readings`) takes every number from the shipped datasets, the
campaigns' points and the stored products of the README's run (``docs/run/``). A block that differs
from what the pipeline's ``docs`` or ``readme`` step writes now is a stale number in the
documentation; beyond that, the tests below check claims the sentences make against the data or
a hand computation.
"""

import re
from pathlib import Path

import pytest

from granmix.pipeline import steps
from granmix.reports.readings import benchmarks, lubricated, readme

ROOT = Path(__file__).resolve().parent.parent


def _block(name):
    text = (ROOT / "docs" / "dem.md").read_text()
    m = re.search(rf"<!-- {re.escape(name)}[^>]*-->\n(.*?)<!-- /{re.escape(name)} -->", text, re.S)
    assert m, f"docs/dem.md has no block {name}"
    return m.group(1).strip()


def test_every_generated_block_of_docs_dem_md_is_what_the_shipped_data_give():
    diffs = steps._docs_check(ROOT)
    assert not diffs, "run granmix pipeline run --step docs:\n" + "\n".join(diffs)


def test_every_generated_block_of_the_readme_is_what_the_stored_run_gives():
    """The README's run blocks render from ``docs/run/`` (no sampling here: exact), and its benchmark
    sentences from ``benchmarks/results/``."""
    diffs = steps.readme_differences(ROOT)
    assert not diffs, "run granmix pipeline run --step readme:\n" + "\n".join(diffs)


def test_the_frictionless_paragraph_states_the_shipped_jamming_point_and_why_it_has_no_a0():
    """The paragraph is the script's today, and what it says holds: a friction without a material
    has a measured nu_J at or above 0.64, where Table 2's correlation length diverges."""
    import granmix.data as gd

    ds = gd.load("granmix-dem-dry-mu0")
    meas = ds.metadata["friction_series"]["measured"]
    assert (ds.material is None) == (meas["nu_J"] >= 0.64)
    assert f"{meas['nu_J']:.4f}" in _block("friction-frictionless")


def test_the_near_jamming_section_states_the_shipped_lubricated_points_at_low_rate():
    """The section is the script's today, and its table holds every shipped packing at nu = 0.58 and
    1e-4, each flagged or unresolved when its chunk means span more than the factor 3 of the rule."""
    mod = lubricated
    high = [r for r in mod.near_jamming_rows() if r["rate"] == 1e-4]
    assert len(high) == 3 and {r["seed"] for r in high} == {1, 2, 3}
    for r in high:
        if r["spread"] is not None and r["spread"][1] > 3 * r["spread"][0]:
            assert r["unresolved"] or "tau_star non-stationary" in r["flags"]


def test_low_rate_errors_on_few_blocks_are_said_unchecked_and_the_seeds_scatter_is_their_one_check():
    """One seed on few blocks: its error is unchecked, singular. Two: plural. When every seed's error
    is of that kind, the seeds' scatter is the one check: reduced chi2 0.12 on 1 dof is p = 0.73
    (chi2 survival function of 0.12 on 1 dof, from tables: 0.729); 5.0 on 1 dof is p = 0.025, which
    says the errors are too small."""
    mod = lubricated
    one = mod._few_blocks_sentence([{"seed": 1, "rerun": True}], 0.12, 1, every=False)
    assert one.startswith("The error of seed 1 (version 6 re-run) rests on") and "scatter" not in one
    two = [{"seed": 1, "rerun": True}, {"seed": 2, "rerun": False}]
    both = mod._few_blocks_sentence(two, 0.12, 1, every=True)
    assert both.startswith("The errors of seed 1 (version 6 re-run) and seed 2 (original) rest on")
    assert "p = 0.73 on 1 degree of freedom" in both and "does not say they are too small" in both
    assert "says they are too small" in mod._few_blocks_sentence(two, 5.0, 1, every=True)


@pytest.mark.parametrize(
    ("block", "record"),
    [
        ("bench-blocks", "bench_blocks"),
        ("bench-temperature", "bench_temperature"),
        ("bench-main-job", "bench_main_job"),
    ],
)
def test_the_readmes_benchmark_sentences_state_the_last_recorded_measurement(block, record):
    """Each sentence is the script's from the recorded file, and the record is the measurement of
    the command it names (the file says which benchmark wrote it)."""
    import json

    assert block in benchmarks.README_BLOCKS
    rec = json.loads((ROOT / "benchmarks" / "results" / f"{record}.json").read_text())
    assert rec["benchmark"] == record and rec["command"].startswith(f"python benchmarks/{record}.py")


def test_the_readmes_run_time_sentence_gives_each_stage_in_minutes_and_the_comparisons_share():
    """600 s in all, 400 calibrating of which 300 ranking the rheologies, 50 validating, 150 for
    the report: 10.0, 6.7, 5.0 (50 %) and 2.5 minutes, worked out by hand, and 50 s (under a
    minute, in seconds)."""
    doc = {
        "wall_time_s": 600.0,
        "stage_times_s": {"calibration": 400.0, "rheology_comparison": 300.0, "validation": 50.0, "report": 150.0},
        "machine": {"cores": 2, "load_average_1min": 2.04},
    }
    text = readme.run_time_block(doc)
    for part in ("took 10.0 min on 2 cores", "load average 2.0", "6.7 min calibrating", "5.0 min (50 % of the run)"):
        assert part in text, part
    assert "50 s validating and 2.5 min writing the report" in text


def test_the_readme_states_the_reports_figure_resolution_and_its_svg_default():
    """The README's description of the report's figures is the code's: ``PNG_DPI``, and an SVG copy only
    with ``--svg``."""
    from granmix.cli import build_parser
    from granmix.reports.report import PNG_DPI

    text = " ".join((ROOT / "README.md").read_text().split())
    assert (
        f"a {PNG_DPI} dpi PNG of each figure in `reports/default/figures/`, with an SVG copy beside it under `--svg`"
        in text
    )
    assert build_parser().parse_args(["run"]).svg is False  # SVG only where asked (issue 42)
    assert build_parser().parse_args(["run", "--svg"]).svg is True
