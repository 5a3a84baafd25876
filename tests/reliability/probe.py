"""Bad inputs tried as a hostile new user would: each case and how its outcome is classed.

``python -m tests.reliability.probe`` runs every case in a scratch folder and prints the counts per class
of the issue's list; ``tests/reliability/test_probe.py`` runs each case as a test. A case is a
command line (run in-process through :func:`granmix.cli.main`) on files it writes first, with
what a clear refusal must name. Outcomes:

* ``clear``: exit 2, one ``granmix: error:`` line that names what was wrong (``expect``);
* ``unclear``: exit 2, but the line does not name it, or the message spans several lines;
* ``traceback``: an exception escaped (exit 1 with a traceback at the command line);
* ``accepted``: exit 0 on a bad input, or output that is not what was asked (``check``);
* ``lost``: a file the program did not write was deleted or changed.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

__all__ = ["Case", "CASES", "run_case", "main"]

WPD = {
    "axesColl": [
        {
            "name": "XY",
            "type": "XYAxes",
            "isLogX": True,
            "isLogY": True,
            "calibrationPoints": [
                {"px": 100, "py": 500, "dx": "1e-4", "dy": "0"},
                {"px": 500, "py": 500, "dx": "1e-2", "dy": "0"},
                {"px": 100, "py": 500, "dx": "0", "dy": "1e-6"},
                {"px": 100, "py": 100, "dx": "0", "dy": "1e-2"},
            ],
        }
    ],
    "datasetColl": [{"name": "nu = 0.6", "axesName": "XY", "data": [{"x": 300, "y": 300}, {"x": 400, "y": 250}]}],
}
IMPORT = ["data", "import-wpd", "p.json", "--id", "mine", "--x", "shear_rate_star", "--y", "tau_star", "--out", "out"]
CONFIG = """\
name: probe
datasets:
  - id: granmix-dem-dry
    parameters: {a0: a0}
    discrepancy: sigma
    nu_above_nu_c: true
parameters:
  a0: {value: 0.2, min: 0.001, max: 2.0}
  sigma: {value: 0.1, min: 0.001, max: 3.0, prior: log-uniform}
