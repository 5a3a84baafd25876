"""The sampling core: independent ensembles, exact stationary laws, the stopping rule, resumption."""

import numpy as np
import pytest

from granmix.stats.ensemble import EnsembleMove, convergence_diagnostics, sample_to_ess, split_rhat

COV = np.array([[1.0, 0.9], [0.9, 1.0]])
PREC = np.linalg.inv(COV)
MEAN = np.array([1.0, -2.0])


def correlated_gaussian(x):
    d = np.atleast_2d(x) - MEAN
    return -0.5 * np.einsum("ij,jk,ik->i", d, PREC, d)


@pytest.mark.parametrize("shift", [0.0, 1.0])
def test_split_rhat_equals_arviz_rank_normalised_rhat(shift):
    az = pytest.importorskip("arviz")
    rng = np.random.default_rng(3)
    x = rng.standard_normal((4, 600))
    x[0] += shift  # one chain elsewhere: R-hat well above 1
    ours = split_rhat(x)
    theirs = float(az.rhat(x, method="rank"))
    assert ours == pytest.approx(theirs, rel=1e-10)
    if shift:
        assert ours > 1.01  # the rule's threshold sees it


@pytest.mark.parametrize("kinds", [(("stretch", 1.0),), (("de", 1.0),), (("stretch", 0.5), ("de", 0.5))])
def test_each_move_samples_a_correlated_gaussian_to_its_mean_and_covariance(kinds):
    rng = np.random.default_rng(0)
    p0 = MEAN + 0.01 * rng.standard_normal((64, 2))
    run = sample_to_ess(correlated_gaussian, p0, n_ensembles=4, kinds=kinds, seed=5, target_ess=3000)
    assert run.converged, run.reason
    x = run.kept_chain().reshape(-1, 2)
    ess = float(np.min(run.ess))
    # the mean within 4 Monte Carlo standard errors (sd / sqrt(ESS)), the covariance within 10 %
    assert np.all(np.abs(x.mean(axis=0) - MEAN) < 4.0 / np.sqrt(ess))
    assert np.cov(x.T) == pytest.approx(COV, rel=0.1, abs=0.05)
    assert np.nanmax(run.rhat) <= 1.01


def test_blocks_each_accepted_on_its_own_factor_sample_the_product_exactly():
    # two independent factors: N(0, 1) in x0 and N(3, 0.5^2) in (x1); a log-uniform-free check
    def parts(x):
        x = np.atleast_2d(x)
        a = -0.5 * x[:, 0] ** 2
        b = -0.5 * ((x[:, 1] - 3.0) / 0.5) ** 2
        return np.stack([a + b, a, b], axis=1)

    rng = np.random.default_rng(1)
    p0 = np.array([0.0, 3.0]) + 0.01 * rng.standard_normal((32, 2))
    run = sample_to_ess(parts, p0, n_ensembles=4, groups=[[0], [1]], seed=2, target_ess=4000)
    x = run.kept_chain().reshape(-1, 2)
    assert x.mean(axis=0) == pytest.approx([0.0, 3.0], abs=0.08)
    assert x.std(axis=0) == pytest.approx([1.0, 0.5], rel=0.06)
    # the chain's log-probability is the sum of the blocks' parts (emcee's blobs)
    lp = run.sampler.get_log_prob()[-1]
    blobs = run.sampler.get_blobs()[-1]
    assert lp == pytest.approx(blobs.sum(axis=1))


def test_ensembles_never_exchange_walkers_and_rhat_flags_two_that_found_different_modes():
    # two narrow modes 20 sd apart; ensemble 0 starts in one, ensemble 1 in the other
    def two_modes(x):
        x = np.atleast_2d(x)
        return np.logaddexp(-0.5 * np.sum((x + 10) ** 2, axis=1), -0.5 * np.sum((x - 10) ** 2, axis=1))

    rng = np.random.default_rng(4)
    p0 = 0.1 * rng.standard_normal((32, 2))
    p0[0::2] -= 10.0  # walkers 0, 2, 4, ...: ensemble 0
    p0[1::2] += 10.0
    run = sample_to_ess(two_modes, p0, n_ensembles=2, seed=1, first_steps=400, stop_on_ess=False)
    last = run.sampler.get_chain()[-1]
    assert np.all(last[0::2] < -5) and np.all(last[1::2] > 5)
    assert not run.converged
    assert np.min(run.rhat) > 1.5


