"""Dataset format, registry, Boyer law, slots, WebPlotDigitizer import, bad inputs."""

import json
import math

import numpy as np
import pandas as pd
import pytest

import granmix.data as gd
from granmix.cli import main
from granmix.data.dataset import DatasetError, read_dataset, write_dataset
from granmix.data.laws import boyer_relative_viscosity
from granmix.data.wpd import WPDError, read_wpd_csv, read_wpd_project


def test_list_shows_slots_as_empty_and_the_boyer_law_with_points():
    recs = {r["id"]: r for r in gd.list()}
    for slot in ("chialvo-2012-fig7a", "ness-sun-2015-fig8a", "fall-2010-fig4"):
        assert recs[slot]["empty"] and recs[slot]["n_points"] == 0 and recs[slot]["kind"] == "digitised"
    assert recs["boyer-2011-law"]["kind"] == "published-law" and recs["boyer-2011-law"]["n_points"] == 29


def test_empty_slot_refuses_to_be_used_as_data():
    with pytest.raises(gd.EmptyDatasetError, match="import-wpd"):
        gd.load("chialvo-2012-fig7a").require_points()


def test_boyer_law_values_follow_the_stated_formula():
    t = gd.load("boyer-2011-law").table
    phi = 0.5
    q = phi / (0.585 - phi)
    expected = 1 + 2.5 * phi / (1 - phi / 0.585) + (0.32 + 0.38 / (1 + 0.005 * q * q)) * q * q
    assert t.loc[np.isclose(t["nu"], 0.5), "relative_viscosity"].item() == pytest.approx(expected, rel=1e-9)


def test_boyer_uncertainty_is_the_propagated_phi_m_and_mu1_error():
    t = gd.load("boyer-2011-law").table
    phi, h = 0.45, 1e-6
    d_phim = (boyer_relative_viscosity(phi, phi_m=0.585 + h) - boyer_relative_viscosity(phi, phi_m=0.585 - h)) / (2 * h)
    d_mu1 = (boyer_relative_viscosity(phi, mu1=0.32 + h) - boyer_relative_viscosity(phi, mu1=0.32 - h)) / (2 * h)
    expected = math.hypot(0.002 * d_phim, 0.03 * d_mu1)
    assert t.loc[np.isclose(t["nu"], phi), "relative_viscosity_err"].item() == pytest.approx(expected, rel=1e-5)


def test_boyer_phi_of_Iv_inverse_is_consistent():
    t = gd.load("boyer-2011-law").table
    np.testing.assert_allclose(0.585 / (1 + np.sqrt(t["viscous_number"])), t["nu"], rtol=1e-8)  # CSV keeps 10 digits


def _meta(did, cols):
    return {
        "id": did,
        "title": "t",
        "kind": "simulated",
        "citation": {"authors": "a", "year": 1},
        "source": "test",
        "material": "ness-sun-2015",
        "columns": {c: {"unit": "-"} for c in cols},
        "dimensionless": {},
        "uncertainty": {"tau_star": {"relative": 0.1, "source": "test"}},
        "licence": "CC0",
        "provenance": {},
    }


def test_user_folder_dataset_behaves_like_a_shipped_one(tmp_path, monkeypatch):
    df = pd.DataFrame({"nu": [0.5, 0.6], "shear_rate_star": [1e-3, 1e-3], "tau_star": [1e-4, 1e-2]})
    write_dataset(tmp_path / "mine", _meta("mine", df.columns), df)
    monkeypatch.setenv("GRANMIX_DATA_PATH", str(tmp_path))
    d = gd.load("mine")
    assert d.n_points == 2 and d.material.mu == 1.0
    np.testing.assert_allclose(d.uncertainty("tau_star"), [1e-5, 1e-3])
    assert "mine" in {r["id"] for r in gd.list()}


