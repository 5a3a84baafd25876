"""The friction series: the friction analysis, checked on data made from stated laws and on shipped DEM."""

import numpy as np
import pytest

import granmix.data as gd
from granmix.analysis.friction import friction_point
from granmix.data.friction_laws import law_band, saturating_law
from granmix.fitting.friction import fit_saturating_law


def test_the_saturating_law_fit_recovers_eq_1_and_its_band_covers_it():
    # eq (1): nu_c(mu) = 0.582 + 0.058 exp(-5 mu), i.e. y_inf = 0.582, y_0 = 0.640, mu_s = 0.2
    mu = np.array([0.0, 0.1, 0.3, 0.5, 0.7, 1.0])
    y = 0.582 + 0.058 * np.exp(-5 * mu)
    fit = fit_saturating_law(mu, y, np.full(mu.size, 1e-4))
    assert fit["y_inf"] == pytest.approx(0.582, abs=1e-6) and fit["y_0"] == pytest.approx(0.640, abs=1e-6)
    assert fit["mu_s"] == pytest.approx(0.2, rel=1e-4)
    v, sd = law_band(fit, np.array([0.2, 0.4]))
    assert np.allclose(v, saturating_law([0.2, 0.4], 0.582, 0.640, 0.2), atol=1e-6) and (sd > 0).all()


def test_nu_J_a0_and_tan_phi_of_the_shipped_dry_dem_are_near_table_1_for_mu_one_half():
    """granmix-dem-dry (mu = 0.5): Table 1 gives nu_c = 0.587, a0 = 0.20, tan_phi_ss = 0.386."""
    p = friction_point(gd.load("granmix-dem-dry"))
    # the lowest rate with three clean quasi-static points (1e-3 since the drift check flagged three at 1e-4)
    assert p["mu"] == 0.5 and p["shear_rate_star"] <= 1e-3
    assert p["nu_J"] == pytest.approx(0.587, abs=0.01)
    assert p["tan_phi_ss"] == pytest.approx(0.386, rel=0.05)
    assert p["a0"] == pytest.approx(0.20, rel=0.1)  # Table 1, mu = 0.5


def _synthetic(nu_J=0.60, a0=0.25, ratio=0.40, mu=0.3):
    """A dry series made from stated laws: Bagnold p* = 2 gammadot*^2 / (nu_J - nu) below nu_J, the eq (19)
    quasi-static pressure a0 (nu - nu_J)^(2/3) plus a small rate term above it; 1 % errors."""
    from types import SimpleNamespace

    import pandas as pd

    from granmix.model import presets

    rows = []
    for nu in (0.56, 0.58, 0.59, 0.605, 0.61, 0.62, 0.635):
        for r in (1e-4, 1e-3, 1e-2):
            p = 2 * r**2 / (nu_J - nu) if nu < nu_J else a0 * (nu - nu_J) ** (2 / 3) + 0.5 * r**2
            rows.append(
                {
                    "nu": nu,
                    "shear_rate_star": r,
                    "p_star": p,
                    "p_star_sem": 0.01 * p,
                    "tau_star": ratio * p,
                    "tau_star_sem": 0.01 * ratio * p,
                    "stress_ratio": ratio,
                    "flags": "",
                }
            )
    m = presets.get("chialvo-2012-dry").with_params(mu=mu)
    return SimpleNamespace(id="synthetic", table=pd.DataFrame(rows), material=m, metadata={}, kind="simulated")


def test_rate_exponents_are_bagnold_below_jamming_and_quasi_static_above():
    from granmix.analysis.friction import jamming_bracket, rate_exponents

    ds = _synthetic()
    ex = rate_exponents(ds.table).set_index("nu")
    assert ex.loc[0.56, "n"] == pytest.approx(2.0, abs=1e-9) and ex.loc[0.56, "regime"] == "inertial"
    assert abs(ex.loc[0.62, "n"]) < 1e-3 and ex.loc[0.62, "regime"] == "quasi-static"
    b = jamming_bracket(ds.table)
    assert b["nu_below"] == 0.59 and b["nu_above"] == 0.605  # the stated nu_J = 0.60 lies between


def test_friction_point_recovers_the_stated_jamming_point_a0_and_stress_ratio():
    p = friction_point(_synthetic(nu_J=0.60, a0=0.25, ratio=0.40))
    assert p["shear_rate_star"] == 1e-4 and p["nu_above"] == [0.605, 0.61, 0.62, 0.635]
    assert p["nu_J"] == pytest.approx(0.60, abs=2e-4) and p["nu_J_low"] <= 0.60 <= p["nu_J_high"] + 2e-5
    assert p["a0"] == pytest.approx(0.25, rel=5e-3)
    assert p["tan_phi_ss"] == pytest.approx(0.40, abs=1e-12) and p["within_bracket"]


