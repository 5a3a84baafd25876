"""The behaviours the paper describes (model-notes.md, last section), checked by slopes and limits."""

import math

import numpy as np
import pytest

import granmix
from granmix.model.kinetic_theory import J_jammed_limit, viscosity_function


def log_slope(y1, y2, x1, x2):
    return math.log(y2 / y1) / math.log(x2 / x1)


def dry():
    return granmix.presets.get("chialvo-2012-dry")


def test_dry_below_nu_c_low_rate_follows_bagnold_scaling():
    # tau* -> gammadot*^2 as the contact-duration correction of eq (23) vanishes
    r = granmix.steady_shear_star(dry(), 0.55, np.array([1e-9, 1e-8, 1e-6, 1e-5]))
    assert log_slope(*r.tau_star[:2], 1e-9, 1e-8) == pytest.approx(2.0, abs=1e-6)
    assert log_slope(*r.tau_star[2:], 1e-6, 1e-5) == pytest.approx(2.0, abs=1e-3)


def test_dry_temperature_scaled_by_rate_squared_is_rate_independent():
    r = granmix.steady_shear_star(dry(), np.array([[0.3], [0.55], [0.62]]), np.array([1e-8, 1e-4, 1e-1]))
    np.testing.assert_allclose(r.T_scaled, r.T_scaled[:, :1] * np.ones((1, 3)), rtol=1e-12)


def test_dry_temperature_above_nu_c_is_independent_of_concentration():
    r = granmix.steady_shear_star(dry(), np.array([0.59, 0.61, 0.64]), 1e-3)
    np.testing.assert_allclose(r.T_scaled, r.T_scaled[0], rtol=1e-12)


@pytest.mark.parametrize("name", granmix.presets.names())
def test_above_nu_c_low_rate_stress_is_rate_independent_plateau(name):
    m = granmix.presets.get(name)
    nu = m.nu_c + 0.02
    rs = np.array([1e-9, 1e-8])
    r = granmix.steady_shear_star(m, nu, rs)
    plateau = m.a0 * 0.02 ** (2 / 3) * m.tan_phi_ss
    np.testing.assert_allclose(r.tau_star, plateau, rtol=1e-4)


def test_saturated_below_nu_c_low_rate_is_newtonian_with_viscosity_eta0_F_eta():
    m = granmix.presets.get("ness-sun-2015")
    r = granmix.steady_shear_star(m, 0.5, np.array([1e-9, 1e-8]))
    assert log_slope(*r.tau_star, 1e-9, 1e-8) == pytest.approx(1.0, abs=1e-4)
    F_eta = viscosity_function(np.array([0.5]), m.nu_c, m.C_eta)[0]
    assert r.apparent_viscosity[0] == pytest.approx(m.eta0_star * F_eta, rel=1e-4)


def test_saturated_temperature_is_smaller_than_dry_at_low_nu_and_low_rate():
    sat = granmix.presets.get("saturated-soil")
    dry_soil = sat.with_params(eta0=0.0)
    nu, rs = np.array([0.3, 0.5]), 1e-7
    assert np.all(granmix.steady_shear_star(sat, nu, rs).T < 0.5 * granmix.steady_shear_star(dry_soil, nu, rs).T)


def test_saturated_and_dry_temperatures_coincide_above_nu_c_or_at_large_rate():
    sat = granmix.presets.get("saturated-soil")
    dry_soil = sat.with_params(eta0=0.0)
    for nu, rs in [(0.6, 1e-4), (0.3, 1e-2)]:
        Ts = granmix.steady_shear_star(sat, nu, rs).T
        Td = granmix.steady_shear_star(dry_soil, nu, rs).T
        assert Ts == pytest.approx(Td, rel=1e-2)


def test_liquid_stress_dominates_below_nu_c_at_rate_1e_6_for_saturated_soil():
    r = granmix.steady_shear_star(granmix.presets.get("saturated-soil"), np.array([0.3, 0.5, 0.58]), 1e-6)
    assert np.all(r.tau_l > r.tau_col) and np.all(r.regime == "Newtonian")


