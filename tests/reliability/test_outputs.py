"""outputs never destroy what granmix did not write, and leave nothing behind."""

import json
import os
import stat
import tempfile

import pytest

from granmix._atomic import MARKER, OutputExistsError, replace_folder
from granmix.cli import main
from tests.reliability.probe import WPD  # one WebPlotDigitizer project for the probe and these tests


def _import(tmp_path, *extra):
    f = tmp_path / "p.json"
    f.write_text(json.dumps(WPD))
    return main(
        [
            "data",
            "import-wpd",
            str(f),
            "--id",
            "important",
            "--x",
            "shear_rate_star",
            "--y",
            "tau_star",
            "--out",
            str(tmp_path / "out"),
            *extra,
        ]
    )


def test_an_existing_folder_granmix_did_not_write_is_refused_and_left_as_it_was(tmp_path, capsys):
    (tmp_path / "out" / "important").mkdir(parents=True)
    (tmp_path / "out" / "important" / "thesis.tex").write_text("x")
    assert _import(tmp_path) == 2
    err = capsys.readouterr().err
    assert "was not written by granmix" in err and "--force" in err and len(err.strip().splitlines()) == 1
    assert (tmp_path / "out" / "important" / "thesis.tex").read_text() == "x"
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["important"]  # no temporary left


def test_granmix_replaces_its_own_output_and_force_does_not_replace_a_foreign_one(tmp_path):
    assert _import(tmp_path) == 0
    assert (tmp_path / "out" / "important" / MARKER).is_file()
    assert _import(tmp_path) == 0  # its own: replaced
    (tmp_path / "out" / "important" / MARKER).unlink()
    before = {p.name: p.read_bytes() for p in (tmp_path / "out" / "important").iterdir() if p.is_file()}
    assert _import(tmp_path) == 2
    assert _import(tmp_path, "--force") == 2  # without granmix's marker it is not granmix's to replace
    after = {p.name: p.read_bytes() for p in (tmp_path / "out" / "important").iterdir() if p.is_file()}
    assert after == before
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["important"]


def test_output_folders_get_the_permissions_of_a_normally_made_folder(tmp_path):
    assert _import(tmp_path) == 0
    mode = stat.S_IMODE(os.stat(tmp_path / "out" / "important").st_mode)
    mask = os.umask(0)
    os.umask(mask)
    assert mode == 0o777 & ~mask


def test_a_failed_swap_puts_the_old_output_back(tmp_path, monkeypatch):
    out = tmp_path / "res"
    out.mkdir()
    (out / MARKER).write_text('{"files": ["keep.txt"]}')
    (out / "keep.txt").write_text("old")
    new = tmp_path / ".res.new"
    new.mkdir()
    real = os.replace
    calls = {"n": 0}

    def flaky(a, b):
        calls["n"] += 1
        if calls["n"] == 2:  # the rename of the new folder into place
            raise OSError("disk full")
        return real(a, b)

    monkeypatch.setattr(os, "replace", flaky)
    with pytest.raises(OSError):
        replace_folder(new, out)
    assert (out / "keep.txt").read_text() == "old"


def test_replace_refuses_a_file_at_the_output_path(tmp_path):
    (tmp_path / "f").write_text("x")
    (tmp_path / "t").mkdir()
    with pytest.raises(OutputExistsError, match="not a folder"):
        replace_folder(tmp_path / "t", tmp_path / "f")
    assert (tmp_path / "f").read_text() == "x"


def test_calibrate_refuses_a_foreign_out_before_any_work_and_leaves_no_chain_behind(tmp_path, capsys):
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("n")
    assert main(["calibrate", "--out", str(foreign), "--steps", "50", "--no-until-converged"]) == 2
    assert (foreign / "notes.txt").read_text() == "n"
    err = capsys.readouterr().err
    assert "was not written by granmix" in err and "[calibrate]" not in err  # refused before the fit began
    before = {p for p in os.listdir(tempfile.gettempdir()) if p.startswith("granmix-chain-")}
    assert (
        main(["calibrate", "--out", str(tmp_path / "r"), "--steps", "60", "--seed", "2", "--no-until-converged"]) == 0
    )
    after = {p for p in os.listdir(tempfile.gettempdir()) if p.startswith("granmix-chain-")}
    assert after <= before
    assert (tmp_path / "r" / "chain.h5").is_file() and (tmp_path / "r" / MARKER).is_file()


