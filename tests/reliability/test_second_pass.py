"""Bad inputs and faults, second pass: each class refused clearly (exit 2, one line) or recorded for what it is."""

import shutil
import stat
from pathlib import Path

import pytest

from granmix.cli import main
from granmix.dem.plan import campaign_status, plan_campaign
from granmix.dem.protocols import StatePoint
from granmix.dem.runner import run_point

needs_lammps = pytest.mark.skipif(shutil.which("lmp") is None, reason="LAMMPS (lmp) not installed")


def _refused(argv, capsys, *names):
    code = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "Traceback" not in err[0], err
    for n in names:
        assert n in err[0], err[0]
    return err[0]


def test_a_config_with_a_key_given_twice_is_refused_naming_the_line(tmp_path, capsys):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("name: a\nname: b\n")
    _refused(["calibrate", str(cfg), "--out", str(tmp_path / "r")], capsys, "c.yaml:2", "'name' is given twice")
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize(
    "extra,names",
    [
        ("sampling: {walkers: 1000000}\n", ["walkers", "largest allowed, 2000"]),
        ("sampling: {seed: 4294967296}\n", ["seed", "largest allowed"]),
        ("name: [1, 2]\n", ["name must be a string"]),
    ],
)
def test_sampling_bombs_and_a_name_that_is_not_text_are_refused_before_any_work(tmp_path, capsys, extra, names):
    import yaml

    from granmix.fitting.config import DEFAULT_CONFIG

    cfg = yaml.safe_load(DEFAULT_CONFIG.read_text())
    cfg.update(yaml.safe_load(extra))
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(cfg))
    _refused(["calibrate", str(path), "--out", str(tmp_path / "r")], capsys, *names)
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize(
    "flags,names",
    [
        (["--nu", "0.6", "--shear-rate-star", "1e-300"], ["1e-300", "MD steps"]),
        (["--nu", "0.6", "--shear-rate-star", "1e-3", "--n-particles", str(10**18)], ["n_particles", "1000000"]),
        (["--nu", "0.6", "--shear-rate-star", "1e-3", "--measure-strain", "1e12"], ["at most 1000"]),
        (["--nu", "0.6", "--shear-rate-star", "1e-3", "--seed", str(2**32)], ["seed", "20000"]),
    ],
)
def test_a_dem_plan_beyond_the_stated_limits_is_refused_and_writes_nothing(tmp_path, capsys, flags, names):
    folder = tmp_path / "c"
    _refused(["dem", "plan", str(folder), "--protocol", "dry", *flags], capsys, *names)
    assert not folder.exists()


def _fake_lmp(tmp_path: Path, body: str) -> str:
    exe = tmp_path / "lmp"
    exe.write_text(
        "#!/bin/sh\n"
        'if [ "$1" = "-h" ]; then echo "Large-scale Atomic/Molecular Massively Parallel Simulator - 29 Sep 2021"; '
        "exit 0; fi\n" + body
    )
    exe.chmod(exe.stat().st_mode | stat.S_IEXEC)
    return str(exe)


@pytest.mark.parametrize(
    "body,status,words",
    [
        ("kill -SEGV $$\n", "failed", ["SIGSEGV", "crash"]),
        ("kill -KILL $$\n", "failed", ["SIGKILL", "out of memory"]),
        ("kill -TERM $$\n", "interrupted", ["SIGTERM"]),
        (
            'echo "LAMMPS (29 Sep 2021)" > "$4"\necho "Step Temp" >> "$4"\nexit 0\n',
            "failed",
            ["before the end", "Step"],
        ),
    ],
)
def test_a_lammps_that_dies_is_told_from_one_that_was_stopped(tmp_path, body, status, words):
    """A crash or the OOM killer's SIGKILL is a failure with its reason (dem run then exits 1); SIGTERM, as
    sent by granmix dem stop, is an interruption that resumes; a log that ends early says where."""
    pt = StatePoint("dry", 0.55, 1e-2, n_particles=60, transient_strain=0.5, measure_strain=1.0, protocol_version=6)
    folder = tmp_path / "c"
    plan_campaign(folder, [pt], name="t")
    r = run_point(pt.as_dict(), str(folder), _fake_lmp(tmp_path, body), 60)
    assert r["status"] == status, r
    for w in words:
        assert w in r["reason"], r["reason"]
    st = campaign_status(folder)
    assert (len(st["failed"]), len(st["pending"])) == ((1, 0) if status == "failed" else (0, 1))


