"""The examples of the second hostile pass (issue 24), replayed: ``python -m tests.reliability.probe_second_pass``.

Each example of the issue that a command line can reach is a :class:`~tests.reliability.probe.Case`
whose ``group`` is the issue's class (1: outputs and their kind; 2: paths from names; 5: tracebacks
for user errors; 6: accepted without notice; 7: bombs; 8: damaged inputs read as good). Classes 3
and 4 need LAMMPS or a fake ``lmp`` and are tests of their own (``test_second_pass.py``: the
one-step block on real LAMMPS, a LAMMPS that dies, a log that ends early, a binary log, an ``lmp``
that ignores SIGTERM or does not answer ``-h``). The outcomes are those of the first probe.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from tests.reliability.probe import CONFIG, CSV, IMPORT, META, PLAN, WPD, Case, _results_folder, _wpd, run_case

__all__ = ["SECOND_PASS", "main"]

SHIPPED_DRY = str(Path(__file__).resolve().parents[2] / "granmix" / "data" / "datasets" / "granmix-dem-dry")
CAL = ["--quiet", "calibrate", "cfg.yaml", "--no-sampling", "--out", "res"]


def _config(extra: str = "", *, replace: tuple = ()) -> str:
    text = CONFIG
    for a, b in replace:
        text = text.replace(a, b)
    return text + extra


def _copy_results(name: str = "res"):
    def build(root: Path):
        import shutil

        shutil.copytree(_results_folder(), root / name)

    return build


def _results_then(edit):
    def build(root: Path):
        _copy_results()(root)
        edit(root / "res")

    return build


def _rename(table):
    def edit(folder):
        import pandas as pd

        t = pd.read_csv(folder / table)
        t.columns = [f"{c}_x" for c in t.columns]
        t.to_csv(folder / table, index=False)

    return edit


def _drop_best(folder):
    s = json.loads((folder / "summary.json").read_text())
    s["least_squares"]["best"].pop("a0")
    (folder / "summary.json").write_text(json.dumps(s))


def _cut_identifiability(folder):
    text = (folder / "identifiability.csv").read_text()
    (folder / "identifiability.csv").write_text(text[: text.index("\n") + 12])  # cut mid-row


def _truncate_config(folder):
    lines = (folder / "config.yaml").read_text().splitlines()
    (folder / "config.yaml").write_text("\n".join(lines[:3]) + "\n")  # still parses, lost its datasets


def _dataset_then(edit):
    def build(root: Path):
        d = root / "ds1"
        d.mkdir()
        (d / "metadata.json").write_text(json.dumps(META))
        (d / "data.csv").write_text(CSV)
        edit(d)

    return build


def _cases() -> list:
    c: list = []
    # 1: outputs know their kind
    c += [
        Case(
            "report over the results it reads",
            1,
            ["report", "res", "--out", "res"],
            "which this command reads",
            build=_copy_results(),
        ),
        Case(
            "calibrate into a dataset folder",
            1,
            ["calibrate", "cfg.yaml", "--no-sampling", "--out", "ds1"],
            "not written by granmix",
            files={"cfg.yaml": CONFIG},
            build=_dataset_then(lambda d: None),
            keep=("ds1/data.csv",),
        ),
        Case(
            "import-wpd over a results folder",
            1,
            IMPORT[:-1] + ["."],
            "",
            files={"p.json": WPD},
            build=_copy_results("mine"),
            keep=(),
        ),
        Case(
            "calibrate into the shipped datasets",
            1,
            ["calibrate", "cfg.yaml", "--no-sampling", "--out", SHIPPED_DRY],
            "shipped",
            files={"cfg.yaml": CONFIG},
        ),
        Case(
            "calibrate over a results folder holding the user's notes",
            1,
            ["calibrate", "cfg.yaml", "--no-sampling", "--out", "res"],
            "notes.txt",
            files={"cfg.yaml": CONFIG},
            build=_results_then(lambda f: (f / "notes.txt").write_text("mine")),
            keep=("res/notes.txt",),
        ),
        Case(
            "dem plan into a user's own campaign.json",
            1,
            PLAN,
            "campaign.json",
            files={"camp/campaign.json": {"mine": True}},
            keep=("camp/campaign.json",),
        ),
        Case(
            "validate writing over a scores.csv granmix did not write",
            1,
            ["validate", "res"],
            "scores.csv",
            build=_results_then(lambda f: (f / "scores.csv").write_text("the user's own scores")),
            keep=("res/scores.csv",),
        ),
        Case(
            "run with --results equal to --out", 1, ["run", "--results", "x", "--out", "x"], "which this command reads"
        ),
    ]
    c[2].expect = "results"  # the import refuses a folder of another kind, naming it
    # 2: names that would become paths outside
    c += [
        Case("dem plan with a protocol name that is a path", 2, PLAN + ["--protocol-name", "../../../escaped"], "name"),
        Case(
            "dem plan of a custom protocol named by a path",
            2,
            PLAN + ["--mu", "0.3", "--protocol-name", "../../../escaped"],
            "name",
        ),
        Case(
            "import-wpd with an id that is a path",
            2,
            IMPORT[:3] + ["../escape"] + IMPORT[4:],
            "id",
            files={"p.json": WPD},
        ),
    ]
    # 5: user errors that gave tracebacks
    c += [
        Case(
            "a seed of 2**32", 5, CAL[:-3] + ["--seed", str(2**32), "--out", "res"], "seed", files={"cfg.yaml": CONFIG}
        ),
        Case("a file name too long", 5, CAL[:-1] + ["r" * 300], "too long", files={"cfg.yaml": CONFIG}),
        Case("a config that is not UTF-8", 5, CAL, "not a text file", files={"cfg.yaml": b"name: \xff\xfe\n"}),
        Case(
            "a dataset table that is not UTF-8",
            5,
            ["data", "validate", "ds1"],
            "UTF-8",
            checker=True,
            build=_dataset_then(lambda d: (d / "data.csv").write_bytes(CSV.encode() + b"0.61,\xb5,1,1\n")),
        ),
        Case(
            "a WPD CSV that is not UTF-8",
            5,
            [
                "data",
                "import-wpd",
                "e.csv",
                "--rel-error",
                "0.05",
                "--id",
                "m",
                "--x",
                "shear_rate_star",
                "--y",
                "tau_star",
                "--out",
                "out",
            ],
            "UTF-8",
            files={"e.csv": b"r,\nX,Y\n0.001,\xff1e-6\n"},
        ),
        Case("a config nested thousands deep", 5, CAL, "nested too deep", files={"cfg.yaml": "a: " + "[" * 5000}),
        Case(
            "metadata nested thousands deep",
            5,
            ["data", "validate", "ds1"],
            "nested too deep",
            checker=True,
            build=_dataset_then(lambda d: (d / "metadata.json").write_text("[" * 100000 + "]" * 100000)),
        ),
        Case(
            "material given as a number",
            5,
            CAL,
            "material",
            files={
                "cfg.yaml": _config(replace=(("    nu_above_nu_c: true", "    nu_above_nu_c: true\n    material: 5"),))
            },
        ),
        Case(
            "material given as a list",
            5,
            CAL,
            "material",
            files={
                "cfg.yaml": _config(
                    replace=(("    nu_above_nu_c: true", "    nu_above_nu_c: true\n    material: [1, 2]"),)
                )
            },
        ),
        Case(
            "an uncertainty column that does not exist",
            5,
            ["data", "validate", "ds1"],
            "tau_star_err",
            checker=True,
            build=_dataset_then(lambda d: (d / "data.csv").write_text("nu,shear_rate_star,tau_star\n0.6,0.001,1e-3\n")),
        ),
        Case(
            "a WPD calibration point without px",
            5,
            IMPORT,
            "px",
            files={"p.json": _wpd(axes={"calibrationPoints": [{"py": 1, "dx": "1", "dy": "0"}] * 4})},
        ),
        Case(
            "a WPD calibration point with a string pixel",
            5,
            IMPORT,
            "px",
            files={"p.json": _wpd(axes={"calibrationPoints": [{"px": "a", "py": 1, "dx": "1", "dy": "0"}] * 4})},
        ),
        Case(
            "a parameter with min == max",
            5,
            CAL,
            "min 0.2 must be below max 0.2",
            files={
                "cfg.yaml": _config(
                    replace=(("{value: 0.2, min: 0.001, max: 2.0}", "{value: 0.2, min: 0.2, max: 0.2}"),)
                )
            },
        ),
        Case(
            "a parameter name lmfit refuses",
            5,
            CAL,
            "lambda",
            files={"cfg.yaml": _config(replace=(("a0: a0}", "a0: lambda}"), ("  a0: {value", "  lambda: {value")))},
        ),
        Case(
            "results whose ppc.csv columns are renamed",
            5,
            ["report", "res", "--out", "rep"],
            "ppc.csv",
            build=_results_then(_rename("ppc.csv")),
        ),
        Case(
            "results whose least_squares.best lacks a key",
            5,
            ["report", "res", "--out", "rep"],
            "least_squares.best",
            build=_results_then(_drop_best),
        ),
        Case(
            "--resume with a broken config.yaml",
            5,
            ["calibrate", "--resume", "res"],
            "config.yaml",
            build=_results_then(lambda f: (f / "config.yaml").write_text("a: [\n")),
        ),
        Case(
            "dem run --jobs -1",
            5,
            ["dem", "run", "camp", "--jobs", "-1"],
            "jobs",
            files={"camp/campaign.json": {"x": 1}},
        ),
    ]
    # 6: accepted without notice
    c += [
        Case("a key given twice in a config", 6, CAL, "given twice", files={"cfg.yaml": CONFIG + "name: again\n"}),
        Case(
            "a negative fixed discrepancy",
            6,
            CAL,
            "must be positive",
            files={
                "cfg.yaml": _config(
                    replace=(
                        (
                            "sigma: {value: 0.1, min: 0.001, max: 3.0, prior: log-uniform}",
                            "sigma: {value: -0.1, vary: false}",
                        ),
                    )
                )
            },
        ),
        Case(
            "C_eta mapped onto dry data",
            6,
            CAL,
            "C_eta",
            files={
                "cfg.yaml": _config(
                    replace=(
                        ("{a0: a0}", "{a0: a0, C_eta: c}"),
                        ("  sigma: {", "  c: {value: 247, min: 1, max: 10000}\n  sigma: {"),
                    )
                )
            },
        ),
        Case(
            "the discrepancy set to a physical parameter",
            6,
            CAL,
            "discrepancy",
            files={"cfg.yaml": _config(replace=(("discrepancy: sigma", "discrepancy: a0"),))},
        ),
        Case(
            "a validation entry naming no dataset",
            6,
            CAL,
            "no-such-dataset",
            files={"cfg.yaml": CONFIG + "validation:\n  - {id: no-such-dataset}\n"},
        ),
        Case(
            "a validation entry mapping an unknown material parameter",
            6,
            CAL,
            "a00",
            files={"cfg.yaml": CONFIG + "validation:\n  - {id: granmix-dem-dry, parameters: {a00: a0}}\n"},
        ),
        Case(
            "eval at nu = 0.9",
            6,
            ["eval", "--preset", "chialvo-2012-dry", "--nu", "0.9", "--shear-rate-star", "1e-3"],
            "0.9",
        ),
        Case(
            "data validate of nu = 0.9",
            6,
            ["data", "validate", "ds1"],
            "nu",
            checker=True,
            build=_dataset_then(
                lambda d: (d / "data.csv").write_text("nu,shear_rate_star,tau_star,tau_star_err\n0.9,0.001,1e-3,1e-5\n")
            ),
        ),
        Case(
            "eval at gammadot* = 1e150",
            6,
            ["eval", "--preset", "chialvo-2012-dry", "--nu", "0.5", "--shear-rate-star", "1e150"],
            "rate",
        ),
        Case(
            "import-table with an empty citation",
            6,
            [
                "data",
                "import-table",
                "t.txt",
                "--id",
                "t",
                "--out",
                "out",
                "--citation",
                "",
                "--access-route",
                "r",
                "--attribution",
                "a",
            ],
            "citation",
            files={"t.txt": "# d = 1\n"},
        ),
    ]
    c.append(
        Case(
            "--prior-sensitivity with --no-sampling",
            6,
            CAL + ["--prior-sensitivity"],
            "--prior-sensitivity",
            files={"cfg.yaml": CONFIG},
        )
    )
    far = _wpd(
        datasetColl=[{"name": "nu = 0.6", "axesName": "XY", "data": [{"x": 300, "y": 300}, {"x": 1e9, "y": 250}]}]
    )
    c += [
        Case("WPD points hundreds of decades off their axes", 6, IMPORT, "point 2", files={"p.json": far}),
        Case(
            "import-table with a header key given twice",
            6,
            [
                "data",
                "import-table",
                "t.txt",
                "--id",
                "t",
                "--out",
                "out",
                "--citation",
                "c",
                "--access-route",
                "r",
                "--attribution",
                "a",
            ],
            "given twice",
            files={
                "t.txt": "# d = 1, rhop = 1, e = 0.7, mu = 0.5, K = 1e5, shear rate = 1e-4, e = 0.9\n# nu p s T I\n"
                "0.5 1e-3 5e-4 1e-6 0.01\n"
            },
        ),
        Case(
            "validate of results whose dataset list was emptied",
            8,
            ["validate", "res"],
            "config.yaml",
            build=_results_then(
                lambda f: (f / "config.yaml").write_text(
                    (f / "config.yaml").read_text().split("datasets:")[0] + "datasets: []\nparameters: {}\n"
                )
            ),
        ),
    ]
    # 7: bombs
    bomb = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"{k}: &{k} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n" for p, k in zip("abcdefgh", "bcdefghi")
    )
    c += [
        Case(
            "a YAML alias bomb in name",
            7,
            CAL,
            "name",
            files={"cfg.yaml": bomb + CONFIG.replace("name: probe", "name: *i")},
        ),
        Case(
            "walkers: 1000000", 7, CAL, "walkers", files={"cfg.yaml": CONFIG.replace("walkers: 8", "walkers: 1000000")}
        ),
        Case("dem plan at gammadot* = 1e-300", 7, PLAN[:7] + ["--shear-rate-star", "1e-300"], "gammadot*"),
        Case("dem plan with 10**18 particles", 7, PLAN + ["--n-particles", str(10**18)], "particles"),
        Case("dem plan over a strain of 1e12", 7, PLAN + ["--measure-strain", "1e12"], "strain"),
    ]
    # 8: damaged inputs read as good
    c += [
        Case(
            "an identifiability.csv cut mid-row",
            8,
            ["report", "res", "--out", "rep"],
            "identifiability.csv",
            build=_results_then(_cut_identifiability),
        ),
        Case(
            "a config.yaml truncated where it still parses",
            8,
            ["report", "res", "--out", "rep"],
            "config.yaml",
            build=_results_then(_truncate_config),
        ),
    ]
    return c


SECOND_PASS = _cases()


def main(argv=None) -> int:
    """Run every case; print the outcome of each that is not clear, then the counts per class."""
    import tempfile

    counts: dict = {}
    for case in SECOND_PASS:
        with tempfile.TemporaryDirectory(prefix="granmix-probe2-") as tmp:
            outcome, detail = run_case(case, Path(tmp))
        counts.setdefault(case.group, {}).setdefault(outcome, 0)
        counts[case.group][outcome] += 1
        if outcome != "clear":
            print(f"[{outcome}] (class {case.group}) {case.name}: {detail}")
    total: dict = {}
    for g, cnt in sorted(counts.items()):
        print(f"  class {g}: " + ", ".join(f"{k} {v}" for k, v in sorted(cnt.items())))
        for k, v in cnt.items():
            total[k] = total.get(k, 0) + v
    print(f"{len(SECOND_PASS)} cases: " + ", ".join(f"{k} {v}" for k, v in sorted(total.items())))
    return 0 if set(total) <= {"clear"} else 1


if __name__ == "__main__":
    sys.exit(main())