def test_a_run_that_meets_max_steps_first_says_so_and_is_not_converged():
    rng = np.random.default_rng(0)
    p0 = MEAN + 0.01 * rng.standard_normal((16, 2))
    run = sample_to_ess(correlated_gaussian, p0, n_ensembles=2, target_ess=10**6, first_steps=200, max_steps=400)
    assert not run.converged
    assert run.n_steps == 400
    assert "max_steps" in run.reason


def test_a_run_resumed_from_its_backend_continues_the_same_chain(tmp_path):
    import emcee

    rng = np.random.default_rng(0)
    p0 = MEAN + 0.01 * rng.standard_normal((16, 2))
    whole = sample_to_ess(correlated_gaussian, p0, n_ensembles=2, seed=9, first_steps=300, stop_on_ess=False)
    backend = emcee.backends.HDFBackend(str(tmp_path / "chain.h5"))
    backend.reset(16, 2)
    sample_to_ess(correlated_gaussian, p0, n_ensembles=2, seed=9, first_steps=120, stop_on_ess=False, backend=backend)
    again = emcee.backends.HDFBackend(str(tmp_path / "chain.h5"))
    sample_to_ess(correlated_gaussian, p0, n_ensembles=2, seed=9, first_steps=300, stop_on_ess=False, backend=again)
    assert again.iteration == 300
    np.testing.assert_array_equal(again.get_chain(), whole.sampler.get_chain())


def test_burn_in_is_five_autocorrelation_times_and_ess_is_kept_steps_times_walkers_over_tau():
    rng = np.random.default_rng(2)
    # an AR(1) walker ensemble with known tau = (1 + r) / (1 - r) = 19 for r = 0.9
    r, n, w = 0.9, 4000, 8
    x = np.zeros((n, w, 1))
    for t in range(1, n):
        x[t] = r * x[t - 1] + np.sqrt(1 - r * r) * rng.standard_normal((w, 1))
    d = convergence_diagnostics(x, n_ensembles=2)
    assert d["tau"][0] == pytest.approx(19.0, rel=0.2)
    assert d["burn"] == pytest.approx(5 * d["tau"][0], rel=0.2)
    assert d["ess"][0] == pytest.approx(d["n_kept"] * w / d["tau"][0])


def test_a_move_with_an_unknown_kind_or_too_few_walkers_per_ensemble_is_refused():
    from granmix._errors import GranmixError

    with pytest.raises(GranmixError, match="move kinds"):
        EnsembleMove(kinds=(("walk", 1.0),))
    with pytest.raises(GranmixError, match="each ensemble needs"):
        sample_to_ess(correlated_gaussian, np.zeros((12, 2)), n_ensembles=4)


def test_the_median_and_94_percent_hdi_of_a_skewed_posterior_are_within_a_tenth_of_its_sd():
    """ln x normal (x log-normal, skewed), sampled in x: the exact median is 1 and the exact 94 %
    HDI of x solves f(lo) = f(hi) with 94 % between them; with 20 000 effective samples the
    Monte Carlo error of each is well under 0.1 sd, so 0.1 sd (issue 42's agreement) is a test
    of the sampler's law, not of its noise."""
    from scipy import optimize, stats

    s = 0.4
    law = stats.lognorm(s)

    def log_prob(x):
        x = np.atleast_2d(x)[:, 0]
        out = np.full(x.shape, -np.inf)
        ok = x > 0
        out[ok] = law.logpdf(x[ok])
        return out

    def width(lo):
        return law.ppf(law.cdf(lo) + 0.94) - lo

    lo = optimize.minimize_scalar(width, bounds=(1e-6, law.ppf(0.059)), method="bounded", options={"xatol": 1e-10}).x
    exact = (lo, law.ppf(law.cdf(lo) + 0.94))
    rng = np.random.default_rng(1)
    p0 = 1.0 + 0.01 * rng.standard_normal((64, 1))
    run = sample_to_ess(log_prob, p0, n_ensembles=4, seed=3, target_ess=20000)
    x = run.kept_chain().ravel()
    from granmix.stats import hdi

    sd = law.std()
    assert abs(np.median(x) - 1.0) < 0.1 * sd
    for ours, want in zip(hdi(x, 0.94), exact):
        assert abs(ours - want) < 0.1 * sd
