"""The seed-to-seed check of the DEM standard errors (:func:`granmix.analysis.seeds.seed_scatter`).

With honest errors, independent seeds of one condition scatter about their weighted mean with
``chi2`` on ``n - 1`` degrees of freedom (the chi-square law): ``scale = sqrt(chi2 / dof)`` is 1
within ``sqrt(1 / (2 dof))``, and errors stated at half their true size give 2.
"""

import numpy as np
import pandas as pd
import pytest

from granmix.analysis.seeds import seed_error_scale, seed_scatter
from granmix.stats.chi2 import bartlett_from_chi2


def _seeds(n_conditions, n_seeds, true_sd, stated_sd, seed=0):
    rng = np.random.default_rng(seed)
    rows = []
    for c in range(n_conditions):
        centre = 1.0 + 0.1 * c
        for s in range(1, n_seeds + 1):
            rows.append(
                {
                    "nu": 0.55 + 0.001 * c,
                    "shear_rate_star": 1e-3,
                    "n_particles": 1000,
                    "seed": s,
                    "tau_star": centre + true_sd * rng.standard_normal(),
                    "tau_star_sem": stated_sd,
                    "sem_method": "acf",
                    "flags": "",
                }
            )
    return pd.DataFrame(rows)


def test_seeds_with_honest_errors_give_a_scale_of_one_and_errors_half_their_size_give_two():
    honest = seed_scatter(_seeds(200, 3, 0.01, 0.01), quantities=("tau_star",))["tau_star"]
    assert honest["conditions"] == 200 and honest["dof"] == 400
    assert honest["scale"] == pytest.approx(1.0, abs=3 * np.sqrt(1 / 800))  # sd of sqrt(chi2/dof): 1/sqrt(2 dof)
    assert honest["p"] > 1e-3
    small = seed_scatter(_seeds(200, 3, 0.02, 0.01, seed=1), quantities=("tau_star",))["tau_star"]
    assert small["scale"] == pytest.approx(2.0, abs=6 * np.sqrt(1 / 800)) and small["p"] < 1e-10


def test_only_conditions_with_two_seeds_of_the_rule_tested_and_unflagged_rows_count():
    t = _seeds(3, 2, 0.01, 0.01)
    t.loc[0, "flags"] = "tau_star non-stationary"  # condition 0 keeps one seed: left out
    t.loc[2, "sem_method"] = "blocks-1tau"  # condition 1 keeps one seed of the tested rule: left out
    extra = _seeds(1, 1, 0.01, 0.01).assign(nu=0.7)  # a single seed: left out
    out = seed_scatter(pd.concat([t, extra], ignore_index=True), quantities=("tau_star",))
    assert out["tau_star"]["conditions"] == 1 and out["tau_star"]["dof"] == 1
    assert [r["nu"] for r in out["rows"]] == [pytest.approx(0.552)]
    # the chi2 of two seeds about their weighted mean: (x1 - x2)^2 / (s1^2 + s2^2)
    x = t.loc[[4, 5], "tau_star"].to_numpy()
    assert out["tau_star"]["chi2"] == pytest.approx((x[0] - x[1]) ** 2 / (2 * 0.01**2))


def test_bartlett_from_chi2_is_scipys_bartlett_on_the_same_samples():
    from scipy.stats import bartlett

    rng = np.random.default_rng(3)
    groups = [rng.normal(0.0, sd, n) for sd, n in ((1.0, 4), (1.3, 7), (0.8, 3), (2.0, 10))]
    # unit stated errors: each group's chi2 about its mean is its sum of squares, on n - 1 dof
    chi2 = [np.sum((g - g.mean()) ** 2) for g in groups]
    dof = [len(g) - 1 for g in groups]
    stat, hdof, p = bartlett_from_chi2(np.array(chi2), np.array(dof))
    ref = bartlett(*groups)
    assert hdof == 3
    assert stat == pytest.approx(ref.statistic, rel=1e-12) and p == pytest.approx(ref.pvalue, rel=1e-10)


