"""The findings rank the model's misses over every scored quantity, not only tau*."""

import pandas as pd

from granmix.reports.findings import MAX_MISS_FINDINGS, miss_findings


def _score(dataset, quantity, rmse, n, kind="simulated", regime="Newtonian"):
    return {
        "dataset": dataset,
        "kind": kind,
        "quantity": quantity,
        "regime": regime,
        "n_points": n,
        "rmse_log10": rmse,
        "bias_log10": rmse,
    }


def test_the_largest_misses_of_p_star_and_t_are_named_before_smaller_misses_of_tau_star():
    rows = [_score("lub", "p_star", 3.7, 5), _score("lub", "T_scaled", 2.5, 6)]
    rows += [_score(f"d{i}", "tau_star", 1.0 - 0.1 * i, 3) for i in range(MAX_MISS_FINDINGS)]
    rows += [_score("law", "relative_viscosity", 0.2, 29)]  # smaller than all: named as its quantity's worst
    rows += [_score("table", "tau_star", 9.0, 10, kind="tabulated")]  # other authors' table: summarised apart
    rows += [_score("fine", "tau_star", 0.1, 10)]  # within 0.15 decades: not a miss
    lines = miss_findings(pd.DataFrame(rows))
    assert lines[0] == "lub (simulated), Newtonian: the model misses p* by 3.70 decades RMS (bias +3.70; n = 5)."
    assert lines[1].startswith("lub (simulated), Newtonian: the model misses T by 2.50")
    assert sum("misses tau*" in t for t in lines) == MAX_MISS_FINDINGS - 2
    assert any("misses the relative viscosity by 0.20 decades RMS" in t and "n = 29" in t for t in lines)
    assert not any(t.startswith(("table", "fine")) for t in lines)
    # the six tau* misses less the four named: two more, counted by quantity
    assert lines[-1].startswith("2 more dataset-regime scores miss by over 0.15 decades (2 of tau*)")
