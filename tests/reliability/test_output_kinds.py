"""Outputs know their kind: a command replaces only its own kind of output, never what it reads, never the
shipped data, and never a folder holding files granmix did not write there."""

import shutil

import pytest

from granmix.cli import main
from granmix.data.registry import SHIPPED


def _refused(argv, capsys, *words):
    code = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    for w in words:
        assert w in err[0], err[0]


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("r") / "res"
    assert main(["--quiet", "calibrate", "--out", str(out), "--no-sampling"]) == 0
    return out


def _snapshot(folder):
    return {p.relative_to(folder): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def test_a_report_over_the_results_it_reads_is_refused_and_the_results_stay(results, capsys):
    before = _snapshot(results)
    _refused(["report", str(results), "--out", str(results)], capsys, "which this command reads")
    assert _snapshot(results) == before


def test_a_run_whose_results_and_report_are_one_folder_is_refused(tmp_path, capsys):
    _refused(
        ["run", "--results", str(tmp_path / "x"), "--out", str(tmp_path / "x")], capsys, "which this command reads"
    )


def test_a_calibration_does_not_replace_a_dataset_nor_write_into_the_shipped_data(tmp_path, capsys):
    ds = tmp_path / "granmix-dem-dry"
    shutil.copytree(SHIPPED / "granmix-dem-dry", ds)
    before = _snapshot(ds)
    _refused(["calibrate", "--out", str(ds), "--no-sampling"], capsys, "holds granmix's dataset, not a calibration")
    assert _snapshot(ds) == before
    _refused(
        ["calibrate", "--out", str(SHIPPED / "granmix-dem-dry"), "--no-sampling", "--force"], capsys, "shipped data"
    )


def test_files_a_user_added_inside_a_results_folder_are_not_deleted_with_it(results, tmp_path, capsys):
    mine = tmp_path / "res"
    shutil.copytree(results, mine)
    (mine / "my_notes.txt").write_text("what I saw")
    _refused(["calibrate", "--out", str(mine), "--no-sampling"], capsys, "my_notes.txt", "did not write")
    assert (mine / "my_notes.txt").read_text() == "what I saw"


def test_an_import_does_not_replace_a_results_folder(results, tmp_path, capsys):
    from tests.reliability.probe import WPD

    wpd = tmp_path / "p.json"
    wpd.write_text(__import__("json").dumps(WPD))
    shutil.copytree(results, tmp_path / "out" / "res")
    before = _snapshot(tmp_path / "out" / "res")
    code = main(
        [
            "data",
            "import-wpd",
            str(wpd),
            "--id",
            "res",
            "--x",
            "shear_rate_star",
            "--y",
            "tau_star",
            "--out",
            str(tmp_path / "out"),
        ]
    )
    assert code == 2 and "calibration results, not a dataset" in capsys.readouterr().err
    assert _snapshot(tmp_path / "out" / "res") == before
