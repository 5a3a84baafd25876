"""Posterior sampling with emcee, convergence diagnostics, and credibility of reference values.

The chain starts in a small ball around the least-squares optimum (lmfit
issue #601: MCMC after a fit, not instead of one).  After every run the
integrated autocorrelation time ``tau`` of each parameter, the acceptance
fraction and ``N / tau`` are reported; a chain shorter than ``50 tau`` gives a
warning, not an error (emcee issues #374, #195).  With ``until_converged`` the
chain is extended until ``N > 50 max(tau)`` or ``max_steps``.  Burn-in is
``2 max(tau)`` and thinning ``max(1, tau_min / 2)``.  Chains are stored in
emcee's HDF5 backend so a run resumes.
"""

from __future__ import annotations

import logging

import math
import sys
import warnings
from dataclasses import dataclass

import emcee
import numpy as np

from .problem import CalibrationProblem
from granmix._errors import GranmixError
from numpy.typing import ArrayLike
from typing import TYPE_CHECKING, Iterable

if TYPE_CHECKING:
    from pathlib import Path

    import arviz as az
    import pandas as pd

__all__ = [
    "prior_sensitivity",
    "SamplingResult",
    "sample_posterior",
    "hdi",
    "credibility_table",
    "posterior_predictive_table",
    "to_arviz",
    "arviz_diagnostics",
    "identifiability_table",
    "EDGE_FRACTION",
    "EDGE_DENSITY",
    "to_inference_data",
    "pointwise_log_likelihood",
]


_log = logging.getLogger(__name__)


@dataclass
class SamplingResult:
    names: list
    samples: np.ndarray  #: flat, burnt-in and thinned (n, ndim)
    tau: np.ndarray
    acceptance: float
    n_steps: int
    n_walkers: int
    burn: int
    thin: int
    converged: bool
    chain_file: str | None
    wall_time_s: float
    log_parameters: list = None  #: sampled as ln x (the chain file stores ln x for these)

    @property
    def n_over_tau(self) -> np.ndarray:
        return self.n_steps / self.tau

    def summary_frame(self) -> pd.DataFrame:
        import pandas as pd

        rows = []
        logs = set(self.log_parameters or ())
        for k, n in enumerate(self.names):
            x = self.samples[:, k]
            # a log-uniform parameter's intervals are shortest in ln x, the space it was sampled in
            lo68, hi68 = hdi_in(x, 0.68, log=n in logs)
            lo95, hi95 = hdi_in(x, 0.95, log=n in logs)
            rows.append(
                {
                    "parameter": n,
                    "mean": x.mean(),
                    "sd": x.std(ddof=1),
                    "median": np.median(x),
                    "hdi68_low": lo68,
                    "hdi68_high": hi68,
                    "hdi95_low": lo95,
                    "hdi95_high": hi95,
                    "tau": self.tau[k],
                    "N_over_tau": self.n_steps / self.tau[k],
                }
            )
        return pd.DataFrame(rows)

    def diagnostics(self) -> dict:
        return {
            "tau": dict(zip(self.names, map(float, self.tau))),
            "acceptance_fraction": self.acceptance,
            "n_steps": self.n_steps,
            "n_walkers": self.n_walkers,
            "burn": self.burn,
            "thin": self.thin,
            "N_over_tau": dict(zip(self.names, map(float, self.n_steps / self.tau))),
            "converged_N_gt_50_tau": self.converged,
            "n_samples": int(self.samples.shape[0]),
            "log_parameters": list(self.log_parameters or []),
            "wall_time_s": self.wall_time_s,
        }