def test_friction_point_refuses_a_series_with_no_quasi_static_pair():
    ds = _synthetic()
    ds.table = ds.table[ds.table["nu"] < 0.6]
    with pytest.raises(ValueError, match="fewer than 2 concentrations"):
        friction_point(ds)


def _laws_from_eq1():
    """Laws whose constants are eq (1)'s (nu_c) and two stated forms, with a small covariance."""
    cov = (np.eye(3) * 1e-8).tolist()
    law = lambda y_inf, y_0, mu_s: {  # noqa: E731
        "y_inf": y_inf,
        "y_0": y_0,
        "mu_s": mu_s,
        "covariance": cov,
        "chi2": 0.0,
        "dof": 3,
        "mu_range": [0.0, 1.0],
        "n_frictions": 6,
    }
    return {
        "e_n": 0.7,
        "source": "test laws",
        "laws": {"nu_J": law(0.582, 0.640, 0.2), "a0": law(0.26, 0.15, 0.4), "tan_phi_ss": law(0.40, 0.10, 0.15)},
    }


def test_for_friction_follows_each_law_and_marks_its_provenance():
    from granmix.presets import for_friction

    p = for_friction(0.3, laws=_laws_from_eq1())
    m = p.material
    assert m.mu == 0.3 and m.e_n == 0.7 and m.eta0 == 0.0
    assert m.nu_c == pytest.approx(0.582 + 0.058 * np.exp(-5 * 0.3), rel=1e-12)  # eq (1)
    assert m.a0 == pytest.approx(0.26 - 0.11 * np.exp(-0.3 / 0.4), rel=1e-12)
    assert m.tan_phi_ss == pytest.approx(0.40 - 0.30 * np.exp(-0.3 / 0.15), rel=1e-12)
    for q in ("nu_c", "a0", "tan_phi_ss"):
        assert p.provenance(q) == "derived" and p.derived[q].startswith("derived from granmix DEM, law")


@pytest.mark.parametrize(
    "mu, e_n, match",
    [
        (1.5, 0.7, "outside the frictions"),
        (-0.1, 0.7, "outside the frictions"),
        (0.3, 0.9, "e_n = 0.7 only"),
        (float("nan"), 0.7, "not a finite number"),
        ("0.3", 0.7, "not a finite number"),
    ],
)
def test_for_friction_refuses_what_the_laws_do_not_cover(mu, e_n, match):
    from granmix.presets import for_friction

    with pytest.raises(ValueError, match=match):
        for_friction(mu, e_n, laws=_laws_from_eq1())


def test_friction_laws_recover_eq_1_from_a_series_built_on_it():
    import pandas as pd

    from granmix.fitting.friction import friction_laws

    mu = np.array([0.0, 0.1, 0.3, 0.5, 0.7, 1.0])
    nu = 0.582 + 0.058 * np.exp(-5 * mu)
    s = pd.DataFrame(
        {
            "mu": mu,
            "nu_J": nu,
            "nu_J_low": nu - 1e-4,
            "nu_J_high": nu + 1e-4,
            "a0": 0.2 + 0 * mu,
            "a0_low": 0.19 + 0 * mu,
            "a0_high": 0.21 + 0 * mu,
            "tan_phi_ss": 0.38 + 0 * mu,
            "tan_phi_ss_sem": 0.01 + 0 * mu,
        }
    )
    laws = friction_laws(s)
    assert laws["nu_J"]["y_inf"] == pytest.approx(0.582, abs=1e-6)
    assert laws["nu_J"]["mu_s"] == pytest.approx(0.2, rel=1e-4)
    assert laws["nu_J"]["dof"] == 3 and laws["nu_J"]["mu_range"] == [0.0, 1.0]
    few = friction_laws(s.iloc[:2])
    assert few["a0"] is None and "needs 3" in few["a0_note"]


def _shipped_laws():
    from granmix.data.friction_laws import LAWS_FILE, load_friction_laws

    assert LAWS_FILE.exists(), "the friction laws are shipped (granmix.pipeline.build.friction_laws)"
    return load_friction_laws()


