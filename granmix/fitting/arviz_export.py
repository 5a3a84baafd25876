"""The posterior as ArviZ ``InferenceData``, with the pointwise log-likelihood.

The chain's own diagnostics (ESS, R-hat over independent ensembles) come from the sampling core,
:mod:`granmix.stats.ensemble`, and need no ArviZ.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Iterable

import emcee
import numpy as np
from numpy.typing import ArrayLike

from .problem import CalibrationProblem

if TYPE_CHECKING:
    from pathlib import Path

    import arviz as az

    from .sampler import SamplingResult
from .posterior import chain_in_parameters

__all__ = ["to_arviz", "pointwise_log_likelihood", "to_inference_data"]


def to_arviz(
    chain_file: str | Path, names: list[str], burn: int = 0, log_parameters: Iterable[str] = ()
) -> az.InferenceData:
    """ArviZ InferenceData from an emcee HDF5 chain (R-hat, ESS); needs the ``arviz`` extra (major version 0)."""
    from granmix._optional import import_arviz

    try:
        az = import_arviz()
    except ImportError:
        raise ImportError("ArviZ diagnostics need: pip install 'granmix[arviz]'") from None
    backend = emcee.backends.HDFBackend(str(chain_file), read_only=True)
    chain = chain_in_parameters(backend.get_chain(discard=burn), names, log_parameters)  # (steps, walkers, ndim)
    return az.from_dict(posterior={n: chain[:, :, k].T for k, n in enumerate(names)})


def pointwise_log_likelihood(problem: CalibrationProblem, theta: ArrayLike) -> dict:
    """``{dataset id: ln L_i}`` of every point for each parameter vector in ``theta`` (``(n, k)``).

    ``ln L_i = -(r_i^2 + ln(2 pi s_i^2)) / 2`` (the likelihood of ``problem.py``); summed over all
    points of all terms it is :meth:`CalibrationProblem.log_likelihood`.
    """
    problem.prepare()
    theta = np.atleast_2d(np.asarray(theta, dtype=float))
    out = {}
    for t, _, r, s2 in problem.term_parts(problem.values(theta)):
        ll = -0.5 * (np.asarray(r) ** 2 + np.log(2 * np.pi * np.asarray(s2)))
        key = t.dataset_id if t.dataset_id not in out else f"{t.dataset_id}#{len(out)}"
        out[key] = np.broadcast_to(ll, (theta.shape[0], t.y.size)).copy()
    return out


def to_inference_data(problem: CalibrationProblem, samp: SamplingResult) -> az.InferenceData:
    """ArviZ ``InferenceData`` of a posterior: ``posterior``, pointwise ``log_likelihood`` (one variable
    per dataset), ``sample_stats`` (``lp``) and ``observed_data``; needs the ``arviz`` extra.

    With the chain file (``samp.chain_file``), each walker is a chain, burnt in and thinned as
    the samples are (``samp.burn``, ``samp.thin``): ``az.rhat`` and ``az.ess`` then compare walkers,
    as for emcee (they are not independent chains, so R-hat is a diagnostic of mixing between
    walkers, not a proof of convergence). Without it the samples form one chain (R-hat is then
    undefined). ``az.loo(idata, var_name=DATASET)`` gives PSIS-LOO for that dataset's points;
    comparing two calibrations (say ``nu_c`` fixed against free) needs the same points in both.
    """
    from granmix._optional import import_arviz

    try:
        az = import_arviz()
    except ImportError:
        raise ImportError("InferenceData needs ArviZ: pip install 'granmix[arviz]'") from None
    if samp.chain_file and Path(samp.chain_file).exists():
        backend = emcee.backends.HDFBackend(str(samp.chain_file), read_only=True)
        chain = chain_in_parameters(
            backend.get_chain(discard=samp.burn, thin=samp.thin), samp.names, samp.log_parameters or ()
        )
        chain = np.swapaxes(chain, 0, 1)  # (walkers, draws, ndim): walkers as chains
    else:
        chain = samp.samples[None]
    n_chain, n_draw, ndim = chain.shape
    theta = chain.reshape(-1, ndim)
    ll = pointwise_log_likelihood(problem, theta)
    lp = np.asarray(problem.log_probability(theta), dtype=float)
    observed = {}
    for t in problem.terms:
        observed[t.dataset_id] = t.y * (t.scale if t.linear else 1.0)
    return az.from_dict(
        posterior={n: chain[:, :, k] for k, n in enumerate(samp.names)},
        log_likelihood={k: v.reshape(n_chain, n_draw, -1) for k, v in ll.items()},
        sample_stats={"lp": lp.reshape(n_chain, n_draw)},
        observed_data=observed,
        attrs={"granmix_problem": problem.name, "log_parameters": ",".join(samp.log_parameters or [])},
    )