@pytest.mark.parametrize(
    "csv_text,message",
    [
        ("nu,shear_rate_star\n0.5,1e-3\n", "missing column"),
        ("nu,shear_rate_star,tau_star,extra\n0.5,1e-3,1e-4,1\n", "not declared"),
        ("nu,shear_rate_star,tau_star\n0.5,1e-3,nan\n", "NaN"),
        ("nu,shear_rate_star,tau_star\n1.5,1e-3,1e-4\n", "nu = 1.5"),
        ("nu,shear_rate_star,tau_star\n0.5,-1e-3,1e-4\n", "log axes need positive"),
        ("nu,shear_rate_star,tau_star\n0.5,1e-3,abc\n", "not a number"),
        ("nu,shear_rate_star,tau_star\n0.5,1e-3,1e-4\n0.5,1e-3,2e-4\n", "duplicate point"),
    ],
)
def test_malformed_table_is_refused_naming_file_and_line(tmp_path, csv_text, message):
    d = tmp_path / "bad"
    d.mkdir()
    (d / "metadata.json").write_text(json.dumps(_meta("bad", ["nu", "shear_rate_star", "tau_star"])))
    (d / "data.csv").write_text(csv_text)
    with pytest.raises(DatasetError, match=message) as exc:
        read_dataset(d)
    assert "data.csv:" in str(exc.value)


def test_wrong_unit_and_unknown_material_are_refused(tmp_path):
    meta = _meta("bad", ["nu", "shear_rate", "tau_star"])
    meta["columns"]["shear_rate"] = {"unit": "Hz"}
    meta["material"] = "no-such-preset"
    d = tmp_path / "bad"
    d.mkdir()
    (d / "metadata.json").write_text(json.dumps(meta))
    (d / "data.csv").write_text("nu,shear_rate,tau_star\n0.5,1,1e-4\n")
    msg = "; ".join(gd.validate_dataset_folder(d))
    assert "expected '1/s'" in msg and "unknown preset" in msg


def _wpd_v4(log):
    # axes: x from px 100 -> 500 maps 1e-4 -> 1e0 (or 0 -> 4 linear); y from py 400 -> 100 maps 1e-6 -> 1e-2
    xs = (1e-4, 1.0) if log else (0.0, 4.0)
    ys = (1e-6, 1e-2) if log else (0.0, 3.0)
    cal = [
        {"px": 100, "py": 400, "dx": str(xs[0]), "dy": "0"},
        {"px": 500, "py": 400, "dx": str(xs[1]), "dy": "0"},
        {"px": 100, "py": 400, "dx": "0", "dy": str(ys[0])},
        {"px": 100, "py": 100, "dx": "0", "dy": str(ys[1])},
    ]
    return {
        "version": [4, 2],
        "axesColl": [{"name": "XY", "type": "XYAxes", "isLogX": log, "isLogY": log, "calibrationPoints": cal}],
        "datasetColl": [
            {"name": "nu = 0.58", "axesName": "XY", "data": [{"x": 300, "y": 250}, {"x": 200, "y": 100}]},
            {"name": "nu=0.60", "axesName": "XY", "data": [{"x": 500, "y": 400}]},
        ],
    }


def test_wpd_project_log_axes_values_from_pixels(tmp_path):
    f = tmp_path / "p.json"
    f.write_text(json.dumps(_wpd_v4(True)))
    s = read_wpd_project(f)
    # pixel 300 is half-way in log10 between 1e-4 and 1: 1e-2; pixel y 250 half-way between 1e-6 and 1e-2: 1e-4
    np.testing.assert_allclose(s[0]["x"], [1e-2, 1e-3], rtol=1e-12)
    np.testing.assert_allclose(s[0]["y"], [1e-4, 1e-2], rtol=1e-12)
    # 1 pixel on a log axis spanning 4 decades over 300 px: relative error ln(10) * 4 / 300
    np.testing.assert_allclose(s[0]["y_err"] / s[0]["y"], math.log(10) * 4 / 300, rtol=1e-12)


def test_wpd_project_linear_axes_and_stored_values_cross_check(tmp_path):
    doc = _wpd_v4(False)
    doc["datasetColl"][0]["data"][0]["value"] = [2.0, 1.5]
    doc["datasetColl"][0]["data"][1]["value"] = [1.0, 3.0]
    f = tmp_path / "p.json"
    f.write_text(json.dumps(doc))
    s = read_wpd_project(f)
    np.testing.assert_allclose(s[0]["x"], [2.0, 1.0])
    np.testing.assert_allclose(s[0]["y"], [1.5, 3.0])
    doc["datasetColl"][0]["data"][0]["value"] = [2.5, 1.5]
    f.write_text(json.dumps(doc))
    with pytest.raises(WPDError, match="differ from the stored"):
        read_wpd_project(f)