class BufferedHDFBackend(emcee.backends.HDFBackend):
    """emcee's HDF5 backend, writing steps in blocks instead of opening the file at every step.

    ``HDFBackend.save_step`` opens the file once per step, which made sampling
    about 8 times slower than the chain itself here.  This subclass keeps the
    steps in memory and writes them every ``flush_every`` steps and on
    :meth:`flush`, in the same file layout, so ``HDFBackend(path)`` reads it and
    a stopped run resumes from the last flushed step.  No blobs.
    """

    def __init__(self, filename: str, flush_every: int = 500, **kw) -> None:
        super().__init__(filename, **kw)
        self.flush_every = int(flush_every)
        self._buf = []

    def save_step(self, state: emcee.State, accepted: np.ndarray) -> None:
        self._buf.append(
            (np.array(state.coords), np.array(state.log_prob), np.array(accepted, dtype=int), state.random_state)
        )
        if len(self._buf) >= self.flush_every:
            self.flush()

    def flush(self) -> None:
        if not self._buf:
            return
        with self.open("a") as f:
            g = f[self.name]
            it = int(g.attrs["iteration"])
            n = len(self._buf)
            g["chain"][it : it + n] = np.stack([b[0] for b in self._buf])
            g["log_prob"][it : it + n] = np.stack([b[1] for b in self._buf])
            g["accepted"][:] += np.sum([b[2] for b in self._buf], axis=0)
            last = self._buf[-1][3]
            if last is not None:
                for i, v in enumerate(last):
                    g.attrs[f"random_state_{i}"] = v
            g.attrs["iteration"] = it + n
        self._buf = []


def hdi(x: ArrayLike, mass: float) -> tuple[float, float]:
    """Shortest interval holding ``mass`` of the samples ``x``."""
    x = np.sort(np.asarray(x))
    n = x.size
    k = max(1, int(math.floor(mass * n)))
    widths = x[k:] - x[: n - k]
    i = int(np.argmin(widths))
    return float(x[i]), float(x[i + k])


def hdi_in(x: ArrayLike, mass: float, *, log: bool = False) -> tuple[float, float]:
    """:func:`hdi` of ``x``, or of ``ln x`` mapped back when ``log`` (for log-uniform parameters)."""
    if not log:
        return hdi(x, mass)
    lo, hi = hdi(np.log(np.asarray(x, dtype=float)), mass)
    return float(np.exp(lo)), float(np.exp(hi))


#: width of the band at each prior bound (as a fraction of the prior range, in the sampled space)
#: whose posterior density tells whether the data exclude that bound
EDGE_FRACTION = 0.05
#: a bound is not excluded when the posterior density next to it is at least this fraction of the
#: posterior's highest density (a likelihood ratio of 1/4 or more, under the flat prior of that space)
EDGE_DENSITY = 0.25