def test_a_calibration_killed_at_any_moment_leaves_the_old_result_or_the_new_and_no_leftovers(tmp_path):
    """Fault injection, bounded: three kills at different moments, then a run to the end."""
    import signal
    import subprocess
    import sys
    import time

    from granmix.fitting import load_results

    out = tmp_path / "res"
    cmd = [
        sys.executable,
        "-m",
        "granmix.cli",
        "calibrate",
        "--out",
        str(out),
        "--steps",
        "400",
        "--seed",
        "3",
        "--no-until-converged",
    ]
    assert subprocess.run(cmd, capture_output=True).returncode == 0
    for delay in (0.8, 2.5, 4.5):
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        res = load_results(out)  # always a complete result: the old one or a new one
        assert res.summary["varying"] and (out / MARKER).is_file()
    assert subprocess.run(cmd, capture_output=True).returncode == 0
    assert load_results(out).summary["sampling"]["n_steps"] >= 400
    leftovers = [p.name for p in tmp_path.iterdir() if p.name != "res"]
    assert leftovers == [], leftovers  # the killed writers' temporary folders were cleaned up


@pytest.mark.parametrize("damage", ["samples", "summary", "chain"])
def test_a_damaged_results_folder_is_named_in_one_line_and_no_report_is_half_written(tmp_path, capsys, damage):
    import shutil
    import subprocess
    import sys

    res = tmp_path / "r"
    cmd = [
        sys.executable,
        "-m",
        "granmix.cli",
        "calibrate",
        "--out",
        str(res),
        "--steps",
        "300",
        "--seed",
        "1",
        "--no-until-converged",
    ]
    assert subprocess.run(cmd, capture_output=True).returncode == 0
    target = {"samples": "samples.csv.gz", "summary": "summary.json", "chain": "chain.h5"}[damage]
    data = (res / target).read_bytes()
    (res / target).write_bytes(data[: min(100, len(data) // 3)])  # as if the disk filled while it was copied
    assert main(["report", str(res), "--out", str(tmp_path / "rep")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and target in err[0] and "damaged" in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]  # no report, no temporary left
    shutil.rmtree(res)


def test_a_chain_left_by_a_killed_calibration_is_removed_by_the_next_one_into_the_same_out(tmp_path):
    """the chain is written beside --out (not in the system temp folder), so a
    SIGKILLed run's leftover is found and removed once its writer is gone."""
    import subprocess
    import sys

    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    pid = int(dead.stdout)
    stale = tmp_path / f".r.chain.tmp-{pid}-abc"
    stale.mkdir()
    (stale / "chain.h5").write_bytes(b"x")
    assert (
        main(
            [
                "--quiet",
                "calibrate",
                "--out",
                str(tmp_path / "r"),
                "--steps",
                "40",
                "--seed",
                "3",
                "--no-until-converged",
            ]
        )
        == 0
    )
    assert not stale.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


def test_ctrl_c_during_a_calibration_exits_130_in_one_line_and_leaves_nothing_behind(tmp_path):
    """SIGINT while the chain runs: exit 130, one line, no output and no temporaries."""
    import signal
    import subprocess
    import sys
    import time

    proc = subprocess.Popen(
        [sys.executable, "-m", "granmix.cli", "--quiet", "calibrate", "--out", str(tmp_path / "r"), "--steps", "20000"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # a shell's background job ignores SIGINT, and so would its children: restore the default
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.time() + 60
    while time.time() < deadline and not any(p.name.startswith(".r.chain.tmp-") for p in tmp_path.iterdir()):
        time.sleep(0.05)  # the chain has started
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert proc.returncode == 130 and lines == [lines[-1]] and lines[-1].startswith("granmix: interrupted")
    assert list(tmp_path.iterdir()) == []


def test_a_sigint_that_lands_inside_the_log_probability_is_taken_after_the_step_without_emcee_printing(capfd):
    """Found by CI: emcee prints its own traceback for any exception raised in
    the log-probability, so a Ctrl-C that lands there must be deferred to the end of the step. The
    signal is sent from inside the function, at a known step, so the case cannot be missed by timing."""
    import signal

    import emcee
    import numpy as np

    from granmix.stats.ensemble import _advance

    calls = []

    def log_prob(x):
        calls.append(1)
        if len(calls) == 4:  # the initial evaluation, then two per step: this is in step 2
            os.kill(os.getpid(), signal.SIGINT)
        return -0.5 * np.sum(x**2, axis=-1)

    sampler = emcee.EnsembleSampler(8, 2, log_prob, vectorize=True)
    start = np.random.default_rng(0).standard_normal((8, 2))
    inherited = signal.signal(signal.SIGINT, signal.default_int_handler)  # Python's own, even in a background job
    try:
        with pytest.raises(KeyboardInterrupt):
            _advance(sampler, start, 50)
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored after the run
    finally:
        signal.signal(signal.SIGINT, inherited)
    out, err = capfd.readouterr()
    assert "emcee" not in out and "Traceback" not in err
    # each step evaluates twice (two half-ensembles, vectorised); the chain holds whole steps only
    assert sampler.iteration == 2
