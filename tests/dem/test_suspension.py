"""The saturated reference: the suspension acceptance checks, the jamming-point fit and the paired-run dataset.

Expected values: Boyer et al.'s (2011) law as stated in the data plan, the eq (17)/(19) form
``p = a (nu - nu_J)^(2/3)`` with chosen constants, and differences computed by hand from the
run results.
"""

import json
import shutil

import numpy as np
import pandas as pd
import pytest

from granmix.analysis.jamming import jamming_point
from granmix.analysis.suspension import acceptance_checks, equal_stokes_pairs
from granmix.data.dataset import read_dataset

needs_lammps = pytest.mark.skipif(
    shutil.which("lmp") is None, reason="LAMMPS (lmp) not installed: apt-get install -y lammps"
)


def boyer(phi, phi_m=0.585, mu1=0.32, mu2=0.7, I0=0.005):
    """Boyer, Guazzelli & Pouliquen 2011, eta_s(phi) at constant volume fraction (data-plan.md)."""
    mu_c = mu1 + (mu2 - mu1) / (1 + I0 * phi**2 * (phi_m - phi) ** -2)
    return 1 + 2.5 * phi / (1 - phi / phi_m) + mu_c * (phi / (phi_m - phi)) ** 2


def test_jamming_point_fit_recovers_nu_J_and_a0_of_the_quasi_static_pressure():
    nu = np.array([0.59, 0.60, 0.62])
    p = 0.25 * (nu - 0.585) ** (2 / 3)
    fit = jamming_point(nu, p, 0.01 * p)
    assert fit["nu_J"] == pytest.approx(0.585, abs=2e-4)
    assert fit["a"] == pytest.approx(0.25, rel=0.01)
    assert fit["nu_J_low"] <= fit["nu_J"] <= fit["nu_J_high"]


def _frame(nu, st, eta_r, T, steady=True, hardness=0.01):
    return pd.DataFrame(
        {
            "dataset": "syn",
            "eta0_star": 1e-3,
            "nu": nu,
            "shear_rate_star": np.asarray(st) * 1e-3,
            "St": st,
            "eta_r": eta_r,
            "eta_r_sem": 0.01 * np.asarray(eta_r),
            "T_scaled": T,
            "T_scaled_sem": 0.01 * np.asarray(T),
            "steady": steady,
            "p_star": 1e-6,
            "delta_over_hmin": hardness,
            "hardness_source": "set by the test",
        }
    )


def test_a_suspension_on_trulssons_law_at_boyer_viscosity_passes_every_check():
    """eta_r = eta_v (1 + alpha St) with eta_v Boyer's eta_s at the same distance from jamming."""
    nu_J = 0.60
    rows = []
    for nu in (0.50, 0.55, 0.57):
        eta_v = boyer(0.585 - (nu_J - nu))
        st = np.array([0.05, 0.15, 0.5, 1.5, 5.0])
        rows.append(_frame(nu, st, eta_v * (1 + 0.56 * st), 0.5 + 0 * st))
    checks = acceptance_checks(pd.concat(rows, ignore_index=True), nu_J)
    assert set(checks) == {"viscous_limit", "increases_with_nu", "boyer_factor_2"}
    assert all(c["passed"] is True for c in checks.values()), {k: c["text"] for k, c in checks.items()}
    fit = checks["viscous_limit"]["by_nu"]["0.5"]
    assert fit["eta_v"] == pytest.approx(boyer(0.485), rel=1e-9) and fit["alpha"] == pytest.approx(0.56, rel=1e-9)
    assert fit["n"] == 4  # St <= 1.5 only
    assert checks["boyer_factor_2"]["ratio"][0] == pytest.approx(1.0, rel=1e-9)


def test_soft_points_are_left_out_of_the_viscous_limit_and_named():
    nu_J = 0.60
    eta_v = boyer(0.585 - (nu_J - 0.50))
    rows = [
        _frame(0.50, [0.05, 0.5], eta_v * np.array([1.0, 1.3]), [0.5, 0.5]),
        _frame(0.50, [0.15], eta_v * np.array([10.0]), [0.5], hardness=3.9),  # a soft point far off the law
    ]
    c = acceptance_checks(pd.concat(rows, ignore_index=True), nu_J, plateau_nu=(0.50,))["viscous_limit"]
    assert c["by_nu"]["0.5"]["n"] == 2 and "St = 0.15 (3.9)" in c["text"]


def test_lubricated_dry_grains_fail_the_boyer_check_by_their_viscous_limit():
    """The squeeze-only protocol: a viscous limit far below Boyer's; the reported ratio is eta_v over
    Boyer's eta_s at phi_m - (nu_J - nu)."""
    rows = [
        _frame(nu, [0.05, 0.5, 1.5], np.array([1.7, 1.75, 1.8]) * k, [1.0, 0.4, 0.2])
        for nu, k in ((0.50, 1.0), (0.55, 2.4))
    ]
    checks = acceptance_checks(pd.concat(rows, ignore_index=True), 0.60)
    assert checks["boyer_factor_2"]["passed"] is False and checks["increases_with_nu"]["passed"] is True
    eta_v = checks["viscous_limit"]["by_nu"]["0.5"]["eta_v"]
    assert checks["boyer_factor_2"]["ratio"][0] == pytest.approx(eta_v / boyer(0.585 - 0.10), rel=1e-9)


