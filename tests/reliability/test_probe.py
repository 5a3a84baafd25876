"""every case of the bad-input probe (``python -m tests.reliability.probe``) is a clear refusal.

Each case is a command line on files it writes (a WebPlotDigitizer project, a config, a dataset
folder, a campaign plan, a damaged results folder); a clear refusal exits 2 with one line that
names what was wrong, a checker (``data validate``) exits 1 naming it, and nothing the program did
not write is lost. Cases that must succeed (an extreme but valid input, a string flag WPD allows)
check their output instead.
"""

import pytest

from tests.reliability.probe import CASES, run_case


@pytest.mark.parametrize("case", CASES, ids=[f"{c.group}-{c.name}" for c in CASES])
def test_bad_input_is_refused_clearly_and_loses_nothing(case, tmp_path):
    outcome, detail = run_case(case, tmp_path)
    assert outcome == "clear", f"{case.name}: {outcome}: {detail}"


def test_the_probe_covers_every_class_of_the_issue_that_a_command_line_can_reach():
    """Classes 3-5 (kills, checkpoints, locks), 7 and 13 are process faults: test_dem_safety and test_outputs."""
    assert {c.group for c in CASES} >= {1, 2, 6, 8, 9, 10, 11, 12}
    assert len(CASES) >= 100


from tests.reliability.probe_second_pass import SECOND_PASS  # noqa: E402


@pytest.mark.parametrize("case", SECOND_PASS, ids=[f"24.{c.group}-{c.name}" for c in SECOND_PASS])
def test_the_second_pass_examples_are_refused_clearly_and_lose_nothing(case, tmp_path):
    outcome, detail = run_case(case, tmp_path)
    assert outcome == "clear", f"{case.name}: {outcome}: {detail}"


def test_the_second_pass_replays_every_class_a_command_line_can_reach():
    """Classes 3 and 4 (the one-step block, a LAMMPS that dies or hangs) need lmp: test_second_pass."""
    assert {c.group for c in SECOND_PASS} == {1, 2, 5, 6, 7, 8}