sampling: {walkers: 8, steps: 20, until_converged: false}
"""
META = {
    "id": "ds1",
    "title": "t",
    "kind": "digitised",
    "citation": {"authors": "a", "year": 1},
    "source": "s",
    "material": "chialvo-2012-dry",
    "columns": {c: {"unit": "-"} for c in ("nu", "shear_rate_star", "tau_star", "tau_star_err")},
    "dimensionless": {},
    "uncertainty": {"tau_star": {"column": "tau_star_err", "source": "s"}},
    "licence": "x",
    "provenance": {},
}
CSV = "nu,shear_rate_star,tau_star,tau_star_err\n0.6,0.001,1e-3,1e-5\n"
PLAN = ["dem", "plan", "camp", "--protocol", "dry", "--nu", "0.6", "--shear-rate-star", "1e-3"]


@dataclass
class Case:
    name: str
    group: int  #: the issue's numbered class
    argv: list
    expect: str = ""  #: what a clear refusal names (case-insensitive); "" for cases that must succeed
    files: dict = field(default_factory=dict)  #: relative path -> text, bytes or a JSON-able object
    check: Callable | None = None  #: for cases that must succeed: returns a problem, or None
    keep: tuple = ()  #: files (not written by granmix) that must survive unchanged
    env: dict = field(default_factory=dict)
    #: a checker (``data validate``): its verdict on a bad folder is exit 1 with the problem named on stdout
    checker: bool = False
    #: either a clear refusal or a success that passes ``check`` is right (an extreme but valid input)
    either: bool = False
    build: Callable | None = None  #: ``build(root)`` makes files that need granmix itself (a results folder)


def _wpd(**changes):
    d = json.loads(json.dumps(WPD))
    for k, v in changes.items():
        if k == "axes":
            d["axesColl"][0].update(v)
        else:
            d[k] = v
    return d


def _meta(**changes):
    m = json.loads(json.dumps(META))
    m.update(changes)
    return m


def _ds(meta=None, csv=CSV):
    return {"ds1/metadata.json": meta if meta is not None else META, "ds1/data.csv": csv}


def _linear_x(_out: str, root: Path):
    """Pixel x = 300 between calibration pixels 100 (1e-4) and 500 (1e-2): 5.05e-3 linear, 1e-3 on a log axis."""
    import pandas as pd

    x = pd.read_csv(root / "out" / "mine" / "data.csv")["shear_rate_star"].iloc[0]
    return None if abs(x - 5.05e-3) < 1e-9 else f"x = {x:g}: read as a log axis"


def _no_nan_json(out: str, _root: Path):
    try:
        json.loads(out, parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
    except ValueError as exc:
        return f"--json output is not strict JSON ({exc})"
    return None


_RESULTS_CACHE: dict = {}


def _results_folder() -> Path:
    """A real results folder (a short calibration of the probe's config), made once per process."""
    import atexit
    import shutil
    import tempfile

    if "path" not in _RESULTS_CACHE:
        from granmix.fitting.calibration import calibrate

        tmp = Path(tempfile.mkdtemp(prefix="granmix-probe-results-"))
        atexit.register(shutil.rmtree, tmp, ignore_errors=True)  # made once per process, gone with it
        (tmp / "cfg.yaml").write_text(CONFIG)
        with contextlib.redirect_stderr(io.StringIO()):
            calibrate(str(tmp / "cfg.yaml"), tmp / "res", progress=False, overrides={"steps": 40, "seed": 1})
        _RESULTS_CACHE["path"] = tmp / "res"
    return _RESULTS_CACHE["path"]


def _damaged_results(name: str, content):
    def build(root: Path):
        import shutil

        shutil.copytree(_results_folder(), root / "res")
        p = root / "res" / name
        if content is None:  # a summary whose least_squares is a string
            d = json.loads(p.read_text())
            d["least_squares"] = "x"
            p.write_text(json.dumps(d))
        elif isinstance(content, bytes):
            p.write_bytes(content)
        else:
            p.write_text(content)

    return build


def _cases() -> list:
    c = []
    # 1: outputs never destroy what granmix did not write
    for cmd, extra in (
        ("import-wpd", IMPORT),
        ("calibrate", ["calibrate", "cfg.yaml", "--out", "out/mine", "--no-sampling"]),
        ("report", ["report", "results", "--out", "out/mine"]),
    ):
        c.append(
            Case(
                f"{cmd} into a foreign folder is refused",
                1,
                extra if cmd != "import-wpd" else IMPORT,
                "not written by granmix" if cmd != "report" else "",
                {"p.json": WPD, "cfg.yaml": CONFIG, "out/mine/thesis.tex": "x"},
                keep=("out/mine/thesis.tex",),
            )
        )
    c[-1].expect = "not written by granmix"  # report: the output is checked first, before the missing results
    # 2: plans that would drop points
    c += [
        Case("dem plan with two nu that round to one key", 2, PLAN[:5] + ["--nu", "0.5001", "0.5004"], "one key"),
        Case(
            "dem plan with two rates that round to one key",
            2,
            PLAN[:7] + ["--shear-rate-star", "1e-3", "1.0004e-3"],
            "one key",
        ),
    ]
    # 6: plan values that would poison a campaign
    for opt, val, what in (
        ("--measure-strain", "nan", "measure"),
        ("--measure-strain", "inf", "measure"),
        ("--measure-strain", "0", "measure"),
        ("--transient-strain", "-1", "transient"),
        ("--time-limit", "0", "time"),
        ("--time-limit", "nan", "time"),
        ("--n-particles", "0", "particles"),
        ("--n-particles", "-5", "particles"),
        ("--nu", "0.9", "nu"),
        ("--nu", "-0.1", "nu"),
        ("--nu", "nan", "nu"),
        ("--shear-rate-star", "0", "rate"),
        ("--shear-rate-star", "-1e-3", "-1e-3"),
        ("--shear-rate-star", "inf", "rate"),
        ("--seeds", "-1", "seed"),
        ("--mu", "-1", "mu"),
        ("--mu", "nan", "mu"),
        ("--e-n", "0", "e_n"),
        ("--e-n", "1.5", "e_n"),
    ):
        argv = [a for a in PLAN]
        if opt in argv:
            argv[argv.index(opt) + 1] = val
        else:
            argv += [opt, val]
        c.append(Case(f"dem plan {opt} {val}", 6, argv, what))
    for what, content in (
        ("a list", []),
        ("a string", "x"),
        ("null", None),
        ("truncated", '{"points": ['),
        ("points not a list", {"points": 3}),
        ("a point not an object", {"points": [1]}),
        ("a point with a bad nu", {"points": [{"protocol": "dry", "nu": "x", "shear_rate_star": 1e-3}]}),
    ):
        c.append(
            Case(
                f"dem status on a campaign.json that is {what}",
                12,
                ["dem", "status", "camp"],
                "campaign.json",
                {"camp/campaign.json": content if what != "truncated" else content.encode()},
            )
        )
    c.append(Case("dem status on a folder with no plan", 12, ["dem", "status", "nowhere"], "nowhere"))
    c.append(
        Case(
            "dem run with no LAMMPS binary",
            12,
            ["dem", "run", "camp", "--lmp", "/nonexistent/lmp"],
            "lammps",
            {"camp/campaign.json": {"name": "c", "points": []}},
        )
    )
    # 8: configs misread
    for what, text, token in (
        ("nu_above_nu_c as a string", CONFIG.replace("nu_above_nu_c: true", 'nu_above_nu_c: "yes"'), "nu_above_nu_c"),
        (
            "a dataset listed twice",
            CONFIG.replace(
                "parameters:\n  a0",
                "  - id: granmix-dem-dry\n    parameters: {a0: a0}\n    discrepancy: sigma\nparameters:\n  a0",
            ),
            "twice",
        ),
        ("vary as a string", CONFIG.replace("max: 2.0}", 'max: 2.0, vary: "no"}'), "vary"),
        ("walkers 0", CONFIG.replace("walkers: 8", "walkers: 0"), "walkers"),
        ("walkers 3", CONFIG.replace("walkers: 8", "walkers: 3"), "walkers"),
        ("walkers -10", CONFIG.replace("walkers: 8", "walkers: -10"), "walkers"),
        ("steps 0", CONFIG.replace("steps: 20", "steps: 0"), "steps"),
        ("steps abc", CONFIG.replace("steps: 20", "steps: abc"), "steps"),
        ("seed x", CONFIG.replace("until_converged: false", "until_converged: false, seed: x"), "seed"),
        ("an unknown key", CONFIG + "colour: red\n", "colour"),
        ("parameters as a list", CONFIG.replace("parameters:\n  a0", "parameters:\n  - a0\nx:\n  a0"), "parameters"),
        ("datasets as a string", CONFIG.replace("datasets:\n", "datasets: abc\nold:\n"), "datasets"),
        ("a dataset without discrepancy", CONFIG.replace("    discrepancy: sigma\n", ""), "discrepancy"),
        ("YAML syntax error", CONFIG.replace("name: probe", "name: [probe"), "yaml"),
        ("an unknown dataset", CONFIG.replace("id: granmix-dem-dry", "id: no-such-data"), "no-such-data"),
        (
            "an unknown material",
            CONFIG.replace("    discrepancy: sigma\n", "    discrepancy: sigma\n    material: x1\n"),
            "x1",
        ),
        ("a start value outside its bounds", CONFIG.replace("value: 0.2", "value: 5.0"), "a0"),
        ("an unknown prior", CONFIG.replace("prior: log-uniform", "prior: cauchy"), "cauchy"),
        ("a value that is not a number", CONFIG.replace("value: 0.2", "value: abc"), "abc"),
        ("a list, not a mapping", "- a\n- b\n", "mapping"),
    ):
        c.append(
            Case(
                f"calibrate with {what}",
                8,
                ["calibrate", "cfg.yaml", "--out", "res", "--no-sampling"],
                token,
                {"cfg.yaml": text},
            )
        )
    c.append(Case("calibrate a config that does not exist", 8, ["calibrate", "nope.yaml", "--out", "res"], "nope.yaml"))
    # 9: imports that lose or change data
    for what, wpd, extra, token in (
        ("isLogX a string that is not true or false", _wpd(axes={"isLogX": "no"}), [], "islogx"),
        ("--x equal to --y", WPD, ["--y", "shear_rate_star"], "--y"),
        ("--series-param equal to --y", WPD, ["--series-param", "tau_star"], "series"),
        ("an id with a slash", WPD, ["--id", "a/b"], "dataset id"),
        ("an id ..", WPD, ["--id", ".."], "dataset id"),
        ("an id .hidden", WPD, ["--id", ".hidden"], "dataset id"),
        ("--rel-error -0.1", WPD, ["--rel-error", "-0.1"], "rel-error"),
        ("--rel-error nan", WPD, ["--rel-error", "nan"], "rel-error"),
        ("--rel-error inf", WPD, ["--rel-error", "inf"], "rel-error"),
        ("no datasets", _wpd(datasetColl=[]), [], "dataset"),
        (
            "three calibration points",
            _wpd(axes={"calibrationPoints": WPD["axesColl"][0]["calibrationPoints"][:3]}),
            [],
            "calibration",
        ),
        (
            "a pixel that is not a number",
            _wpd(datasetColl=[{"name": "nu = 0.6", "axesName": "XY", "data": [{"x": "a", "y": 1}]}]),
            [],
            "p.json",
        ),
        ("no axes", _wpd(axesColl=[]), [], "axes"),
        (
            "a series name without a value",
            _wpd(datasetColl=[{"name": "blue", "axesName": "XY", "data": [{"x": 300, "y": 300}]}]),
            [],
            "blue",
        ),
        ("an unknown column", WPD, ["--y", "stress"], "stress"),
        ("an unknown material", WPD, ["--material", "granite"], "granite"),
    ):
        argv = list(IMPORT)
        for i in range(0, len(extra), 2):
            if extra[i] in argv:
                argv[argv.index(extra[i]) + 1] = extra[i + 1]
            else:
                argv += extra[i : i + 2]
        c.append(Case(f"import-wpd with {what}", 9, argv, token, {"p.json": wpd}))
    c.append(
        Case(
            "import-wpd with isLogX the string false reads a linear axis",
            9,
            IMPORT,
            "",
            {"p.json": _wpd(axes={"isLogX": "false"})},
            check=_linear_x,
        )
    )
    for what, content in (
        ("a list", []),
        ("a string", "x"),
        ("null", None),
        ("truncated", b'{"axesColl": ['),
        ("not UTF-8", b"\xff\xfe\x00{"),
        ("axesColl an object", _wpd(axesColl={"a": 1})),
    ):
        c.append(Case(f"import-wpd of a file that is {what}", 12, IMPORT, "p.json", {"p.json": content}))
    c.append(Case("import-wpd of a missing file", 9, IMPORT, "p.json"))
    c.append(Case("import-wpd of a folder", 9, IMPORT, "p.json", {"p.json/x": "y"}))
    # 10: validation that passes bad folders
    for what, files, token in (
        ("no metadata.json", {"ds1/data.csv": CSV}, "metadata.json"),
        ("empty true with rows", _ds(_meta(empty=True)), "empty"),
        ("an infinite uncertainty", _ds(csv=CSV.replace("1e-5", "inf")), "tau_star_err"),
        ("a negative uncertainty", _ds(csv=CSV.replace("1e-5", "-1e-5")), "tau_star_err"),
        ("a cell that is not a number", _ds(csv=CSV.replace("0.6,", "abc,")), "nu"),
        (
            "a listed column missing from the CSV",
            _ds(csv=CSV.replace(",tau_star_err", "").replace(",1e-5", "")),
            "tau_star_err",
        ),
        (
            "a CSV column the metadata does not describe",
            _ds(csv=CSV.replace("tau_star_err\n", "tau_star_err,x\n").replace("1e-5\n", "1e-5,1\n")),
            "x",
        ),
        ("metadata that is a list", _ds([]), "metadata.json"),
        ("metadata that is truncated", _ds(b'{"id": '), "metadata.json"),
        ("an unknown kind", _ds(_meta(kind="guessed")), "guessed"),
        ("an id that is not its folder name", _ds(_meta(id="other")), "other"),
        ("an unknown material", _ds(_meta(material="granite")), "granite"),
        ("nu above 1", _ds(csv=CSV.replace("0.6,", "1.6,")), "nu"),
        ("a negative shear rate", _ds(csv=CSV.replace("0.001", "-0.001")), "shear_rate_star"),
        ("a CSV with a ragged row", _ds(csv=CSV + "0.6,0.01\n"), "data.csv"),
    ):
        c.append(
            Case(f"data validate of a dataset with {what}", 10, ["data", "validate", "ds1"], token, files, checker=True)
        )
    c.append(
        Case(
            "data list with one malformed user dataset on the search path",
            10,
            ["data", "list", "--json"],
            "",
            _ds(_meta(kind="guessed")),
            check=lambda out, root: None if '"invalid"' in out else "the bad folder is not listed as invalid",
            env={"GRANMIX_DATA_PATH": "."},
        )
    )
    # 11: extremes
    ev = ["eval", "--preset", "chialvo-2012-dry", "--nu", "0.5"]
    for what, extra, token in (
        ("a rate of 1e-300", ["--shear-rate-star", "1e-300"], "1e-300"),
        ("a rate of 1e300", ["--shear-rate-star", "1e300"], "1e+300"),
        ("a rate of 0", ["--shear-rate-star", "0"], "rate"),
        ("a negative rate", ["--shear-rate-star", "-1"], "rate"),
        ("a rate of nan", ["--shear-rate-star", "nan"], "rate"),
        ("rho_p = 1e300", ["--shear-rate", "1", "--param", "rho_p=1e300", "--json"], "rho_p"),
        ("E_p = 1e308", ["--shear-rate", "1", "--param", "E_p=1e308", "--json"], "e_p"),
        ("d = 1e-300", ["--shear-rate", "1", "--param", "d=1e-300", "--json"], "d = 1e-300"),
        ("a0 = -1", ["--shear-rate-star", "1e-3", "--param", "a0=-1"], "a0"),
        ("an unknown parameter", ["--shear-rate-star", "1e-3", "--param", "colour=1"], "colour"),
        ("a parameter without =", ["--shear-rate-star", "1e-3", "--param", "a0"], "a0"),
        ("nu = 1.2", ["--shear-rate-star", "1e-3", "--nu", "1.2"], "nu"),
        ("nu = -0.1", ["--shear-rate-star", "1e-3", "--nu", "-0.1"], "nu"),
        ("nu = nan", ["--shear-rate-star", "1e-3", "--nu", "nan"], "nu"),
    ):
        argv = list(ev) + extra
        if "--nu" in extra:
            argv = ev[:3] + extra
        either = "--json" in extra  # finite, strict-JSON numbers are a right answer too
        c.append(Case(f"eval with {what}", 11, argv, token, either=either, check=_no_nan_json if either else None))
    c.append(
        Case(
            "eval --json is strict JSON", 11, ev + ["--shear-rate-star", "1e-3", "1", "--json"], "", check=_no_nan_json
        )
    )
    c.append(
        Case(
            "eval with an unknown preset",
            11,
            ["eval", "--preset", "granite", "--nu", "0.5", "--shear-rate-star", "1e-3"],
            "granite",
        )
    )
    # 12: damaged results folders
    for what, name, content in (
        ("summary.json a list", "summary.json", "[]"),
        ("summary.json truncated", "summary.json", '{"name": '),
        ("summary.json with least_squares a string", "summary.json", None),
        ("samples.csv.gz truncated", "samples.csv.gz", b"\x1f\x8b\x08\x00"),
        ("chain.h5 truncated", "chain.h5", b"\x89HDF\r\n\x1a\n" + b"\x00" * 30),
        ("config.yaml a list", "config.yaml", "- a\n"),
        ("points.csv without its columns", "points.csv", "a,b\n1,2\n"),
    ):
        c.append(
            Case(
                f"report of a results folder with {what}",
                12,
                ["report", "res", "--out", "rep"],
                name,
                build=_damaged_results(name, content),
            )
        )
    c.append(Case("report of a results folder that does not exist", 12, ["report", "nores", "--out", "rep"], "nores"))
    c.append(Case("validate of a results folder that does not exist", 12, ["validate", "nores"], "nores"))
    c.append(Case("data show of an unknown dataset", 12, ["data", "show", "no-such-data"], "no-such-data"))
    return c


CASES = _cases()


def _write(root: Path, files: dict) -> None:
    for rel, content in files.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            p.write_bytes(content)
        elif isinstance(content, str):
            p.write_text(content)
        else:
            p.write_text(json.dumps(content))


def run_case(case: Case, root: Path) -> tuple[str, str]:
    """Run ``case`` in the empty folder ``root``; returns ``(outcome, detail)``."""
    from granmix.cli import main

    root = Path(root)
    _write(root, case.files)
    if case.build:
        case.build(root)
    kept = {k: (root / k).read_bytes() for k in case.keep if (root / k).exists()}
    out, err = io.StringIO(), io.StringIO()
    cwd, env = os.getcwd(), {k: os.environ.get(k) for k in case.env}
    os.chdir(root)
    os.environ.update(case.env)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(list(case.argv))
            except SystemExit as exc:  # argparse's own refusals
                code = exc.code if isinstance(exc.code, int) else 2
    except Exception as exc:  # noqa: BLE001 (a traceback is an outcome here)
        return "traceback", f"{type(exc).__name__}: {exc}"
    finally:
        os.chdir(cwd)
        for k, v in env.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    for k, v in kept.items():
        if not (root / k).exists() or (root / k).read_bytes() != v:
            return "lost", f"{k} was deleted or changed"
    lines = [ln for ln in err.getvalue().splitlines() if ln.strip()]
    errs = [ln for ln in lines if ln.startswith("granmix: error:") or ": error:" in ln]
    text = out.getvalue() + err.getvalue()
    if case.checker:
        if code == 0:
            return "accepted", "the checker passed a bad folder"
        named = [ln for ln in text.splitlines() if case.expect.lower() in ln.lower()]
        return ("clear", named[0]) if code in (1, 2) and named else ("unclear", f"exit {code}: {text[-200:]!r}")
    if case.either and code == 0:
        problem = case.check(out.getvalue(), root) if case.check else None
        return ("accepted", problem) if problem else ("clear", "a finite, valid answer")
    if not case.expect:  # must succeed, and do what was asked
        if code != 0:
            return "unclear", f"exit {code}: {' | '.join(lines[-2:])}"
        problem = case.check(out.getvalue(), root) if case.check else None
        return ("accepted", problem) if problem else ("clear", "ok")
    if code == 0:
        return "accepted", "exit 0 on a bad input"
    if code != 2 or not errs:
        return "unclear", f"exit {code}: {' | '.join(lines[-2:])}"
    msg = errs[-1]
    if case.expect.lower() not in msg.lower():
        return "unclear", f"does not name {case.expect!r}: {msg}"
    return "clear", msg


def main(argv=None) -> int:
    import tempfile

    counts: dict = {}
    by_group: dict = {}
    for case in CASES:
        with tempfile.TemporaryDirectory(prefix="granmix-probe-") as tmp:
            outcome, detail = run_case(case, Path(tmp))
        counts[outcome] = counts.get(outcome, 0) + 1
        by_group.setdefault(case.group, {}).setdefault(outcome, 0)
        by_group[case.group][outcome] += 1
        if outcome != "clear":
            print(f"[{outcome}] ({case.group}) {case.name}: {detail}")
    print(f"{len(CASES)} cases: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    for g, cnt in sorted(by_group.items()):
        print(f"  class {g}: " + ", ".join(f"{k} {v}" for k, v in sorted(cnt.items())))
    return 0 if set(counts) <= {"clear"} else 1


if __name__ == "__main__":
    sys.exit(main())