@pytest.mark.parametrize(
    "quantity, column, err",
    [
        ("nu_J", "nu_J", lambda r: (r["nu_J_high"] - r["nu_J_low"]) / 2),
        ("a0", "a0", lambda r: (r["a0_high"] - r["a0_low"]) / 3.92),
        ("tan_phi_ss", "tan_phi_ss", lambda r: r["tan_phi_ss_sem"]),
    ],
)
def test_each_shipped_law_passes_within_three_sigma_of_its_frictions_or_says_where_it_does_not(quantity, column, err):
    """The laws against the shipped calibration they came from (point error and law band combined):
    every friction within 3 sigma except those the laws document lists as misses, and at most one."""
    laws = _shipped_laws()
    fit = laws["laws"][quantity]
    assert fit is not None, laws["laws"].get(quantity + "_note")
    rows = [r for r in laws["series"] if r[column] is not None and np.isfinite(r[column])]
    assert len(rows) == fit["n_frictions"] >= 3
    misses = set()
    for r in rows:
        v, sd = law_band(fit, np.array([r["mu"]]))
        if abs(v[0] - r[column]) > 3 * np.hypot(err(r), sd[0]):
            misses.add(r["mu"])
    assert misses == {m["mu"] for m in fit["misses_3_sigma"]}, (quantity, misses)
    assert len(misses) <= 1, (quantity, misses)


def test_for_friction_gives_the_shipped_calibration_at_its_frictions_and_table_1_nu_c_at_one_half():
    from granmix.presets import for_friction

    laws = _shipped_laws()
    lo, hi = laws["laws"]["a0"]["mu_range"]
    for r in laws["series"]:
        if r["a0"] is None or not np.isfinite(r["a0"]) or not lo <= r["mu"] <= hi:
            continue
        m = for_friction(r["mu"]).material
        assert r["a0_low"] - 0.02 <= m.a0 <= r["a0_high"] + 0.02, (r["mu"], m.a0)
    # the same packing as Table 1's mu = 0.5 row (Chialvo et al. 2012): nu_c = 0.587
    assert for_friction(0.5).material.nu_c == pytest.approx(0.587, abs=0.003)
    assert for_friction(0.5).material.tan_phi_ss == pytest.approx(0.386, abs=0.02)


def test_a_scatter_beyond_the_error_bars_widens_the_law_band_by_chi2_per_dof():
    mu = np.array([0.0, 0.1, 0.3, 0.5, 0.7, 1.0])
    y = 0.582 + 0.058 * np.exp(-5 * mu) + np.array([0.003, -0.003, 0.003, -0.003, 0.003, -0.003])
    err = np.full(mu.size, 1e-3)  # the scatter is three times the stated errors
    fit = fit_saturating_law(mu, y, err)
    assert fit["chi2"] / fit["dof"] > 1 and fit["covariance_scale"] == pytest.approx(fit["chi2"] / fit["dof"])
    exact = fit_saturating_law(mu, 0.582 + 0.058 * np.exp(-5 * mu), err)
    assert exact["covariance_scale"] == 1.0


def test_a_friction_whose_jamming_point_lies_at_or_above_the_correlation_length_pole_gets_no_a0_and_says_why():
    """Table 2's L has 1 / (0.64 - nu_c) above nu_c: negative for nu_c > 0.64, so no model material.

    Checked on the shipped friction series against the config and the laws document the
    pipeline wrote from it: a friction is calibrated if and only if its measured nu_J is below 0.64.
    """
    from pathlib import Path

    import yaml

    from granmix.model.kinetic_theory import correlation_length

    # the reason, from the formula itself: above the pole L changes sign
    assert correlation_length(0.65, 1.0, 0.7, 0.7, 0.6395) > 0 > correlation_length(0.65, 1.0, 0.7, 0.7, 0.6423)
    root = Path(__file__).resolve().parents[2]
    cfg_text = (root / "granmix/fitting/configs/friction.yaml").read_text()
    in_config = {d["id"] for d in yaml.safe_load(cfg_text)["datasets"]}
    laws = {r["dataset"]: r for r in _shipped_laws()["series"]}
    for mu in (0, 0.1, 0.3, 0.7, 1):
        did = f"granmix-dem-dry-mu{mu:g}"
        ds = gd.load(did)
        nu_J = ds.metadata["friction_series"]["measured"]["nu_J"]
        if nu_J >= 0.64:
            assert ds.material is None and did not in in_config, did
            assert f"left out: {did}: measured nu_J = {nu_J:.4f}" in cfg_text.replace("\n#   ", " "), did
            assert laws[did]["a0"] is None and "0.64" in laws[did]["a0_verdict"], did
            assert ds.micro_parameter("mu") == mu  # the runs' friction is still stated
        else:
            assert ds.material.nu_c == pytest.approx(nu_J, abs=1e-4) and did in in_config, did
            assert laws[did]["a0_low"] < laws[did]["a0"] < laws[did]["a0_high"], did
