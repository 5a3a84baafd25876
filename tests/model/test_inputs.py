"""Bad input raises a clear error; the API and CLI entry points exist as documented."""

import json
import math

import numpy as np
import pytest

import granmix
from granmix.cli import main


@pytest.mark.parametrize("nu", [0.0, -0.1, 1.0, 1.5, float("nan"), float("inf")])
def test_concentration_outside_open_unit_interval_is_refused(nu):
    with pytest.raises(ValueError, match="concentration"):
        granmix.steady_shear_star(granmix.presets.get("ness-sun-2015"), nu, 1e-3)


@pytest.mark.parametrize("rate", [0.0, -1e-3, float("nan"), float("inf")])
def test_non_positive_or_non_finite_shear_rate_is_refused(rate):
    m = granmix.presets.get("saturated-soil")
    with pytest.raises(ValueError, match="shear rate"):
        granmix.steady_shear(m, 0.5, rate)
    with pytest.raises(ValueError, match="shear rate"):
        granmix.steady_shear_star(m, 0.5, rate)


def test_error_names_the_offending_value_and_index():
    with pytest.raises(ValueError, match=r"1\.2.*index 2"):
        granmix.steady_shear_star(granmix.presets.get("ness-sun-2015"), [0.3, 0.4, 1.2], 1e-3)


def test_unknown_preset_is_refused_with_suggestion():
    with pytest.raises(ValueError, match="did you mean 'ness-sun-2015'"):
        granmix.presets.get("ness-sun-2016")


@pytest.mark.parametrize("param,value", [("e_n", 1.2), ("d", 0.0), ("eta0", -1.0), ("nu_c", 0.7), ("mu", float("nan"))])
def test_material_refuses_values_outside_their_range_naming_the_parameter(param, value):
    with pytest.raises(ValueError, match=param):
        granmix.presets.get("saturated-soil").with_params(**{param: value})


def test_material_copy_changes_only_the_requested_parameter():
    m = granmix.presets.get("ness-sun-2015")
    m2 = m.with_params(a0=0.3)
    assert m2.a0 == 0.3 and m.a0 == 0.25 and m2.C_eta == m.C_eta
    with pytest.raises(ValueError, match="unknown"):
        m.with_params(a00=1)


def test_saturated_soil_preset_gives_eta0_star_near_table_1_value():
    # Table 1: eta0 / sqrt(rho_p d k_n) = 1e-6 for d = 1 mm, rho_p = 2500, E_p = 400 MPa, water
    m = granmix.presets.get("saturated-soil")
    assert m.k_n == pytest.approx(math.pi * 1e-3 * 400e6 / 4)
    assert m.eta0_star == pytest.approx(1e-6, rel=0.15)


def test_fall_preset_marks_unstated_values_as_assumed():
    p = granmix.presets.describe("fall-2010")
    for k in ("e_n", "mu", "a0", "C_eta"):
        assert p.provenance(k) == "assumed"
    for k in ("d", "rho_p", "E_p", "eta0", "nu_c"):
        assert p.provenance(k) == "given"


def test_dimensionless_presets_have_unit_stiffness():
    for name in ("chialvo-2012-dry", "ness-sun-2015"):
        m = granmix.presets.get(name)
        assert m.k_n == pytest.approx(1.0, rel=1e-15) and m.rate_scale == pytest.approx(1.0, rel=1e-15)


def test_result_converts_to_frame_with_dimensionless_columns():
    r = granmix.steady_shear_star(granmix.presets.get("ness-sun-2015"), [[0.5], [0.6]], [1e-5, 1e-2])
    df = r.to_frame()
    assert len(df) == 4
    for c in ("tau_star", "T_scaled", "tau_qs_star", "regime", "tau", "T"):
        assert c in df.columns
    np.testing.assert_allclose(df["tau_star"], r.tau_star.ravel())


def test_eval_json_has_required_records(capsys):
    rc = main(
        ["eval", "--preset", "ness-sun-2015", "--nu", "0.5", "0.6", "--shear-rate-star", "1e-5", "1e-2", "--json"]
    )
    assert rc == 0
    recs = json.loads(capsys.readouterr().out)
    assert len(recs) == 4
    need = {
        "nu",
        "shear_rate_star",
        "tau_star",
        "tau_qs_star",
        "tau_col_star",
        "tau_l_star",
        "sigma_g_star",
        "T_scaled",
        "regime",
    }
    assert need <= set(recs[0])
    by = {(r["nu"], r["shear_rate_star"]): r for r in recs}
    assert by[(0.6, 1e-5)]["regime"] == "solid-like"
    assert by[(0.5, 1e-5)]["regime"] == "Newtonian"
    r = by[(0.5, 1e-2)]
    assert r["tau_star"] == pytest.approx(r["tau_qs_star"] + r["tau_col_star"] + r["tau_l_star"], rel=1e-12)


def test_cli_bad_input_prints_one_line_and_exits_2(capsys):
    assert main(["eval", "--preset", "ness-sun-2015", "--nu", "1.3", "--shear-rate-star", "1e-3"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("granmix: error:") and "\n" not in err and "1.3" in err
    assert main(["eval", "--preset", "nope", "--nu", "0.5", "--shear-rate", "1"]) == 2


def test_eval_param_override_changes_the_plateau_linearly_in_a0(capsys):
    import json as _json

    args = ["eval", "--preset", "chialvo-2012-dry", "--nu", "0.6", "--shear-rate-star", "1e-9", "--json"]
    assert main(args) == 0
    base = _json.loads(capsys.readouterr().out)[0]["tau_qs_star"]
    assert main(args + ["--param", "a0=0.4"]) == 0
    doubled = _json.loads(capsys.readouterr().out)[0]["tau_qs_star"]
    assert doubled == pytest.approx(2 * base, rel=1e-12)  # eq (19): tau_qs is proportional to a0
    assert main(args + ["--param", "a0"]) == 2
    assert main(args + ["--param", "mu=-1"]) == 2


@pytest.mark.parametrize(
    "args",
    [
        ["--shear-rate-star", "1e-200"],
        ["--shear-rate-star", "1e-3", "--param", "d=1e-300"],
        ["--shear-rate-star", "1e-3", "--param", "rho_p=1e300"],
    ],
)
def test_inputs_the_model_cannot_represent_are_refused_not_printed_as_nan(args, capsys):
    from granmix.cli import main

    assert main(["eval", "--preset", "fall-2010", "--nu", "0.5", "--json", *args]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and len(captured.err.strip().splitlines()) == 1
    assert "double precision" in captured.err