def identifiability_table(problem: CalibrationProblem, samp: SamplingResult) -> pd.DataFrame:
    """What the data say about each parameter: identified, only bounded, or not at all.

    Per parameter, in the space it was sampled in (``ln x`` for a log-uniform prior):

    * ``contraction = 1 - var_posterior / var_prior`` (0: the posterior is the prior; 1: a point);
    * ``edge_density_low`` / ``edge_density_high``: the posterior density in the band of
      :data:`EDGE_FRACTION` of the prior range next to each bound, over the highest density in
      any such band (a histogram of 1 / EDGE_FRACTION bins): near 0 where the data exclude the
      bound, near 1 where the posterior is still flat there;
    * ``verdict``: ``bounded above`` (the low bound is not excluded: density >= :data:`EDGE_DENSITY`
      there, or the 95 % HDI reaches into the band next to it; the data give an upper bound only,
      ``upper_95`` the one-sided 95 % quantile), ``bounded
      below`` (likewise, ``lower_95``), ``not constrained`` (both bounds), ``identified``
      (neither, and contraction >= 0.9), else ``weakly identified``;
    * ``headline``: the text to print, a value with its 95 % HDI or a bound.
    """
    import pandas as pd

    rows = []
    logs = set(samp.log_parameters or ())
    for k, n in enumerate(samp.names):
        spec = problem.parameters[n]
        x = samp.samples[:, k]
        log = n in logs or spec.prior == "log-uniform"
        z = np.log(x) if log else x
        lo, hi = (math.log(spec.min), math.log(spec.max)) if log else (spec.min, spec.max)
        if spec.prior == "normal":
            prior_var = spec.prior_sd**2
        else:
            prior_var = (hi - lo) ** 2 / 12.0
        if math.isfinite(hi - lo):
            counts, _ = np.histogram(z, bins=int(round(1 / EDGE_FRACTION)), range=(lo, hi))
            m_lo, m_hi = counts[0] / counts.max(), counts[-1] / counts.max()
        else:
            m_lo = m_hi = 0.0
        contraction = float(1.0 - np.var(z, ddof=1) / prior_var) if math.isfinite(prior_var) else float("nan")
        lo95, hi95 = hdi_in(x, 0.95, log=log)
        z95 = (math.log(lo95), math.log(hi95)) if log else (lo95, hi95)
        # a bound is not excluded where the posterior is still dense next to it, or where the 95 % HDI
        # reaches into the band next to it (then the interval's end is the prior's, not the data's)
        band = EDGE_FRACTION * (hi - lo)
        open_lo = m_lo >= EDGE_DENSITY or (math.isfinite(band) and z95[0] < lo + band)
        open_hi = m_hi >= EDGE_DENSITY or (math.isfinite(band) and z95[1] > hi - band)
        med = float(np.median(x))
        if open_lo and open_hi:
            verdict, head = (
                "not constrained",
                f"{n}: not constrained by the data (the posterior is the prior, [{spec.min:g}, {spec.max:g}])",
            )
        elif open_lo:
            q = float(np.quantile(x, 0.95))
            verdict, head = (
                "bounded above",
                f"{n} < {q:.4g} at 95 % (an upper bound only: the data do not exclude "
                f"the prior's lower bound {spec.min:g})",
            )
        elif open_hi:
            q = float(np.quantile(x, 0.05))
            verdict, head = (
                "bounded below",
                f"{n} > {q:.4g} at 95 % (a lower bound only: the data do not exclude "
                f"the prior's upper bound {spec.max:g})",
            )
        else:
            verdict = "identified" if contraction >= 0.9 else "weakly identified"
            head = (
                f"{n} = {med:.4g}, 95 % HDI [{lo95:.4g}, {hi95:.4g}] (posterior median; {verdict}, "
                f"contraction {contraction:.3f})"
            )
        rows.append(
            {
                "parameter": n,
                "space": "log" if log else "linear",
                "contraction": contraction,
                "edge_density_low": float(m_lo),
                "edge_density_high": float(m_hi),
                "median": med,
                "hdi95_low": lo95,
                "hdi95_high": hi95,
                "upper_95": float(np.quantile(x, 0.95)),
                "lower_95": float(np.quantile(x, 0.05)),
                "verdict": verdict,
                "headline": head,
            }
        )
    return pd.DataFrame(rows)


