"""The alternative rheologies at imposed volume fraction: each law's own definitions hold."""

import numpy as np
import pytest

from granmix.data.laws import boyer_mu_of_Iv, boyer_phi_of_Iv
from granmix.model import StressBasis, presets, steady_shear_star
from granmix.model.rheologies import boyer_trulsson_stresses, mu_i_stresses

BOYER = dict(mu1=0.32, mu2=0.7, K0=0.005, phi_m=0.585)


@pytest.mark.parametrize("J", [1e-4, 1e-3, 1e-2, 1e-1])
def test_boyer_without_inertia_returns_boyers_own_friction_and_viscous_number(J):
    # at the volume fraction Boyer's phi(J) gives for J, the law must return a state with that J
    # (J = eta0 gammadot / p) and Boyer's mu(J) (granmix.data.laws, the published-law dataset's formula)
    nu = float(boyer_phi_of_Iv(J, BOYER["phi_m"]))
    eta0, rate = 2e-3, 3e-4
    tau, p = boyer_trulsson_stresses(nu, rate, eta0, alpha=0.0, **BOYER)
    assert eta0 * rate / p == pytest.approx(J, rel=1e-10)
    assert tau / p == pytest.approx(float(boyer_mu_of_Iv(J, 0.32, 0.7, 0.005, 0.585)), rel=1e-10)


def test_the_dry_limit_of_the_trulsson_law_is_bagnoldian_with_I_squared_equal_K_over_alpha():
    nu, alpha = 0.55, 0.6
    rates = np.array([1e-4, 1e-3, 1e-2])
    tau, p = boyer_trulsson_stresses(nu, rates, 0.0, alpha=alpha, **BOYER)
    K = (BOYER["phi_m"] / nu - 1.0) ** 2
    np.testing.assert_allclose(rates**2 / p, K / alpha, rtol=1e-12)  # I^2 = gammadot*^2 / p*
    np.testing.assert_allclose(tau / rates**2, tau[0] / rates[0] ** 2, rtol=1e-12)  # tau ~ gammadot^2
    mu_c = BOYER["mu1"] + (BOYER["mu2"] - BOYER["mu1"]) / (1 + BOYER["K0"] / K)
    np.testing.assert_allclose(tau / p, mu_c, rtol=1e-12)  # no liquid: the contact friction alone


def test_mu_of_I_law_returns_the_inertial_number_its_dilatancy_gives():
    nu, phi_c, b = 0.56, 0.6, 0.5
    rates = np.array([1e-3, 1e-1])
    tau, p = mu_i_stresses(nu, rates, mu_s=0.38, mu2=0.64, I0=0.28, phi_c=phi_c, b=b)
    inertial = rates / np.sqrt(p)
    np.testing.assert_allclose(inertial, (phi_c - nu) / b, rtol=1e-12)
    np.testing.assert_allclose(tau / p, 0.38 + 0.26 / (1 + 0.28 / inertial), rtol=1e-12)


def test_no_law_returns_a_stress_where_it_has_no_flowing_state():
    tau, p = boyer_trulsson_stresses([0.58, 0.59], 1e-3, 1e-3, alpha=0.5, **BOYER)
    assert np.isfinite(tau[0]) and np.isnan(tau[1]) and np.isnan(p[1])
    tau, p = mu_i_stresses([0.59, 0.61], 1e-3, mu_s=0.38, mu2=0.64, I0=0.28, phi_c=0.6, b=0.5)
    assert np.isfinite(p[0]) and np.isnan(p[1])


def test_parameters_broadcast_walkers_against_points():
    alpha = np.array([[0.1], [1.0], [10.0]])
    tau, p = boyer_trulsson_stresses(np.array([0.5, 0.55]), 1e-3, 0.0, alpha=alpha, **BOYER)
    assert tau.shape == p.shape == (3, 2)
    np.testing.assert_allclose(p[:, 0] / p[0, 0], alpha[:, 0] / alpha[0, 0])  # p linear in alpha when dry


@pytest.mark.parametrize("preset", ["chialvo-2012-dry", "ness-sun-2015"])
def test_stress_basis_pressure_is_the_full_models_granular_normal_stress(preset):
    # independent: the full model evaluated with each a0, against the cheap basis
    m = presets.get(preset)
    nu = np.array([0.5, 0.57, 0.59, 0.62])
    rate = np.array([1e-4, 1e-3, 1e-3, 1e-2])
    basis = StressBasis(m, nu, rate)
    for a0 in (0.05, 0.4):
        full = steady_shear_star(m.with_params(a0=a0), nu, rate).sigma_g_star
        np.testing.assert_allclose(basis.pressure_star(a0), full, rtol=1e-10)
    both = basis.pressure_star(np.array([[0.05], [0.4]]))
    assert both.shape == (2, 4)


def test_the_stress_basis_refuses_parameters_that_are_no_material():
    from granmix._errors import GranmixError

    basis = StressBasis(presets.get("chialvo-2012-dry"), np.array([0.6]), np.array([1e-3]))
    for a0, c_eta in ((-1.0, 247.0), (float("nan"), 247.0), (0.2, 0.0), (0.2, float("inf"))):
        with pytest.raises(GranmixError, match="a0|C_eta"):
            basis.tau_star(a0, c_eta)
    with pytest.raises(GranmixError, match="a0"):
        basis.pressure_star(-0.1)
    # a likelihood that masks such walkers itself may ask for the unchecked value
    assert np.isfinite(basis.tau_star(-1.0, 247.0, checked=False)).all()
