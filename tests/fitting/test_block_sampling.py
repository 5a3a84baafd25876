"""Sampling a posterior that factorises, one ensemble per block (``sampling.blocks: independent``).

The expected numbers come from the posterior itself computed without a sampler: each block's
density, written out here from eq (36) and the likelihood's definition, integrated on a grid.
"""

import emcee
import numpy as np
import pytest

import granmix.data as gd
from granmix.fitting import ConfigError, fit_least_squares, problem_from_config, sample_posterior
from granmix.fitting.config import SAMPLING_DEFAULTS, check_sampling
from granmix.fitting.problem import CalibrationProblem, DatasetTerm, ParameterSpec

from .test_calibration import _paired_dataset


def test_datasets_that_share_no_varying_parameter_are_separate_blocks_and_a_shared_one_joins_them():
    terms = [
        DatasetTerm("A", {"a0": "p1"}, "s1"),
        DatasetTerm("B", {"a0": "p1"}, "s2"),  # shares p1 with A; its s2 is held fixed
        DatasetTerm("C", {"C_eta": "p3"}, "s3"),
        DatasetTerm("D", {"a0": "p4", "C_eta": "p3"}, "s1"),  # links p4 and p3 to A's block through s1
        DatasetTerm("E", {"a0": "p5"}, "s5"),
    ]
    pars = [
        ParameterSpec("p1", 0.2, min=0, max=1),
        ParameterSpec("s1", 0.1, min=0, max=1),
        ParameterSpec("s2", 0.1, vary=False),
        ParameterSpec("p3", 100, min=1, max=1e3),
        ParameterSpec("s3", 0.1, min=0, max=1),
        ParameterSpec("p4", 0.2, min=0, max=1),
        ParameterSpec("p5", 0.2, min=0, max=1),
        ParameterSpec("s5", 0.1, min=0, max=1),
    ]
    blocks = CalibrationProblem(terms, pars).independent_blocks()
    assert blocks == [["p1", "s1", "p3", "s3", "p4"], ["p5", "s5"]]
    without_d = CalibrationProblem([t for t in terms if t.dataset_id != "D"], pars).independent_blocks()
    assert without_d == [["p1", "s1"], ["p3", "s3"], ["p4"], ["p5", "s5"]]  # p4: its prior alone


@pytest.fixture(scope="module")
def two_liquids(tmp_path_factory):
    root = tmp_path_factory.mktemp("blocks")
    common = dict(nus=[0.59, 0.6, 0.62], rates=[1e-3, 2e-3, 4e-3], sem=0.1)
    _paired_dataset(root, "blk-one", eta0_star=2.15e-3, C_eta=300.0, seed=21, **common)
    _paired_dataset(root, "blk-two", eta0_star=4.3e-3, C_eta=800.0, seed=22, **common)
    gd.add_path(root)
    cfg = {
        "name": "blocks",
        "datasets": [
            {
                "id": "blk-one",
                "quantity": "paired_difference",
                "parameters": {"C_eta": "c_one"},
                "discrepancy": "s_one",
            },
            {
                "id": "blk-two",
                "quantity": "paired_difference",
                "parameters": {"C_eta": "c_two"},
                "discrepancy": "s_two",
            },
        ],
        # declared interleaved, so the first block's columns are 0 and 2 of the chain
        "parameters": {
            "c_one": {"value": 250, "min": 1, "max": 3000},
            "c_two": {"value": 700, "min": 1, "max": 3000},
            "s_one": {"value": 0.05, "min": 0.0, "max": 1.0, "prior": "normal", "prior_mean": 0.0, "prior_sd": 0.2},
            "s_two": {"value": 0.01, "vary": False},
        },
    }
    return problem_from_config(cfg).check(sampling=True).prepare()