def test_larger_eta0_widens_the_newtonian_range():
    # transition rate where tau_l = tau_col, for nu = 0.58 (Fig 11a): grows with eta0
    sat = granmix.presets.get("saturated-soil")
    rs = np.logspace(-9, -1, 400)

    def transition(eta0):
        r = granmix.steady_shear_star(sat.with_params(eta0=eta0), 0.58, rs)
        return rs[np.argmax(r.tau_col > r.tau_l)]

    t = [transition(e) for e in (1e-4, 1e-3, 1e-2)]
    assert t[0] < t[1] < t[2]


def test_newtonian_to_bagnold_transition_as_rate_grows_below_nu_c():
    m = granmix.presets.get("ness-sun-2015")
    rs = np.array([1e-9, 1e-8, 1e-2, 3e-2])
    r = granmix.steady_shear_star(m, 0.45, rs)
    assert log_slope(r.tau_star[0], r.tau_star[1], rs[0], rs[1]) == pytest.approx(1.0, abs=1e-3)
    assert log_slope(r.tau_star[2], r.tau_star[3], rs[2], rs[3]) > 1.75
    assert r.regime[0] == "Newtonian" and r.regime[-1] == "Bagnoldian"


def test_dry_material_is_the_limit_of_saturated_as_eta0_tends_to_zero():
    sat = granmix.presets.get("ness-sun-2015")
    nu = np.array([0.3, 0.5, 0.57, 0.6])
    rs = np.array([[1e-4], [1e-2]])
    ref = granmix.steady_shear_star(sat.with_params(eta0=0.0), nu, rs)
    errs = []
    for eta0 in (1e-8, 1e-10, 1e-12):
        r = granmix.steady_shear_star(sat.with_params(eta0=eta0), nu, rs)
        errs.append(np.max(np.abs(r.tau / ref.tau - 1)))
    # first order in eta0: each factor 100 in eta0 shrinks the difference ~100-fold
    assert errs[0] / errs[1] == pytest.approx(100, rel=0.01) and errs[1] / errs[2] == pytest.approx(100, rel=0.01)
    assert errs[2] < 1e-6


@pytest.mark.parametrize("nu", [0.59, 0.6, 0.62])
def test_eq40_tau_star_is_exactly_linear_above_nu_c_with_the_stated_slope(nu):
    m = granmix.presets.get("ness-sun-2015")
    rs = np.array([1e-4, 3e-3, 1e-2, 5e-2])
    r = granmix.steady_shear_star(m, nu, rs)
    slope = 2 / (3 * math.sqrt(math.pi)) * nu * J_jammed_limit(m.e_n) + m.C_eta * m.eta0_star
    intercept = m.a0 * (nu - m.nu_c) ** (2 / 3) * m.tan_phi_ss
    np.testing.assert_allclose(r.tau_star, intercept + slope * rs, rtol=1e-12)


def test_appendix_friction_formula_is_about_5_percent_above_table_1():
    m = dry()
    r = granmix.steady_shear_star(m, 0.6, 1e-4)
    tan_phi = 4 * J_jammed_limit(m.e_n) / (5 * math.sqrt(math.pi) * (1 + m.e_n)) * m.d * r.shear_rate / math.sqrt(r.T)
    assert tan_phi == pytest.approx(0.406, abs=0.001)  # model-notes.md
    assert tan_phi / 0.386 - 1 == pytest.approx(0.05, abs=0.01)  # Table 1: 0.386 for mu = 0.5


def test_appendix_friction_function_matches_the_direct_evaluation():
    from granmix.model.friction import appendix_tan_phi_ss

    assert appendix_tan_phi_ss(dry()) == pytest.approx(0.406, abs=0.001)
    # and it is a material constant: the same from the full solution at another nu and rate
    m = dry()
    r = granmix.steady_shear_star(m, 0.63, 1e-2)
    direct = 4 * J_jammed_limit(m.e_n) / (5 * math.sqrt(math.pi) * (1 + m.e_n)) * m.d * r.shear_rate / math.sqrt(r.T)
    assert appendix_tan_phi_ss(m) == pytest.approx(direct, rel=1e-12)
