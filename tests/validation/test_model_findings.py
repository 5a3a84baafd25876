"""The model's viscous-to-inertial crossover and Bagnold coefficient beside the DEM's."""

import numpy as np
import pandas as pd
import pytest

from granmix.analysis.suspension import viscous_limit_fit
from granmix.model import presets, steady_shear_star
from granmix.validation.model_findings import crossover_findings, model_bagnold_coefficient, model_crossover_stokes

NS = presets.get("ness-sun-2015")


def _parts(st, nu=0.5, rate=1e-3):
    r = steady_shear_star(NS.with_params(eta0=rate / st), np.array([nu]), np.array([rate]))
    return float(r.tau_col[0]), float(r.tau_l[0])


def test_at_the_models_crossover_its_collisional_and_liquid_stresses_are_equal():
    st = model_crossover_stokes(NS, 0.5)
    assert st is not None
    col, liq = _parts(st)
    assert col == pytest.approx(liq, rel=1e-8)
    # below it the liquid carries more, above it the collisions do
    lo, hi = _parts(st / 10), _parts(st * 10)
    assert lo[0] < lo[1] and hi[0] > hi[1]


def test_the_models_dry_limit_is_bagnoldian_at_low_rate():
    b4 = model_bagnold_coefficient(NS, 0.5, rate=1e-4)
    b5 = model_bagnold_coefficient(NS, 0.5, rate=1e-5)
    assert b4 == pytest.approx(b5, rel=1e-3)
    r = steady_shear_star(NS.with_params(eta0=0.0), np.array([0.5]), np.array([1e-4]))
    assert b4 == pytest.approx(float(r.tau_star[0]) / 1e-8, rel=1e-12)


def test_the_dem_crossover_is_one_over_alpha_and_its_bagnold_coefficient_eta_v_alpha():
    st = np.array([0.05, 0.15, 0.5, 1.5])
    frame = pd.DataFrame({"St": st, "eta_r": 7.0 * (1 + 0.5 * st), "eta_r_sem": 0.01 * 7.0 * (1 + 0.5 * st)})
    fit = viscous_limit_fit(frame)
    (f,) = crossover_findings({"0.5": fit}, NS)
    assert f["crossover_St_dem"] == pytest.approx(2.0, rel=1e-9)
    assert f["bagnold_dem"] == pytest.approx(3.5, rel=1e-9)
    assert f["crossover_St_model"] == pytest.approx(model_crossover_stokes(NS, 0.5), rel=1e-12)
    assert "eq" in f["equation"] and "St = 2" in f["text"]


def test_dry_partners_bagnold_coefficient_is_set_beside_the_models_dry_limit_with_their_ratio():
    from granmix.validation.model_findings import bagnold_findings

    # a dry partner series exactly on tau* = B gammadot*^2 with B three times the model's (as the map finds)
    b_model = float(steady_shear_star(NS.with_params(eta0=0.0), np.array([0.5]), np.array([1e-4])).tau_star[0] / 1e-8)
    inertial = {"0.5": {"bagnold_dry": 3 * b_model, "bagnold_dry_err": 0.1, "n_dry": 3}}
    (f,) = bagnold_findings(inertial, NS)
    assert f["bagnold_model"] == pytest.approx(b_model, rel=1e-12)
    assert f["ratio"] == pytest.approx(1 / 3)
    assert "eq (21)" in f["equation"] and "x0.33" in f["text"]


def test_a_viscous_limit_whose_alpha_is_not_resolved_from_zero_gives_a_crossover_bound_only():
    fit = {"alpha": 0.04, "alpha_err": 0.09, "eta_v": 150.0, "eta_v_err": 14.0}
    (f,) = crossover_findings({"0.55": fit}, NS)
    assert f["crossover_St_dem"] is None and f["bagnold_dem"] is None
    assert f["crossover_St_dem_lower"] == pytest.approx(1 / (0.04 + 2 * 0.09))
    assert "only bounded" in f["text"] and "St > 4.55" in f["text"]
