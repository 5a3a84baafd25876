"""The values a run's curves and scores use are the headline's: the posterior median, not the chain's start."""

from pathlib import Path

import pandas as pd

from granmix.fitting.results import CalibrationResults


def _results(identifiability):
    return CalibrationResults(
        path=Path("."),
        summary={"least_squares": {"best": {"a0": 0.20, "C_eta": 1018.0, "sigma": 0.1}}},
        config={},
        points=pd.DataFrame(),
        posterior=None,
        credibility=None,
        ppc=None,
        samples=None,
        paper_method=None,
        identifiability=identifiability,
    )


def test_sampled_parameters_take_their_posterior_median_and_the_rest_keep_least_squares():
    # the case: least squares 1018, posterior median 1007 -- one value, the median
    ident = pd.DataFrame({"parameter": ["a0", "C_eta"], "median": [0.2031, 1007.0]})
    r = _results(ident)
    assert r.values == {"a0": 0.2031, "C_eta": 1007.0, "sigma": 0.1}
    assert r.values_source == "posterior median"
    assert r.best["C_eta"] == 1018.0  # the chain's start stays what it was


def test_a_run_without_a_posterior_says_its_values_are_least_squares():
    r = _results(None)
    assert r.values == r.best and r.values_source == "least squares"