def test_pooled_seed_scale_applies_no_factor_to_honest_errors_and_the_shortfall_to_small_ones():
    honest = seed_error_scale({"a": _seeds(60, 3, 0.01, 0.01), "b": _seeds(60, 2, 0.01, 0.01, seed=5)})
    r = honest["quantities"]["tau_star"]
    assert r["dof"] == 180 and r["datasets"] == 2
    assert r["interval"][0] < 1 < r["interval"][1] and r["applied"] == 1.0
    small = seed_error_scale({"a": _seeds(60, 3, 0.015, 0.01, seed=1), "b": _seeds(60, 2, 0.015, 0.01, seed=2)})
    s = small["quantities"]["tau_star"]
    assert s["interval"][0] > 1 and s["applied"] == s["scale"] == pytest.approx(1.5, abs=3 * 1.5 / np.sqrt(360))
    assert s["heterogeneity"]["p"] > 0.01  # both datasets short by the same factor


def test_datasets_that_disagree_get_the_largest_factor_one_of_them_needs_not_the_pooled_one():
    # a: honest errors; b: scatter three times its stated errors. Pooled, k would be about 2.2, too
    # large for a and too small for b: b's own factor is applied, so neither is understated
    out = seed_error_scale({"a": _seeds(60, 3, 0.01, 0.01, seed=1), "b": _seeds(60, 3, 0.03, 0.01, seed=2)})
    r = out["quantities"]["tau_star"]
    own_b = out["datasets"]["b"]["tau_star"]["scale"]
    assert own_b == pytest.approx(3.0, rel=0.2)
    assert r["heterogeneity"]["p"] < 1e-6 and "disagree" in r["verdict"]
    assert r["applied"] == own_b and r["from_dataset"] == "b" and r["applied"] > r["scale"] * 1.2
    # two datasets that disagree but neither of whose own errors is shown too small: 1
    out = seed_error_scale({"a": _seeds(60, 3, 0.01, 0.01, seed=1), "b": _seeds(60, 3, 0.002, 0.01, seed=2)})
    r = out["quantities"]["tau_star"]
    assert r["heterogeneity"]["p"] < 1e-6 and r["applied"] == 1.0 and r["from_dataset"] is None


def test_the_interval_of_the_scale_is_the_chi_square_laws():
    # 300 replicate datasets with honest errors: the 95 % interval holds 1 in 95 % of them
    rng = np.random.default_rng(11)
    covered = 0
    for i in range(300):
        t = _seeds(10, 2, 0.01, 0.01, seed=int(rng.integers(1 << 30)))
        lo, hi = seed_error_scale({"a": t}, quantities=("tau_star",))["quantities"]["tau_star"]["interval"]
        covered += lo <= 1 <= hi
    assert covered / 300 == pytest.approx(0.95, abs=3 * np.sqrt(0.95 * 0.05 / 300))


def test_the_seed_factor_of_the_shipped_file_multiplies_the_dem_standard_errors():
    import json

    import granmix.data as gd
    from granmix.data.dataset import SEED_SCALE_FILE

    factors = {q: r["applied"] for q, r in json.loads(SEED_SCALE_FILE.read_text())["quantities"].items()}
    ds = gd.load("granmix-dem-dry-mu0.7")
    for q in ("tau_star", "p_star", "stress_ratio"):
        np.testing.assert_allclose(ds.uncertainty(q), factors[q] * ds.table[f"{q}_sem"].to_numpy(), rtol=1e-15)
    # other authors' tables and the published laws carry no factor
    assert "seed_scale" not in json.dumps(gd.load("boyer-2011-fig3b").metadata["uncertainty"])


def test_a_missing_or_unset_seed_factor_is_an_error_naming_the_file(tmp_path):
    import json

    from granmix.data.dataset import DatasetError, seed_factor

    with pytest.raises(DatasetError, match="missing"):
        seed_factor("tau_star", tmp_path / "none.json")
    f = tmp_path / "scale.json"
    f.write_text(json.dumps({"quantities": {"tau_star": {"applied": None, "verdict": "the datasets disagree"}}}))
    with pytest.raises(DatasetError, match=r"scale\.json.*disagree"):
        seed_factor("tau_star", f)
    with pytest.raises(DatasetError, match="no seed-to-seed factor for 'p_star'"):
        seed_factor("p_star", f)
    f.write_text(json.dumps({"quantities": {"tau_star": {"applied": 1.3}}}))
    assert seed_factor("tau_star", f) == 1.3