def test_the_models_agitation_in_the_viscous_regime_is_a_finding_with_the_models_own_number():
    """Eqs (26)-(27) at the point's eta0* and rate give the model's T / (d gammadot)^2 (computed here
    with granmix.model directly): the finding reports it beside the data's."""
    import granmix
    from granmix.analysis.suspension import agitation_finding

    m = granmix.presets.get("ness-sun-2015")
    f = _frame(0.50, [0.05], [7.0], [0.73])
    f["eta0_star"] = 2.15e-3
    f["shear_rate_star"] = 0.05 * 2.15e-3
    out = agitation_finding(f, m)
    direct = granmix.steady_shear_star(m.with_params(eta0=2.15e-3), np.array([0.5]), np.array([0.05 * 2.15e-3]))
    assert out["points"][0]["model"] == pytest.approx(float(np.ravel(direct.T_scaled)[0]), rel=1e-12)
    assert out["points"][0]["data"] == 0.73 and "eq (26)" in out["text"]


def test_equal_stokes_points_at_two_viscosities_are_compared_by_their_errors():
    f = pd.DataFrame(
        {
            "dataset": ["a", "b"],
            "eta0_star": [2e-4, 2e-3],
            "nu": [0.55, 0.55],
            "shear_rate_star": [1e-4, 1e-3],
            "St": [0.5, 0.5],
            "eta_r": [100.0, 110.0],
            "eta_r_sem": [3.0, 4.0],
            "T_scaled": [1.0, 1.0],
            "T_scaled_sem": [0.1, 0.1],
            "steady": True,
        }
    )
    pairs = equal_stokes_pairs(f)
    assert len(pairs) == 1
    assert pairs["z"][0] == pytest.approx((100 - 110) / 5.0)
    assert pairs["ratio"][0] == pytest.approx(100 / 110)


@needs_lammps
@pytest.mark.lammps
def test_paired_dataset_holds_the_lubricated_minus_dry_stress_of_runs_on_the_same_packing(tmp_path):
    from granmix.dem.paired import collect_paired_dataset
    from granmix.dem.plan import plan_campaign
    from granmix.dem.protocols import StatePoint
    from granmix.dem.runner import run_campaign

    kw = dict(n_particles=100, transient_strain=0.2, measure_strain=0.3, protocol_version=7, dt_fraction=0.016)
    pts = [StatePoint(p, 0.60, 1e-3, **kw) for p in ("ns2015", "bidisperse-dry")]
    pts.append(StatePoint("ns2015", 0.60, 1e-3, **dict(kw, dt_fraction=0.02)))  # no partner: left out
    plan_campaign(tmp_path / "c", pts)
    st = run_campaign(tmp_path / "c", jobs=2, progress=False)
    assert len(st["done"]) == 3
    # the two partners start from the same packing: the inputs agree up to the pair style
    lub, dry = (tmp_path / "c" / "work" / pts[k].key / "in.lmp" for k in (0, 1))

    def preparation(path):  # everything before the protocol's own contacts, comments left out
        text = path.read_text().split("velocity all set 0 0 0")[0]
        return [ln for ln in text.splitlines() if not ln.startswith("#")]

    assert preparation(lub) == preparation(dry)
    out = collect_paired_dataset(
        tmp_path / "c", lubricated="ns2015", dry="bidisperse-dry", dataset_id="pairs", out_root=tmp_path / "ds"
    )
    ds = read_dataset(out)
    assert len(ds.table) == 1
    res = {
        json.loads(f.read_text())["point"]["protocol"]: json.loads(f.read_text())
        for f in (tmp_path / "c" / "points").glob("*.json")
        if "dt0.016" in f.name
    }
    d = res["ns2015"]["tau_star"] - res["bidisperse-dry"]["tau_star"]
    assert ds.table["delta_tau_star"][0] == pytest.approx(d, rel=1e-8)
    assert ds.table["delta_tau_star_sem"][0] == pytest.approx(
        np.hypot(res["ns2015"]["tau_star_sem"], res["bidisperse-dry"]["tau_star_sem"]), rel=1e-8
    )
    assert ds.material.eta0_star == pytest.approx(2.15e-4)


def test_a_viscous_limit_through_as_many_points_as_parameters_says_it_has_no_reduced_chi2_not_nan():
    """eta_v (1 + alpha St) through two points fits exactly: chi2/dof is 0/0, which the text says."""
    import pandas as pd

    from granmix.analysis.suspension import reduced_chi2_text, viscous_limit_fit

    two = pd.DataFrame({"St": [0.05, 0.5], "eta_r": [7.0, 7.6], "eta_r_sem": [0.3, 0.3]})
    fit = viscous_limit_fit(two)
    # through two points: eta_v = 7 - 0.05 * (0.6 / 0.45), alpha from the slope (0.6 / 0.45) / eta_v
    assert abs(fit["eta_v"] - (7.0 - 0.05 * 0.6 / 0.45)) < 1e-9
    assert reduced_chi2_text(fit) == "no reduced chi2 (as many points as parameters)"
    three = pd.concat([two, pd.DataFrame({"St": [1.5], "eta_r": [9.5], "eta_r_sem": [0.3]})], ignore_index=True)
    assert reduced_chi2_text(viscous_limit_fit(three)).startswith("reduced chi2 ")