def test_wpd_old_layout_under_wpd_key(tmp_path):
    doc = _wpd_v4(True)
    old = {
        "wpd": {
            "version": [3, 8],
            "axesColl": doc["axesColl"],
            "dataSeries": [{"name": "0.58", "data": doc["datasetColl"][0]["data"]}],
        }
    }
    f = tmp_path / "old.json"
    f.write_text(json.dumps(old))
    s = read_wpd_project(f)
    np.testing.assert_allclose(s[0]["x"], [1e-2, 1e-3], rtol=1e-12)


def test_wpd_csv_export_all_and_log_axis_negative_value_refused(tmp_path):
    f = tmp_path / "e.csv"
    f.write_text("nu = 0.58,,nu = 0.60,\nX,Y,X,Y\n1e-3,1e-5,1e-3,2e-5\n1e-2,1e-3,,\n")
    s = read_wpd_csv(f, rel_error=0.05)
    assert [x["label"] for x in s] == ["nu = 0.58", "nu = 0.60"]
    np.testing.assert_allclose(s[0]["y"], [1e-5, 1e-3])
    f.write_text("nu = 0.58,\nX,Y\n1e-3,-1e-5\n")
    with pytest.raises(WPDError, match=r"e.csv:3.*not positive on a log axis"):
        read_wpd_csv(f, rel_error=0.05)


def test_import_wpd_writes_a_dataset_that_loads_back(tmp_path, capsys):
    f = tmp_path / "p.json"
    f.write_text(json.dumps(_wpd_v4(True)))
    rc = main(
        [
            "data",
            "import-wpd",
            str(f),
            "--id",
            "my-fig",
            "--x",
            "shear_rate_star",
            "--y",
            "tau_star",
            "--material",
            "chialvo-2012-dry",
            "--out",
            str(tmp_path / "ds"),
        ]
    )
    assert rc == 0
    gd.add_path(tmp_path / "ds")
    d = gd.load("my-fig")
    assert d.kind == "digitised" and d.n_points == 3
    np.testing.assert_allclose(sorted(d.table["tau_star"]), [1e-6, 1e-4, 1e-2], rtol=1e-12)
    assert (d.path / "source" / "p.json").exists()


def test_import_with_unparsable_series_label_writes_nothing(tmp_path):
    doc = _wpd_v4(True)
    doc["datasetColl"][0]["name"] = "dense run"
    f = tmp_path / "p.json"
    f.write_text(json.dumps(doc))
    rc = main(
        [
            "data",
            "import-wpd",
            str(f),
            "--id",
            "x",
            "--x",
            "shear_rate_star",
            "--y",
            "tau_star",
            "--out",
            str(tmp_path / "ds"),
        ]
    )
    assert rc == 2
    assert not (tmp_path / "ds" / "x").exists()


def test_data_list_json_has_required_fields(capsys):
    assert main(["data", "list", "--json"]) == 0
    recs = json.loads(capsys.readouterr().out)
    assert all({"id", "kind", "citation", "n_points"} <= set(r) for r in recs)


def test_missing_unit_and_missing_uncertainty_source_are_refused(tmp_path):
    meta = _meta("bad", ["nu", "shear_rate_star", "tau_star"])
    meta["columns"]["tau_star"] = {"description": "no unit given"}
    meta["uncertainty"]["tau_star"] = {"relative": 0.1}
    d = tmp_path / "bad"
    d.mkdir()
    (d / "metadata.json").write_text(json.dumps(meta))
    (d / "data.csv").write_text("nu,shear_rate_star,tau_star\n0.5,1e-3,1e-4\n")
    msg = "; ".join(gd.validate_dataset_folder(d))
    assert "'tau_star' has no unit" in msg and "does not say where it comes from" in msg
    assert "metadata.json" in msg


def test_validate_command_reports_problems_and_exits_nonzero(tmp_path, capsys):
    d = tmp_path / "bad"
    d.mkdir()
    (d / "metadata.json").write_text("{not json")
    (d / "data.csv").write_text("nu\n")
    assert main(["data", "validate", str(d)]) == 1
    out = capsys.readouterr().out
    assert "metadata.json:1: invalid JSON" in out and "1 problem" in out