def test_a_lammps_binary_that_does_not_answer_is_refused_in_one_line(tmp_path, monkeypatch):
    from granmix.dem import launch

    exe = tmp_path / "lmp"
    exe.write_text("#!/bin/sh\nsleep 600\n")
    exe.chmod(exe.stat().st_mode | stat.S_IEXEC)
    real = launch.subprocess.run

    def quick(*a, **kw):  # the same call, with a short timeout
        kw["timeout"] = 0.5
        return real(*a, **kw)

    monkeypatch.setattr(launch.subprocess, "run", quick)
    with pytest.raises(launch.LammpsNotFound, match="did not answer"):
        launch.lammps_version(str(exe))


@needs_lammps
@pytest.mark.lammps
def test_a_point_whose_block_is_one_step_runs_on_real_lammps(tmp_path):
    """At gammadot* = 1 a block is one MD step; fix ave/time then also writes a row at step 0, which is
    not a measurement and is not counted (it made every such point fail)."""
    from granmix.dem.protocols import measurement_plan

    pt = StatePoint("dry", 0.55, 1.0, n_particles=60, transient_strain=0.5, measure_strain=2.0, protocol_version=6)
    assert measurement_plan(pt).block == 1
    folder = tmp_path / "c"
    plan_campaign(folder, [pt], name="t")
    r = run_point(pt.as_dict(), str(folder), "lmp", 300)
    assert r["status"] == "done", r.get("reason")
    assert r["n_rows"] == measurement_plan(pt).n_measure // measurement_plan(pt).block


def test_a_protocol_name_that_is_a_path_is_refused_and_nothing_is_planned_outside(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv = ["dem", "plan", "camp", "--protocol", "dry", "--mu", "0.3", "--protocol-name", "../../../escaped"]
    _refused(argv + ["--nu", "0.6", "--shear-rate-star", "1e-2"], capsys, "protocol name", "'..'")
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_a_lammps_that_ignores_sigterm_does_not_outlive_its_runner(tmp_path):
    """The runner, stopped by SIGTERM, passes it on to LAMMPS; SIGKILL follows after the grace period."""
    import os
    import signal
    import subprocess
    import sys
    import time

    pt = StatePoint("dry", 0.55, 1e-2, n_particles=60, transient_strain=0.5, measure_strain=1.0, protocol_version=6)
    folder = tmp_path / "c"
    plan_campaign(folder, [pt], name="t")
    exe = _fake_lmp(tmp_path, "trap '' TERM\necho $$ > \"$PWD/fake.pid\"\nwhile true; do sleep 1; done\n")
    code = (
        "import sys; from granmix.dem.runner import run_point; "
        f"run_point({pt.as_dict()!r}, {str(folder)!r}, {exe!r}, 600)"
    )
    runner = subprocess.Popen([sys.executable, "-c", code])
    pid_file = folder / "work" / pt.key / "fake.pid"
    for _ in range(100):
        if pid_file.exists() and pid_file.read_text().strip():
            break
        time.sleep(0.1)
    fake = int(pid_file.read_text())
    runner.send_signal(signal.SIGTERM)
    runner.wait(timeout=60)
    deadline = time.time() + 30
    alive = True
    while time.time() < deadline and alive:
        try:
            os.kill(fake, 0)
            time.sleep(0.2)
        except ProcessLookupError:
            alive = False
    assert not alive, "the LAMMPS that ignored SIGTERM is still running"