def test_each_block_is_sampled_from_its_exact_posterior_and_the_chain_holds_the_whole_log_probability(
    two_liquids, tmp_path
):
    prob = two_liquids
    assert prob.independent_blocks() == [["c_one", "s_one"], ["c_two"]]
    lsq = fit_least_squares(prob)
    f = tmp_path / "chain.h5"
    post = sample_posterior(
        prob, lsq.best, lsq.stderr, walkers=16, steps=3000, seed=5, progress=False, blocks="independent", chain_file=f
    )
    assert post.blocks == [["c_one", "s_one"], ["c_two"]]
    assert post.converged
    col = {n: post.names.index(n) for n in post.names}

    ess = post.samples.shape[0] / 2  # thinned at tau / 2
    for name, term, eta0, s_grid, s_prior_sd in (
        ("c_one", prob.terms[0], 2.15e-3, np.linspace(0.0, 1.0, 801), 0.2),
        ("c_two", prob.terms[1], 4.3e-3, np.array([0.01]), None),  # its scale held at 0.01
    ):
        # eq (36): D = C_eta eta0* gammadot*; variance u^2 + (s D_model)^2; flat prior on C_eta
        d, u, x = term.y * term.scale, term.abs_u * term.scale, eta0 * term.rate
        sample = post.samples[:, col[name]]
        lo, hi = np.percentile(sample, [0.01, 99.99])
        cs = np.linspace(lo - 0.3 * (hi - lo), hi + 0.3 * (hi - lo), 301)
        C, S = np.meshgrid(cs, s_grid, indexing="ij")
        model = C[..., None] * x
        var = u**2 + (S[..., None] * model) ** 2
        logp = -0.5 * np.sum((d - model) ** 2 / var + np.log(var), axis=-1)
        if s_prior_sd is not None:
            logp = logp - 0.5 * (S / s_prior_sd) ** 2
        w = np.exp(logp - logp.max()).sum(axis=1)
        w /= w.sum()
        mean = np.sum(w * cs)
        sd = np.sqrt(np.sum(w * (cs - mean) ** 2))
        assert abs(np.mean(sample) - mean) < 4 * sd / np.sqrt(ess), name
        assert np.std(sample) == pytest.approx(sd, rel=0.08), name
        # issue 42's agreement: the median and the 94 % HDI's ends within 0.1 posterior sd of the exact ones
        from granmix.stats import hdi, hdi_from_grid, quantile_from_grid

        fine = np.linspace(cs[0], cs[-1], 3001)  # the density interpolated: HDI ends finer than the grid's
        wf = np.interp(fine, cs, w)
        assert abs(np.median(sample) - quantile_from_grid(fine, wf, 0.5)) < 0.1 * sd, name
        # each HDI end within 0.1 sd or 4 Monte Carlo errors of a 3 % tail quantile at this ESS (a shortest
        # interval's end scatters more than a quantile; with 100 000 draws both ends agree to 0.01 sd),
        # sqrt(p (1 - p) / ESS) / f(end), whichever is larger (at ESS 4000: about 0.05 sd for a normal);
        # the ESS of the kept samples, thinned at tau / 2 and at most 10 000 of them
        ess_k = min(float(post.ess[col[name]]), ess)
        density = wf / (wf.sum() * (fine[1] - fine[0]))
        for ours, exact in zip(hdi(sample, 0.94), hdi_from_grid(fine, wf, 0.94)):
            mc = np.sqrt(0.03 * 0.97 / ess_k) / np.interp(exact, fine, density)
            assert abs(ours - exact) < max(0.1 * sd, 4 * mc), name

    # the file is one chain of the whole vector: its log-probability is the whole problem's
    back = emcee.backends.HDFBackend(str(f), read_only=True)
    chain, lp = back.get_chain(), back.get_log_prob()
    assert chain.shape == (post.n_steps, 16, 3) and back.iteration == post.n_steps
    some = np.s_[:: max(1, post.n_steps // 7)]
    np.testing.assert_allclose(lp[some], prob.log_probability(chain[some]), rtol=1e-10)


def test_a_block_sampled_chain_resumes_from_its_file_keeping_its_first_steps(two_liquids, tmp_path):
    prob = two_liquids
    lsq = fit_least_squares(prob)
    f = tmp_path / "chain.h5"
    kw = dict(walkers=16, until_converged=False, seed=3, progress=False, chain_file=f, blocks="independent")
    with pytest.warns(RuntimeWarning, match="do not meet the rule"):
        sample_posterior(prob, lsq.best, lsq.stderr, steps=300, **kw)
    first = emcee.backends.HDFBackend(str(f), read_only=True).get_chain()
    with pytest.warns(RuntimeWarning):
        again = sample_posterior(prob, lsq.best, lsq.stderr, steps=700, **kw)
    chain = emcee.backends.HDFBackend(str(f), read_only=True).get_chain()
    assert again.n_steps == 700 and chain.shape[0] == 700
    np.testing.assert_array_equal(chain[:300], first)
    assert not np.array_equal(chain[300:600], first)  # on from the end, not the same draws again


@pytest.mark.parametrize(
    "change, message",
    [
        ({"blocks": "sideways"}, "sampling.blocks = 'sideways' is not auto, joint or independent"),
        ({"blocks": "independent", "pool": "processes"}, "cannot be used with it"),
    ],
)
def test_a_block_setting_the_sampler_cannot_use_is_refused_naming_it(change, message):
    samp = dict(SAMPLING_DEFAULTS, **change)
    with pytest.raises(ConfigError, match=message):
        check_sampling(samp, "cfg.yaml", 2)


@pytest.mark.parametrize("blocks", ["joint", "independent"])
def test_a_start_on_a_prior_bound_spreads_the_walkers_inside_it(two_liquids, tmp_path, blocks):
    # a discrepancy scale the least-squares fit put at its bound 0, with no standard error: the start
    # ball used to be clipped onto the bound, all walkers at one value, which emcee refuses
    prob = two_liquids
    lsq = fit_least_squares(prob)
    start, stderr = dict(lsq.best, s_one=0.0), dict(lsq.stderr, s_one=float("nan"))
    f = tmp_path / "chain.h5"
    kw = dict(walkers=16, steps=50, until_converged=False, progress=False, chain_file=f, blocks=blocks)
    with pytest.warns(RuntimeWarning, match="do not meet the rule"):
        post = sample_posterior(prob, start, stderr, **kw)
    first = emcee.backends.HDFBackend(str(f), read_only=True).get_chain()[0, :, post.names.index("s_one")]
    assert np.unique(first).size == 16 and np.all((first > 0.0) & (first < 1.0))


def test_a_chain_continues_the_way_it_was_sampled_and_refuses_the_other_way(two_liquids, tmp_path):
    from granmix._errors import GranmixError

    prob = two_liquids
    lsq = fit_least_squares(prob)
    kw = dict(walkers=16, until_converged=False, seed=3, progress=False)
    for first in ("joint", "independent"):
        f = tmp_path / f"{first}.h5"
        with pytest.warns(RuntimeWarning):
            sample_posterior(prob, lsq.best, lsq.stderr, steps=100, chain_file=f, blocks=first, **kw)
        with pytest.warns(RuntimeWarning):  # auto: as the file was sampled
            again = sample_posterior(prob, lsq.best, lsq.stderr, steps=200, chain_file=f, **kw)
        assert again.n_steps == 200 and (again.blocks is not None) == (first == "independent")
        other = "independent" if first == "joint" else "joint"
        with pytest.raises(GranmixError, match=f"sampled with blocks = {first}; it cannot be continued"):
            sample_posterior(prob, lsq.best, lsq.stderr, steps=300, chain_file=f, blocks=other, **kw)