def test_dimensional_columns_convert_with_the_dataset_material(tmp_path):
    # saturated soil: k_n = pi d E_p / 4 = 3.1416e5 N/m, k_n / d = 3.1416e8 Pa,
    # rate scale sqrt(k_n / (rho_p d^3)) = sqrt(3.1416e5 / 2.5e-6) = 3.5449e5 1/s
    df = pd.DataFrame({"nu": [0.5], "shear_rate": [3.5449077e3], "tau": [3.1415927e4]})
    meta = _meta("si", df.columns)
    meta["material"] = "saturated-soil"
    meta["columns"]["shear_rate"]["unit"] = "1/s"
    meta["columns"]["tau"]["unit"] = "Pa"
    meta["uncertainty"] = {"tau": {"relative": 0.1, "source": "test"}}
    write_dataset(tmp_path / "si", meta, df)
    out = read_dataset(tmp_path / "si").with_dimensionless()
    assert out["shear_rate_star"].item() == pytest.approx(1e-2, rel=1e-6)
    assert out["tau_star"].item() == pytest.approx(1e-4, rel=1e-6)


def test_wpd_calibration_values_written_as_powers_of_ten_are_read(tmp_path):
    doc = _wpd_v4(True)
    doc["axesColl"][0]["calibrationPoints"][0]["dx"] = "10^-4"
    f = tmp_path / "p.json"
    f.write_text(json.dumps(doc))
    np.testing.assert_allclose(read_wpd_project(f)[0]["x"], [1e-2, 1e-3], rtol=1e-12)


def _wpd3(log=True, is_log="true"):
    """A project in WebPlotDigitizer 3.x's own layout: values as strings, as its save code writes them."""
    cal = [
        {"px": "100", "py": "500", "dx": "1e-4", "dy": "0"},
        {"px": "500", "py": "500", "dx": "1e-2", "dy": "0"},
        {"px": "100", "py": "500", "dx": "0", "dy": "1e-6"},
        {"px": "100", "py": "100", "dx": "0", "dy": "1e-2"},
    ]
    if not log:
        cal = [
            dict(
                c,
                dx=c["dx"].replace("1e-4", "1").replace("1e-2", "3"),
                dy=c["dy"].replace("1e-6", "10").replace("1e-2", "50"),
            )
            for c in cal
        ]
    return {
        "wpd": {
            "version": [3, 8],
            "axesType": "XYAxes",
            "axesParameters": {"isLogX": is_log, "isLogY": is_log},
            "calibration": cal,
            "dataSeries": [
                {
                    "name": "nu = 0.58",
                    "data": [{"x": "300", "y": "300", "value": None}, {"x": "500", "y": "100", "value": None}],
                }
            ],
        }
    }


def test_wpd_3x_layout_is_read_with_its_string_values_and_flags(tmp_path):
    import json

    from granmix.data.wpd import read_wpd_project

    f = tmp_path / "v3.json"
    f.write_text(json.dumps(_wpd3()))
    (s,) = read_wpd_project(f)
    # pixel (300, 300): half way along both log axes: x = 10^-3, y = 10^-4; (500, 100): the far corners
    assert np.allclose(s["x"], [1e-3, 1e-2]) and np.allclose(s["y"], [1e-4, 1e-2])
    assert s["log_x"] and s["log_y"]
    # a string "false" is a linear axis, not a log one: x = 1 + 0.5 (3 - 1) = 2, y = 10 + 0.5 (50 - 10) = 30
    f.write_text(json.dumps(_wpd3(log=False, is_log="false")))
    (s,) = read_wpd_project(f)
    assert not s["log_x"] and np.allclose(s["x"], [2.0, 3.0]) and np.allclose(s["y"], [30.0, 50.0])
    f.write_text(json.dumps(_wpd3(is_log="maybe")))
    with pytest.raises(Exception, match="isLogX = 'maybe' is not true or false"):
        read_wpd_project(f)


