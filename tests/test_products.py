"""The declared products are what granmix writes: a calibration's results folder holds exactly the
declared files, each with its required columns or keys, and ``load_results`` checks the same ones."""

import json

import pandas as pd
import pytest

from granmix import products
from granmix.fitting import calibrate, load_results
from granmix.fitting.results import _SUMMARY_SHAPE

from .fitting.test_calibration import config, synthetic_root  # noqa: F401


def test_the_summary_shape_the_reader_checks_is_the_declared_one():
    assert tuple(_SUMMARY_SHAPE) == products.SUMMARY.required


def test_the_file_names_of_one_folder_are_distinct_and_each_format_is_its_suffix():
    for group in (products.RESULTS, products.REPORT, products.CAMPAIGN):
        names = [p.name for p in group]
        assert len(names) == len(set(names)), names
    for p in products.ALL:
        assert p.name.endswith("." + p.format) or (p.format == "csv.gz" and p.name.endswith(".csv.gz")), p.name


def test_a_calibration_writes_only_declared_files_each_with_its_required_columns(synthetic_root, tmp_path):  # noqa: F811
    cfg = config()
    cfg["sampling"].update(steps=200, until_converged=False)
    with pytest.warns(RuntimeWarning, match="do not meet the rule"):
        calibrate(cfg, out=tmp_path / "res", progress=False)
    written = {p.name for p in (tmp_path / "res").iterdir() if p.is_file() and not p.name.startswith(".")}
    declared = {p.name: p for p in products.RESULTS}
    assert written <= set(declared), f"undeclared: {written - set(declared)}"
    # every product a results folder cannot do without is there
    assert {p.name for p in products.RESULTS if not p.optional} <= written
    for name in written:
        p = declared[name]
        if p.format == "csv" and p.required:
            assert set(p.required) <= set(pd.read_csv(tmp_path / "res" / name).columns), name
        if p.format == "json" and p.required:
            assert set(p.required) <= set(json.loads((tmp_path / "res" / name).read_text())), name
    # and the reader refuses a table that lacks a declared column, naming the file and the column
    t = pd.read_csv(products.POINTS.path(tmp_path / "res")).drop(columns=["model"])
    t.to_csv(products.POINTS.path(tmp_path / "res"), index=False)
    with pytest.raises(Exception, match=r"points.csv: missing column\(s\) \['model'\]"):
        load_results(tmp_path / "res")


def test_load_results_reads_every_declared_table_and_refuses_a_friction_laws_file_that_is_not_one(
    synthetic_root,  # noqa: F811
    tmp_path,
):
    cfg = config()
    cfg["sampling"].update(steps=200, until_converged=False)
    with pytest.warns(RuntimeWarning, match="do not meet the rule"):
        calibrate(cfg, out=tmp_path / "res", progress=False)
    # a declared table written beside the results is read, and named by its declaration
    pd.DataFrame({"nu": [0.6], "C_eta": [250.0]}).to_csv(products.C_ETA_LADDER.path(tmp_path / "res"), index=False)
    res = load_results(tmp_path / "res")
    assert res.table(products.C_ETA_LADDER)["C_eta"].tolist() == [250.0]
    assert res.table(products.C_ETA_EQ40) is None and res.friction_laws is None
    products.RESULTS_FRICTION_LAWS.path(tmp_path / "res").write_text(json.dumps({"series": []}))
    with pytest.raises(Exception, match=r"friction_laws.json: not a friction-laws document"):
        load_results(tmp_path / "res")
