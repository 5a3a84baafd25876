"""The stacked likelihood (one pass over every a0/C_eta term) is the per-term sum, on every shipped config."""

import numpy as np
import pytest

from granmix.fitting import problem_from_config
from granmix.fitting.config import load_config


@pytest.mark.parametrize("name", ["default", "friction", "boyer-newtonian"])
def test_the_stacked_log_likelihood_equals_the_sum_over_terms_evaluated_one_by_one(name):
    prob = problem_from_config(load_config(name)).prepare()
    assert prob._stacked.terms, "every shipped config has terms the stacked pass takes"
    names = prob.varying
    lo = np.array([prob.parameters[n].min for n in names])
    hi = np.array([prob.parameters[n].max for n in names])
    x0 = np.array([prob.parameters[n].value for n in names])
    rng = np.random.default_rng(0)
    theta = np.clip(x0 + 0.05 * (hi - lo) * rng.standard_normal((40, len(names))), lo + 1e-9, hi)
    by_term = 0.0
    for _, _, r, s2 in prob.term_parts(prob.values(theta)):  # the per-term path, every term
        by_term = by_term - 0.5 * np.sum(r**2 + np.log(2 * np.pi * s2), axis=-1)
    np.testing.assert_allclose(prob.log_likelihood(theta), by_term, rtol=1e-12)
    groups = [[names.index(n) for n in b] for b in prob.independent_blocks()]
    np.testing.assert_allclose(
        prob.log_probability_blocks(theta, groups).sum(-1), prob.log_probability(theta), rtol=1e-12
    )


@pytest.mark.parametrize("name", ["default", "friction", "boyer-newtonian"])
def test_the_priors_evaluated_at_once_are_each_parameters_own(name):
    prob = problem_from_config(load_config(name)).prepare()
    names = prob.varying
    lo = np.array([prob.parameters[n].min for n in names])
    hi = np.array([prob.parameters[n].max for n in names])
    theta = lo + (hi - lo) * np.random.default_rng(1).uniform(-0.2, 1.2, (300, len(names)))  # some outside
    each = prob.log_prior_each(theta)
    one_by_one = np.stack([prob.parameters[n].log_prior(theta[:, k]) for k, n in enumerate(names)], axis=1)
    np.testing.assert_array_equal(np.isinf(each), np.isinf(one_by_one))
    ok = np.isfinite(one_by_one)
    np.testing.assert_allclose(each[ok], one_by_one[ok], rtol=1e-14)
