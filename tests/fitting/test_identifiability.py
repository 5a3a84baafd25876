"""Identified, bounded or unconstrained: judged from the posterior itself, on its own scale."""

import numpy as np
import pytest

from granmix.fitting.posterior import identifiability_table
from granmix.fitting.problem import CalibrationProblem, ParameterSpec
from granmix.fitting.sampler import SamplingResult


def _verdict(samples, lo=0.001, hi=2.0, prior="uniform"):
    spec = ParameterSpec("a0", 0.2, min=lo, max=hi, prior=prior)
    prob = CalibrationProblem.__new__(CalibrationProblem)  # only the parameter specs are read
    prob.parameters = {"a0": spec}
    samp = SamplingResult(
        names=["a0"],
        samples=np.asarray(samples)[:, None],
        tau=np.array([10.0]),
        acceptance=0.4,
        n_steps=5000,
        n_walkers=32,
        burn=20,
        thin=5,
        converged=True,
        chain_file=None,
        wall_time_s=0.0,
        log_parameters=["a0"] if prior == "log-uniform" else [],
    )
    return identifiability_table(prob, samp).iloc[0]


def test_a_sharp_posterior_near_a_wide_priors_bound_is_identified_not_a_bound():
    """The issue's case: 0.0609 +- 0.001 is 58 sd from the bound 0.001 of a prior reaching to 2."""
    row = _verdict(np.random.default_rng(0).normal(0.0609, 0.001, 20000))
    assert row["verdict"] == "identified" and row["hdi_gap_low_sd"] > 50
    assert row["headline"].startswith("a0 = 0.06")
    row = _verdict(np.random.default_rng(1).normal(0.123, 0.0145, 20000))  # the a0_dry_mu0
    assert row["verdict"] == "identified"


def test_a_posterior_piled_against_the_lower_bound_is_an_upper_bound():
    rng = np.random.default_rng(2)
    row = _verdict(0.001 + np.abs(rng.normal(0, 0.05, 20000)))
    assert row["verdict"] == "bounded above"
    assert row["upper_95"] == pytest.approx(0.001 + 1.96 * 0.05, rel=0.05)  # the half-normal's 95 % quantile
    assert row["headline"].startswith("a0 < ")


def test_a_posterior_that_is_the_prior_is_not_constrained():
    row = _verdict(np.random.default_rng(3).uniform(0.001, 2.0, 20000))
    assert row["verdict"] == "not constrained" and row["contraction"] == pytest.approx(0, abs=0.05)


def test_a_posterior_piled_against_the_upper_bound_of_a_log_prior_is_a_lower_bound():
    rng = np.random.default_rng(4)
    z = np.log(20000.0) - np.abs(rng.normal(0, 0.3, 20000))
    row = _verdict(np.exp(z), lo=1.0, hi=20000.0, prior="log-uniform")
    assert row["verdict"] == "bounded below"


def test_observed_information_errors_are_the_normal_likelihoods_own():
    # n draws of N(mu, sigma^2): at the maximum, var(mu) = sigma^2 / n and var(sigma) = sigma^2 / (2 n)
    import numpy as np

    from granmix.fitting.least_squares import observed_information_stderr

    rng = np.random.default_rng(4)
    x = rng.normal(2.0, 0.3, size=400)
    mu, sigma = x.mean(), x.std()  # the maximum-likelihood values

    def nll(p):
        return x.size * np.log(p[1]) + np.sum((x - p[0]) ** 2) / (2 * p[1] ** 2)

    se = observed_information_stderr(nll, np.array([mu, sigma]), np.array([-10.0, 1e-3]), np.array([10.0, 5.0]))
    assert se[0] == pytest.approx(sigma / np.sqrt(x.size), rel=1e-5)
    assert se[1] == pytest.approx(sigma / np.sqrt(2 * x.size), rel=1e-5)
    # at a bound, or along a flat direction, no error is given rather than a wrong one
    assert observed_information_stderr(nll, np.array([mu, sigma]), np.array([mu, 1e-3]), np.array([10.0, 5.0])) is None
    assert (
        observed_information_stderr(lambda p: nll(p[:2]), np.array([mu, sigma, 1.0]), -np.ones(3) * 10, np.ones(3) * 10)
        is None
    )
