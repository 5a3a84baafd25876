"""The seed-to-seed check of the DEM standard errors (:func:`granmix.dem.checks.seed_scatter`).

With honest errors, independent seeds of one condition scatter about their weighted mean with
``chi2`` on ``n - 1`` degrees of freedom (the chi-square law): ``scale = sqrt(chi2 / dof)`` is 1
within ``sqrt(1 / (2 dof))``, and errors stated at half their true size give 2.
"""

import numpy as np
import pandas as pd
import pytest

from granmix.dem.checks import seed_scatter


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