def _ignore_sigint():
    """Pool workers leave Ctrl-C to the parent, which stops between steps (see ``_run_steps``)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _pool(kind):
    if kind in (None, "none"):
        return None
    if kind == "processes":
        import multiprocessing

        _log.warning(
            "pool processes: one walker per call across processes; at this problem size the default vectorised "
            "sampler (all walkers in one call) is many times faster (benchmarks/bench_calibration.py measures it)"
        )
        return multiprocessing.get_context("fork").Pool(initializer=_ignore_sigint)
    if kind == "mpi":
        try:
            from schwimmbad import MPIPool
        except ImportError:
            raise ImportError("--pool mpi needs schwimmbad and mpi4py: pip install 'granmix[mpi]'") from None
        pool = MPIPool()
        if not pool.is_master():
            pool.wait()
            sys.exit(0)
        return pool
    raise GranmixError(f"unknown pool {kind!r}; use none, processes or mpi")


class _LogProb:
    """Log-probability in the sampler's coordinates (picklable for process pools).

    Parameters with a log-uniform prior are sampled as ``z = ln x``: the stretch
    move then mixes a scale parameter as well as a location one.  The density in
    ``z`` carries the Jacobian ``x``, so any prior stays exact (a log-uniform one
    becomes uniform in ``z``).
    """

    def __init__(self, problem, log_idx):
        self.problem = problem
        self.log_idx = list(log_idx)

    def to_x(self, z):
        x = np.array(z, dtype=float, copy=True)
        x[..., self.log_idx] = np.exp(x[..., self.log_idx])
        return x

    def __call__(self, z):
        z = np.asarray(z, dtype=float)
        return self.problem.log_probability(self.to_x(z)) + np.sum(z[..., self.log_idx], axis=-1)


def _run_steps(sampler, state, steps: int, show: bool):
    """Advance ``sampler`` by ``steps`` from ``state`` and return the last state.

    Ctrl-C is taken between steps, not inside the log-probability: emcee prints its own traceback
    for any exception raised in the user's function, a KeyboardInterrupt included, so a SIGINT that
    lands there would reach the user as a screenful. The first SIGINT is noted and raised as
    ``KeyboardInterrupt`` once the current step is complete (so a chain file holds whole steps);
    a second one interrupts at once.
    """
    import signal
    import threading

    if steps <= 0:
        return state
    if threading.current_thread() is not threading.main_thread() or signal.getsignal(signal.SIGINT) in (
        signal.SIG_IGN,
        None,
    ):
        for state in sampler.sample(state, iterations=steps, progress=show):
            pass
        return state
    asked = []

    def note(signum, frame):
        if asked:
            raise KeyboardInterrupt
        asked.append(signum)

    previous = signal.signal(signal.SIGINT, note)
    try:
        for state in sampler.sample(state, iterations=steps, progress=show):
            if asked:
                raise KeyboardInterrupt
    finally:
        signal.signal(signal.SIGINT, previous)
    if asked:  # arrived during the last step
        raise KeyboardInterrupt
    return state


def sample_posterior(
    problem: CalibrationProblem,
    start: dict,
    stderr: dict,
    *,
    walkers: int = 32,
    steps: int = 3000,
    until_converged: bool = True,
    max_steps: int = 40000,
    seed: int = 1,
    chain_file: str | Path | None = None,
    pool: str | None = None,
    vectorize: bool = True,
    progress: bool = True,
    thin_target: int = 2000,
) -> SamplingResult:
    import time

    problem.check(sampling=True).prepare()
    names = problem.varying
    ndim = len(names)
    if int(walkers) != walkers or walkers < 2 * ndim:
        raise GranmixError(
            f"walkers = {walkers!r}: emcee needs a whole number of at least 2 x {ndim} varying parameters"
        )
    walkers = int(walkers)
    rng = np.random.default_rng(seed)
    log_idx = [k for k, n in enumerate(names) if problem.parameters[n].prior == "log-uniform"]
    fn = _LogProb(problem, log_idx)
    # a small ball around the optimum, in the sampler's coordinates, inside the bounds
    p0 = np.empty((walkers, ndim))
    for k, n in enumerate(names):
        spec, x0, se = problem.parameters[n], start[n], stderr.get(n)
        if k in log_idx:
            lo, hi, c = math.log(spec.min), math.log(spec.max), math.log(x0)
            width = min(0.1, 0.1 * se / x0) if se else 0.01
        else:
            lo, hi, c = spec.min, spec.max, x0
            width = min(0.1 * se, 0.01 * (hi - lo)) if se else 0.01 * (hi - lo)
        margin = 1e-6 * (hi - lo)
        p0[:, k] = np.clip(c + width * rng.standard_normal(walkers), lo + margin, hi - margin)
    if not np.all(np.isfinite(fn(p0))):
        raise GranmixError("some starting walkers have zero prior probability; check the bounds and the start values")
    backend = None
    if chain_file:
        from pathlib import Path

        fresh = not Path(chain_file).exists()
        backend = BufferedHDFBackend(str(chain_file))
        if fresh or backend.iteration == 0 or backend.shape != (walkers, ndim):
            backend.reset(walkers, ndim)
    use_pool = _pool(pool)
    vec = vectorize and use_pool is None
    sampler = emcee.EnsembleSampler(
        walkers, ndim, fn, pool=use_pool, vectorize=vec, backend=backend, parameter_names=None
    )
    sampler.random_state = np.random.RandomState(seed).get_state()
    t0 = time.perf_counter()
    initial = p0 if (backend is None or backend.iteration == 0) else backend.get_last_sample()  # resume
    show = progress and _has_tqdm()
    try:
        state = _run_steps(sampler, initial, max(0, steps - sampler.iteration), show)
        _flush(backend)
        tau = sampler.get_autocorr_time(quiet=True, tol=0)
        while until_converged and sampler.iteration < 50 * np.max(tau) and sampler.iteration < max_steps:
            more = int(min(max_steps - sampler.iteration, max(1000, 50 * np.max(tau) - sampler.iteration + 500)))
            if progress:
                _log.info(
                    f"  chain {sampler.iteration} steps, N/tau = {sampler.iteration / np.max(tau):.1f}; "
                    f"extending by {more}"
                )
            state = _run_steps(sampler, state, more, show)
            _flush(backend)
            tau = sampler.get_autocorr_time(quiet=True, tol=0)
    finally:
        _flush(backend)
        if use_pool is not None:
            use_pool.close()
    n = sampler.iteration
    converged = bool(n > 50 * np.max(tau))
    if not converged:
        warnings.warn(
            f"chain of {n} steps is shorter than 50 autocorrelation times (max tau = {np.max(tau):.1f}, "
            f"N/tau = {n / np.max(tau):.1f}); extend it (until_converged / more steps) before trusting "
            f"the intervals",
            RuntimeWarning,
            stacklevel=2,
        )
    burn = int(min(n // 2, math.ceil(2 * np.max(tau))))
    thin = max(1, int(np.min(tau) / 2))
    flat = fn.to_x(sampler.get_chain(discard=burn, thin=thin, flat=True))
    if flat.shape[0] > thin_target * 5:
        flat = flat[rng.choice(flat.shape[0], thin_target * 5, replace=False)]
    return SamplingResult(
        names=names,
        samples=flat,
        tau=np.asarray(tau),
        n_steps=n,
        n_walkers=walkers,
        burn=burn,
        thin=thin,
        acceptance=float(np.mean(sampler.acceptance_fraction)),
        converged=converged,
        chain_file=str(chain_file) if chain_file else None,
        wall_time_s=time.perf_counter() - t0,
        log_parameters=[names[k] for k in log_idx],
    )


def _flush(backend):
    if isinstance(backend, BufferedHDFBackend):
        backend.flush()


def _has_tqdm():
    try:
        import tqdm  # noqa: F401

        return True
    except ImportError:
        return False


def credibility_table(problem: CalibrationProblem, samp: SamplingResult, reference: dict | None = None) -> pd.DataFrame:
    """Posterior percentile and 68 / 95 % HDI membership of each reference value (default: the paper's).

    HDIs of log-uniform parameters are taken in ``ln x``. ``statement`` words the comparison for
    what the data can say (:func:`identifiability_table`): against a bound where the data give
    only a bound, against the prior where they give nothing.
    """
    import pandas as pd

    ident = identifiability_table(problem, samp).set_index("parameter")
    rows = []
    for k, n in enumerate(samp.names):
        spec = problem.parameters[n]
        ref = (reference or {}).get(n, spec.reference)
        if ref is None:
            continue
        x = samp.samples[:, k]
        log = spec.prior == "log-uniform" or n in set(samp.log_parameters or ())
        lo68, hi68 = hdi_in(x, 0.68, log=log)
        lo95, hi95 = hdi_in(x, 0.95, log=log)
        v = ident.loc[n]
        if v["verdict"] == "not constrained":
            statement = f"the data do not constrain {n}: no test of the reference value {ref:g} is possible"
        elif v["verdict"] == "bounded above":
            statement = (
                f"{n} < {v['upper_95']:.4g} at 95 %: the reference value {ref:g} is "
                + ("within" if ref <= v["upper_95"] else "above")
                + " that bound"
            )
        elif v["verdict"] == "bounded below":
            statement = (
                f"{n} > {v['lower_95']:.4g} at 95 %: the reference value {ref:g} is "
                + ("within" if ref >= v["lower_95"] else "below")
                + " that bound"
            )
        else:
            where = (
                "inside the 68 % HDI"
                if lo68 <= ref <= hi68
                else "inside the 95 % but outside the 68 % HDI"
                if lo95 <= ref <= hi95
                else "outside the 95 % HDI"
            )
            statement = f"the reference value {ref:g} lies {where} (posterior percentile {np.mean(x < ref) * 100:.0f})"
        rows.append(
            {
                "parameter": n,
                "reference": ref,
                "reference_source": spec.reference_source,
                "posterior_percentile": float(np.mean(x < ref) * 100),
                "in_hdi68": bool(lo68 <= ref <= hi68),
                "in_hdi95": bool(lo95 <= ref <= hi95),
                "hdi95_low": lo95,
                "hdi95_high": hi95,
                "verdict": v["verdict"],
                "statement": statement,
            }
        )
    return pd.DataFrame(rows)


def posterior_predictive_table(
    problem: CalibrationProblem, samp: SamplingResult, n_draws: int = 400, seed: int = 0
) -> pd.DataFrame:
    """Each data point's percentile in its posterior predictive distribution, and 68 / 95 % coverage."""
    import pandas as pd

    rng = np.random.default_rng(seed)
    idx = rng.choice(samp.samples.shape[0], min(n_draws, samp.samples.shape[0]), replace=False)
    theta = samp.samples[idx]
    vals = problem.values(theta)
    frames = []
    for t in problem.terms:
        model = np.atleast_2d(problem.terms_model(t, vals))  # (draws, points)
        sig = np.asarray(vals[t.discrepancy])[:, None]
        if t.linear:  # paired differences: linear residuals, back in tau* units
            s = np.sqrt(t.abs_u**2 + (sig * model) ** 2)
            pred = (model + s * rng.standard_normal(model.shape)) * t.scale
            ly, back, observed = t.y * t.scale, (lambda v: v), t.y * t.scale
        else:
            s = np.sqrt(t.rel_u**2 + sig**2)
            pred = np.log(model) + s * rng.standard_normal(model.shape)
            ly, back, observed = np.log(t.y), np.exp, t.y
        pct = np.mean(pred < ly, axis=0) * 100
        q = np.percentile(pred, [2.5, 16, 50, 84, 97.5], axis=0)
        frames.append(
            pd.DataFrame(
                {
                    "dataset": t.dataset_id,
                    "row": t.row_index,
                    "quantity": t.quantity,
                    "nu": t.nu,
                    "shear_rate_star": t.rate,
                    "observed": observed,
                    "ppc_percentile": pct,
                    "pred_median": back(q[2]),
                    "pred_lo68": back(q[1]),
                    "pred_hi68": back(q[3]),
                    "pred_lo95": back(q[0]),
                    "pred_hi95": back(q[4]),
                    "in68": (ly >= q[1]) & (ly <= q[3]),
                    "in95": (ly >= q[0]) & (ly <= q[4]),
                }
            )
        )
    return pd.concat(frames, ignore_index=True)


def chain_in_parameters(chain: np.ndarray, names: list[str], log_parameters: Iterable[str] = ()) -> np.ndarray:
    """The stored chain with the log-sampled parameters mapped back to the parameters themselves."""
    chain = np.array(chain, dtype=float, copy=True)
    for k, n in enumerate(names):
        if n in set(log_parameters or ()):
            chain[..., k] = np.exp(chain[..., k])
    return chain


def to_arviz(
    chain_file: str | Path, names: list[str], burn: int = 0, log_parameters: Iterable[str] = ()
) -> az.InferenceData:
    """ArviZ InferenceData from an emcee HDF5 chain (R-hat, ESS); needs the ``arviz`` extra (major version 0)."""
    try:
        import arviz as az
    except ImportError:
        raise ImportError("ArviZ diagnostics need: pip install 'granmix[arviz]'") from None
    backend = emcee.backends.HDFBackend(str(chain_file), read_only=True)
    chain = chain_in_parameters(backend.get_chain(discard=burn), names, log_parameters)  # (steps, walkers, ndim)
    return az.from_dict(posterior={n: chain[:, :, k].T for k, n in enumerate(names)})


def arviz_diagnostics(
    chain_file: str | Path, names: list[str], burn: int = 0, log_parameters: Iterable[str] = ()
) -> dict | None:
    """R-hat and bulk ESS per parameter via ArviZ, or ``None`` when ArviZ is not installed."""
    try:
        import arviz as az
    except ImportError:
        return None
    idata = to_arviz(chain_file, names, burn=burn, log_parameters=log_parameters)
    rhat = az.rhat(idata)
    ess = az.ess(idata, method="bulk")
    return {
        "rhat": {n: float(rhat[n]) for n in names},
        "ess_bulk": {n: float(ess[n]) for n in names},
        "note": "walkers of an affine-invariant ensemble are not independent chains: R-hat is indicative only",
    }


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

    The thinned samples form one chain (the walkers of an affine-invariant ensemble are not
    independent chains). ``az.loo(idata, var_name=DATASET)`` then gives PSIS-LOO for that
    dataset's points; comparing two calibrations (say ``nu_c`` fixed against free) needs the same
    points in both.
    """
    try:
        import arviz as az
    except ImportError:
        raise ImportError("InferenceData needs ArviZ: pip install 'granmix[arviz]'") from None
    theta = samp.samples
    ll = pointwise_log_likelihood(problem, theta)
    lp = np.asarray(problem.log_probability(theta), dtype=float)
    observed = {}
    for t in problem.terms:
        observed[t.dataset_id] = t.y * (t.scale if t.linear else 1.0)
    return az.from_dict(
        posterior={n: theta[None, :, k] for k, n in enumerate(samp.names)},
        log_likelihood={k: v[None] for k, v in ll.items()},
        sample_stats={"lp": lp[None]},
        observed_data=observed,
        attrs={"granmix_problem": problem.name, "log_parameters": ",".join(samp.log_parameters or [])},
    )


def prior_sensitivity(
    problem: CalibrationProblem,
    base: SamplingResult,
    start: dict,
    stderr: dict,
    *,
    factor: float = 10.0,
    **sample_kw,
) -> pd.DataFrame:
    """How far each physical parameter's headline moves when its prior is widened.

    For each varying parameter not named ``sigma*`` (the discrepancy scales), the prior range is
    widened: a log-uniform prior to ``[min / factor, max * factor]``, a uniform one by ``factor - 1``
    times its width on each side (not below 0 if it started at 0 or above); a normal prior's sd is
    multiplied by ``factor``. The posterior is sampled again with ``sample_kw``. Returns one row
    per parameter: the base and widened median and 95 % HDI, and the shift of the median in units
    of the base posterior sd. A parameter the data identify barely moves; one the prior holds moves.
    """
    import copy

    import pandas as pd

    rows = []
    base_frame = base.summary_frame().set_index("parameter")
    for n in base.names:
        if n.startswith("sigma"):
            continue
        spec = problem.parameters[n]
        wide = copy.deepcopy(problem)
        ws = wide.parameters[n]
        if spec.prior == "log-uniform":
            ws.min, ws.max = spec.min / factor, spec.max * factor
            what = f"log-uniform [{ws.min:g}, {ws.max:g}]"
        elif spec.prior == "normal":
            ws.prior_sd = spec.prior_sd * factor
            what = f"normal sd {ws.prior_sd:g}"
        else:
            width = spec.max - spec.min
            lo = spec.min - (factor - 1) * width
            ws.min = max(lo, 0.0) if spec.min >= 0 else lo
            ws.max = spec.max + (factor - 1) * width
            what = f"uniform [{ws.min:g}, {ws.max:g}]"
        samp = sample_posterior(wide, start, stderr, **sample_kw)
        k = samp.names.index(n)
        x = samp.samples[:, k]
        log = spec.prior == "log-uniform"
        lo95, hi95 = hdi_in(x, 0.95, log=log)
        b = base_frame.loc[n]
        rows.append(
            {
                "parameter": n,
                "widened_prior": what,
                "median": float(b["median"]),
                "hdi95": f"[{b['hdi95_low']:.4g}, {b['hdi95_high']:.4g}]",
                "median_widened": float(np.median(x)),
                "hdi95_widened": f"[{lo95:.4g}, {hi95:.4g}]",
                "shift_in_sd": float((np.median(x) - b["median"]) / b["sd"]) if b["sd"] > 0 else float("nan"),
            }
        )
    return pd.DataFrame(rows)