def test_filling_a_shipped_slot_keeps_its_citation_figure_and_material_and_the_x_error(tmp_path):
    import json

    from granmix.cli import main
    from granmix.data.dataset import read_dataset

    f = tmp_path / "v3.json"
    f.write_text(json.dumps(_wpd3()))
    args = [
        "data",
        "import-wpd",
        str(f),
        "--id",
        "chialvo-2012-fig7a",
        "--x",
        "shear_rate_star",
        "--y",
        "tau_star",
        "--series-param",
        "nu",
        "--out",
        str(tmp_path / "ds"),
    ]
    assert main(args) == 0
    ds = read_dataset(tmp_path / "ds" / "chialvo-2012-fig7a")
    slot = gd.load("chialvo-2012-fig7a")
    assert ds.metadata["citation"] == slot.metadata["citation"] and ds.metadata["source"] == slot.metadata["source"]
    assert ds.metadata["material"] == "chialvo-2012-dry"
    assert "shear_rate_star_err" in ds.table and (ds.table["shear_rate_star_err"] > 0).all()
    # the slot's axes are fixed: another y column is refused
    assert main(args[:7] + ["--y", "p_star"] + args[9:]) == 2


def test_a_users_dataset_that_replaces_a_shipped_id_is_said_and_recorded(tmp_path, caplog):
    import logging
    import shutil

    from granmix.data import registry

    shutil.copytree(registry.SHIPPED / "granmix-dem-dry", tmp_path / "granmix-dem-dry")
    gd.add_path(tmp_path)
    registry._WARNED.discard("granmix-dem-dry")
    with caplog.at_level(logging.WARNING, logger="granmix"):
        d = gd.load("granmix-dem-dry")
    assert d.path == tmp_path / "granmix-dem-dry"
    assert any("not the shipped one" in r.getMessage() for r in caplog.records)
    from granmix.fitting.results import shadows_shipped

    assert shadows_shipped("granmix-dem-dry", d.path) and not shadows_shipped(
        "granmix-dem-dry", registry.SHIPPED / "granmix-dem-dry"
    )


def test_a_dataset_pattern_expands_to_the_matching_ids_in_order_and_an_unmatched_one_is_refused():
    from granmix.data.registry import UnknownDatasetError, expand_ids

    ids = expand_ids(["granmix-dem-paired-ns2015-*", "granmix-dem-dry"])
    assert ids == ["granmix-dem-paired-ns2015-eta0.00215", "granmix-dem-paired-ns2015-eta0.0043", "granmix-dem-dry"]
    assert expand_ids(["granmix-dem-dry", "granmix-dem-d?y"]) == ["granmix-dem-dry"]  # each id once
    with pytest.raises(UnknownDatasetError, match="no-such-"):
        expand_ids(["no-such-*"])


def test_a_misspelt_dataset_id_gets_a_short_error_that_names_the_id_it_was_likely_meant_to_be():
    from granmix.data import list_datasets
    from granmix.data.registry import UnknownDatasetError, find

    with pytest.raises(UnknownDatasetError) as err:
        find("granmix-dem-lubricatd")
    msg = str(err.value)
    assert "'granmix-dem-lubricatd'" in msg and "did you mean granmix-dem-lubricated" in msg
    assert "\n" not in msg and len(msg) < 250  # the full list of ids would be thousands of characters
    assert f"{len(list_datasets())} are known" in msg
    with pytest.raises(UnknownDatasetError, match="'zzz'; [0-9]+ are known"):  # nothing close: no guess
        find("zzz")


def test_every_simulated_dataset_cites_its_protocols_reference_and_says_it_is_ours():
    """A reader of the report's Sources list sees, for each of our datasets, the reference of the
    protocol that made it, and that the points are not the cited paper's. Protocols derived from
    one base (micro-parameters changed) share one citation, so the list names each base once."""
    titles = {}
    for info in gd.list_datasets():
        if info["kind"] != "simulated":
            continue
        ds = gd.load(info["id"])
        c = ds.metadata["citation"]
        assert c["authors"] == "granmix contributors" and "NOT the points of" in c["note"], ds.id
        src = ds.metadata.get("source", "")
        if " of granmix.dem.protocols (" not in src:  # the paired tables cite the pairing
            continue
        reference = src.split(" of granmix.dem.protocols (", 1)[1][:-1]
        assert c["title"] == f"Reproduction DEM runs with LAMMPS: {reference}", ds.id
        titles[ds.id] = c["title"]
    # the saturated reference at 30-odd liquids: one dataset, one citation
    assert "granmix-dem-viscous-ns2015" in titles
