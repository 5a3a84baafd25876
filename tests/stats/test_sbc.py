"""Simulation-based calibration of the sampling core (Talts, Betancourt, Simpson, Vehtari & Gelman 2018).

Parameters drawn from the prior, data simulated from the paper's stress model, the posterior
sampled by the core from a start that knows nothing of the truth: the rank of the true value among
posterior draws is then uniform, for every parameter, if and only if the sampler (with its burn-in
and stopping rule) draws from the posterior. A sampler that stopped early or kept its burn-in
piles the ranks up in the middle or at the ends.
"""

import numpy as np
from scipy import stats

from granmix.model import StressBasis, presets
from granmix.model.kinetic_theory import viscosity_function_of_f_eta
from granmix.stats.ensemble import sample_to_ess

#: replicates and posterior draws per replicate (ranks 0..DRAWS)
REPLICATES = 80
DRAWS = 99
NOISE = 0.05  # the simulated points' relative error (ln units)
LO = np.array([0.05, np.log(50.0)])  # a0, ln C_eta: flat priors on these
HI = np.array([0.5, np.log(5000.0)])


def _design():
    m = presets.get("ness-sun-2015")
    nu = np.repeat([0.57, 0.59, 0.61, 0.63], 3)
    rate = np.tile([1e-5, 1e-4, 1e-3], 4)
    return StressBasis(m, nu, rate).linear_parts()


def _model(theta, parts):
    A, B, E, fe = parts
    a0, c = theta[..., :1], np.exp(theta[..., 1:2])
    return a0 * A + B + E * viscosity_function_of_f_eta(fe, c)


def _log_posterior(ln_y, parts):
    """The flat-prior posterior of ``(a0, ln C_eta)`` given the simulated ``ln y`` (vectorised)."""

    def log_prob(z):
        z = np.atleast_2d(z)
        inside = np.all((z >= LO) & (z <= HI), axis=1)
        out = np.full(z.shape[0], -np.inf)
        d = ln_y - np.log(_model(z[inside], parts))
        out[inside] = -0.5 * np.sum(d * d, axis=1) / NOISE**2
        return out

    return log_prob


def test_the_ranks_of_prior_draws_among_posterior_draws_are_uniform():
    parts = _design()
    rng = np.random.default_rng(2026)
    ranks = np.empty((REPLICATES, 2), dtype=int)
    for r in range(REPLICATES):
        truth = rng.uniform(LO, HI)
        ln_y = np.log(_model(truth, parts)) + NOISE * rng.standard_normal(parts[0].size)

        log_prob = _log_posterior(ln_y, parts)
        start = rng.uniform(LO, HI)  # anywhere in the prior, not at the truth
        p0 = np.clip(start + 1e-3 * (HI - LO) * rng.standard_normal((32, 2)), LO, HI)
        run = sample_to_ess(log_prob, p0, n_ensembles=4, seed=r, target_ess=400, first_steps=300)
        kept = run.kept_chain().reshape(-1, 2)
        pick = kept[np.linspace(0, len(kept) - 1, DRAWS).astype(int)]  # spread over the kept chain
        ranks[r] = np.sum(pick < truth, axis=0)
    for k, name in enumerate(("a0", "ln C_eta")):
        counts = np.bincount(ranks[:, k] * 10 // (DRAWS + 1), minlength=10)
        p = stats.chisquare(counts).pvalue
        assert p > 1e-3, f"{name}: ranks {counts.tolist()} are not uniform (chi2 p = {p:.2g})"
    # and not trivially: the posterior is much narrower than the prior (the data inform both)
    assert np.std(pick, axis=0)[0] < 0.2 * (HI - LO)[0]


def test_sbc_sees_a_sampler_that_keeps_its_start():
    """The check can fail: draws taken from the first steps of a chain started far off give ranks
    that pile up at one end."""
    parts = _design()
    rng = np.random.default_rng(7)
    ranks = []
    for r in range(30):
        truth = rng.uniform(LO, HI)
        ln_y = np.log(_model(truth, parts)) + NOISE * rng.standard_normal(parts[0].size)

        log_prob = _log_posterior(ln_y, parts)
        p0 = np.clip(LO + 1e-3 * (HI - LO) * rng.uniform(size=(32, 2)), LO, HI)  # all in one corner
        run = sample_to_ess(log_prob, p0, n_ensembles=4, seed=r, first_steps=3, stop_on_ess=False)
        draws = run.sampler.get_chain().reshape(-1, 2)  # burn-in kept: the start's corner
        ranks.append(np.sum(draws[np.linspace(0, len(draws) - 1, DRAWS).astype(int)] < truth, axis=0))
    counts = np.bincount(np.array(ranks)[:, 0] * 10 // (DRAWS + 1), minlength=10)
    assert stats.chisquare(counts).pvalue < 1e-3
