"""The eq (27) solver against an independent scalar brentq transcription, and its closed forms."""

import math

import numpy as np
import pytest

import granmix
from granmix.model.kinetic_theory import CollisionalCoefficients
from granmix.model.scalar_reference import reference_point

PRESETS = granmix.presets.names()


@pytest.mark.parametrize("name", PRESETS)
def test_temperature_matches_scalar_brentq_to_1e12_over_whole_range(name):
    m = granmix.presets.get(name)
    rng = np.random.default_rng(sum(map(ord, name)))  # deterministic (hash() is salted per process)
    nu = np.concatenate([rng.uniform(0.01, 0.74, 300), [0.01, 0.4, m.nu_c - 1e-9, m.nu_c, m.nu_c + 1e-9, 0.74]])
    rate_star = 10.0 ** rng.uniform(-12.0, 2.0, nu.size)
    rate_star[:4] = [1e-12, 1e2, 1e-12, 1e2]
    res = granmix.steady_shear_star(m, nu, rate_star)
    for i in range(nu.size):
        ref = reference_point(m, float(nu[i]), float(res.shear_rate[i]))
        assert res.T[i] == pytest.approx(ref["T"], rel=1e-12, abs=0.0), (nu[i], rate_star[i])
        assert res.tau[i] == pytest.approx(ref["tau"], rel=1e-12, abs=0.0)
        assert res.sigma_g[i] == pytest.approx(ref["sigma_qs"] + ref["sigma_col"], rel=1e-12, abs=0.0)


def test_dry_jammed_temperature_is_the_closed_form_cubic_root():
    # above nu_c, dry: (g3 / L) x^3 = g2 gammadot^3  ->  T = (g2 L / g3)^(2/3) gammadot^2
    m = granmix.presets.get("chialvo-2012-dry")
    nu = np.array([0.6, 0.62, 0.7])
    c = CollisionalCoefficients(nu, m)
    rate = 3e-4
    T_closed = (c.g2 * c.L / c.g3) ** (2.0 / 3.0) * rate**2
    res = granmix.steady_shear(m, nu, rate)
    np.testing.assert_allclose(res.T, T_closed, rtol=1e-14)


def test_saturated_jammed_temperature_solves_the_cubic_of_model_notes():
    m = granmix.presets.get("ness-sun-2015")
    nu, rate = 0.61, 1e-5
    c = CollisionalCoefficients(np.array([nu]), m)
    a3 = float(c.g3[0] / c.L[0])
    a2 = 54.0 * nu * m.eta0 * rate / m.d**2
    a0 = -float(c.g2[0]) * rate**3
    roots = np.roots([a3, a2, 0.0, a0])
    x = max(r.real for r in roots if abs(r.imag) < 1e-30 * abs(r) + 1e-300 and r.real > 0)
    res = granmix.steady_shear(m, nu, rate)
    assert math.sqrt(res.T) == pytest.approx(x, rel=1e-10)


def test_contact_corrections_of_F2_and_F3_coincide():
    # Table 3: B2/A2 = B3/A3, hence g2/f2 = g3/f3 below nu_c (the basis of the cubic reduction)
    m = granmix.presets.get("saturated-soil")
    nu = np.linspace(0.05, m.nu_c - 1e-6, 50)
    c = CollisionalCoefficients(nu, m)
    np.testing.assert_allclose(c.g2 / c.f2, c.g3 / c.f3, rtol=1e-13)
    expected = 5.0 * math.sqrt(math.pi) / 24.0 * math.sqrt(m.E_p / m.rho_p) / (nu * c.g0)
    np.testing.assert_allclose(c.contact_speed, expected, rtol=1e-13)


def test_solver_handles_a_million_points_in_one_call_and_agrees_with_brentq_on_a_sample():
    m = granmix.presets.get("fall-2010")
    rng = np.random.default_rng(0)
    nu, rate = rng.uniform(0.01, 0.74, 1_000_000), 10 ** rng.uniform(-12, 2, 1_000_000)
    res = granmix.steady_shear_star(m, nu, rate)
    assert res.T.shape == (1_000_000,) and np.all(np.isfinite(res.T)) and np.all(res.T > 0)
    for i in rng.choice(nu.size, 20, replace=False):  # the independent scalar solution, on a sample
        ref = reference_point(m, float(nu[i]), float(res.shear_rate[i]))
        assert res.T[i] == pytest.approx(ref["T"], rel=1e-12)


@pytest.mark.parametrize("name", PRESETS)  # 3 s for the four presets: in the default suite, not behind --run-slow
def test_temperature_matches_scalar_brentq_on_twenty_thousand_points(name):
    m = granmix.presets.get(name)
    rng = np.random.default_rng(7)
    nu = rng.uniform(0.01, 0.74, 20_000)
    rate = 10.0 ** rng.uniform(-12.0, 2.0, nu.size) * m.rate_scale
    res = granmix.steady_shear(m, nu, rate)
    ref = np.array([reference_point(m, float(a), float(b))["T"] for a, b in zip(nu, rate)])
    assert np.max(np.abs(res.T / ref - 1.0)) < 1e-12
