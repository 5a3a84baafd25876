"""The command line as a whole: JSON on every command that prints results, --quiet, one
regime vocabulary, and the line between a user's error (exit 2, one line) and a bug (a traceback)."""

import json

import pytest

from granmix.cli import main

CONFIG = """\
name: t
datasets:
  - id: granmix-dem-dry
    parameters: {a0: a0}
    discrepancy: sigma
    nu_above_nu_c: true
parameters:
  a0: {value: 0.2, min: 0.001, max: 2.0}
  sigma: {value: 0.1, min: 0.001, max: 3.0, prior: log-uniform}
"""


def test_calibrate_and_report_print_json_that_names_what_they_wrote(tmp_path, capsys):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(CONFIG)
    assert main(["--quiet", "calibrate", str(cfg), "--out", str(tmp_path / "r"), "--no-sampling", "--json"]) == 0
    out, err = capsys.readouterr()
    doc = json.loads(out)
    assert doc["results"] == str(tmp_path / "r")
    assert doc["best"]["a0"] == pytest.approx(0.20, rel=0.1)  # Table 1, mu = 0.5: our dry DEM above nu_c
    assert err == ""  # --quiet: no progress lines
    assert main(["--quiet", "report", str(tmp_path / "r"), "--out", str(tmp_path / "rep"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["report"].endswith("report.html") and str(tmp_path / "rep" / "summary.md") in doc["files"]


def test_progress_lines_go_to_stderr_unless_quiet(tmp_path, capsys):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(CONFIG)
    assert main(["calibrate", str(cfg), "--out", str(tmp_path / "r"), "--no-sampling"]) == 0
    assert "[calibrate] least squares" in capsys.readouterr().err


def test_data_show_and_dem_status_print_json(tmp_path, capsys):
    assert main(["data", "show", "boyer-2011-law", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["metadata"]["kind"] == "published-law" and len(doc["rows"]) == 29
    assert (
        main(["dem", "plan", str(tmp_path / "c"), "--protocol", "dry", "--nu", "0.6", "--shear-rate-star", "1e-2"]) == 0
    )
    capsys.readouterr()
    assert main(["dem", "status", str(tmp_path / "c"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["points"] == 1 and doc["pending"] == 1 and doc["done"] == 0


def test_eval_names_regimes_with_the_validations_words(capsys):
    assert (
        main(["eval", "--preset", "ness-sun-2015", "--nu", "0.5", "0.62", "--shear-rate-star", "1e-6", "--json"]) == 0
    )
    regimes = {r["regime"] for r in json.loads(capsys.readouterr().out)}
    assert regimes <= {"solid-like", "Newtonian", "Bagnoldian"} and "solid-like" in regimes


def test_a_bug_keeps_its_traceback_and_a_user_error_is_one_line(monkeypatch, capsys):
    import granmix.cli.entry as cli

    def broken(args):
        raise ValueError("an internal inconsistency")  # not a GranmixError: a bug

    monkeypatch.setattr(cli, "cmd_presets", broken)
    with pytest.raises(ValueError, match="internal inconsistency"):
        cli.main(["presets"])
    assert cli.main(["eval", "--preset", "nope", "--nu", "0.5", "--shear-rate-star", "1e-3"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("granmix: error:") and "nope" in err[0]


def test_data_validate_and_dem_run_print_json(tmp_path, capsys, monkeypatch):
    """``--json`` on every command that prints results."""
    import shutil

    from granmix.data.registry import find
    from granmix.dem.plan import result_path, write_json_atomic
    from granmix.dem.protocols import StatePoint

    shipped = find("boyer-2011-law")
    assert main(["data", "validate", str(shipped), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc == {"checked": [str(shipped)], "problems": [], "ok": True}
    shutil.copytree(shipped, tmp_path / "bad")
    (tmp_path / "bad" / "data.csv").write_text("nu\n0.5\n")  # the declared columns are missing
    assert main(["data", "validate", str(tmp_path / "bad"), "--json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert not doc["ok"] and doc["problems"] and all(str(tmp_path / "bad") in p for p in doc["problems"])
    # a campaign whose every point is done: nothing runs (no LAMMPS is needed) and the keys are listed
    pt = StatePoint("dry", 0.6, 1e-2, n_particles=200)
    assert (
        main(
            [
                "dem",
                "plan",
                str(tmp_path / "c"),
                "--protocol",
                "dry",
                "--nu",
                "0.6",
                "--shear-rate-star",
                "1e-2",
                "--n-particles",
                "200",
            ]
        )
        == 0
    )
    capsys.readouterr()
    write_json_atomic(result_path(tmp_path / "c", pt), {"point": pt.as_dict(), "key": pt.key, "status": "done"})
    monkeypatch.setenv("GRANMIX_LMP", str(tmp_path / "no-such-lmp"))
    assert main(["--quiet", "dem", "run", str(tmp_path / "c"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["done"] == [pt.key] and doc["failed"] == [] and doc["pending"] == []


def test_global_options_work_after_the_subcommand_too(tmp_path, capsys):
    """``granmix run --quiet`` was refused: --quiet and --debug stood only before the subcommand."""
    assert main(["presets", "--quiet", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)
    with pytest.raises(FileNotFoundError, match="no campaign plan"):  # --debug after it: the error is raised
        main(["dem", "status", str(tmp_path / "none"), "--debug"])
    assert main(["dem", "status", str(tmp_path / "none")]) == 2  # without it: one line, exit 2
    assert "no campaign plan" in capsys.readouterr().err


def test_a_reader_that_stops_early_gets_no_traceback_and_the_command_exits_0():
    import subprocess
    import sys

    nus = [f"{0.30 + 0.0005 * k:.4f}" for k in range(600)]  # 600 x 4 rows: far more than a pipe's buffer
    cmd = ["-m", "granmix", "eval", "--preset", "chialvo-2012-dry", "--csv", "--nu", *nus]
    proc = subprocess.Popen(
        [sys.executable, *cmd, "--shear-rate-star", "1e-4", "1e-3", "1e-2", "1e-1"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.readline()
    proc.stdout.close()  # like `| head -1`: the rest has nowhere to go
    err = proc.stderr.read().decode()
    assert proc.wait() == 0 and "Traceback" not in err and "BrokenPipe" not in err, err


def test_a_warning_on_the_command_line_is_one_line_naming_what_to_do(capsys):
    """An old dataset id still works; the command line says so in one line, as it says an error."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("always")
        assert main(["data", "show", "granmix-dem-viscous-ns2015-eta0.0001"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("granmix: warning: dataset 'granmix-dem-viscous-ns2015-eta0.0001'")
    assert "granmix-dem-viscous-ns2015[eta0_star=0.0001]" in err[0] and "use the new one" in err[0]
    assert warnings.showwarning.__module__ != "granmix.cli.entry"  # the library's warnings are left as they were
