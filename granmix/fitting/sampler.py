"""Posterior sampling of a calibration: the sampling core on the problem, its HDF5 chain, the pool.

The chain is run by :func:`granmix.stats.ensemble.sample_to_ess`: independent ensembles of walkers
(four by default), started in a small ball around the least-squares optimum scaled by its standard
errors (lmfit issue #601: MCMC after a fit, not instead of one), every walker's log-probability in
one vectorised call, run until every parameter has ``target_ess`` effective samples, R-hat over the
ensembles is at most 1.01 and the kept chain is at least 20 autocorrelation times long, or
``max_steps``. Burn-in is ``5 max(tau)`` (the core's one rule) and thinning ``max(1, tau_min / 2)``.
Parameters that no dataset links are moved apart, each block at the pace of its own dimension.
Chains are stored in emcee's HDF5 backend, so a run resumes.
"""

from __future__ import annotations

import logging
import math
import sys
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

import emcee
import numpy as np

from granmix._errors import GranmixError

from .problem import CalibrationProblem

if TYPE_CHECKING:
    from pathlib import Path

    import pandas as pd
from granmix.stats.intervals import hdi_in

__all__ = ["SamplingResult", "sample_posterior", "prior_sensitivity"]


_log = logging.getLogger(__name__)


@dataclass
class SamplingResult:
    """A posterior sample and how it was obtained: ``tau``, acceptance, burn-in, thinning, convergence."""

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
    #: the independent blocks, each sampled as an ensemble of its own (None: one joint ensemble)
    blocks: list | None = None
    #: effective sample size of each parameter (kept steps x walkers / tau)
    ess: np.ndarray | None = None
    #: rank-normalised split R-hat of each parameter over the independent ensembles
    rhat: np.ndarray | None = None
    n_ensembles: int = 1
    #: why the chain stopped, in words
    stopped_because: str = ""
    #: the stopping rule the chain was held to (target ESS, R-hat, kept length)
    rule: dict | None = None

    @property
    def n_over_tau(self) -> np.ndarray:
        """Chain length over each parameter's integrated autocorrelation time."""
        return self.n_steps / self.tau

    def summary_frame(self) -> pd.DataFrame:
        """One row per parameter: mean, sd, median, 68 and 95 % HDIs (in ``ln x`` for log parameters), ``tau``."""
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
                    "ess": float(self.ess[k]) if self.ess is not None else float("nan"),
                    "r_hat": float(self.rhat[k]) if self.rhat is not None else float("nan"),
                }
            )
        return pd.DataFrame(rows)

    def diagnostics(self) -> dict:
        """Plain data for ``summary.json``: ``tau``, ESS, R-hat, acceptance, convergence and its rule."""

        def per(v):
            return dict(zip(self.names, map(float, v))) if v is not None else None

        rule = self.rule or {}
        return {
            "tau": per(self.tau),
            "ess": per(self.ess),
            "r_hat": per(self.rhat),
            "acceptance_fraction": self.acceptance,
            "n_steps": self.n_steps,
            "n_walkers": self.n_walkers,
            "n_ensembles": self.n_ensembles,
            "burn": self.burn,
            "thin": self.thin,
            "N_over_tau": per(self.n_steps / self.tau),
            "converged": self.converged,
            "stopped_because": self.stopped_because,
            "convergence_rule": (
                f"every parameter's ESS >= {rule.get('target_ess', float('nan')):.0f}, R-hat <= "
                f"{rule.get('max_rhat', float('nan'))} over {self.n_ensembles} independent ensembles, and the kept "
                f"chain >= {rule.get('min_kept_over_tau', float('nan')):.0f} max(tau); burn-in 5 max(tau)"
            ),
            "n_samples": int(self.samples.shape[0]),
            "log_parameters": list(self.log_parameters or []),
            "wall_time_s": self.wall_time_s,
            "blocks": self.blocks,
        }


class BufferedHDFBackend(emcee.backends.HDFBackend):
    """emcee's HDF5 backend, writing steps in blocks instead of opening the file at every step.

    ``HDFBackend.save_step`` opens the file once per step, which made sampling
    about 8 times slower than the chain itself here.  This subclass keeps the
    steps in memory and writes them every ``flush_every`` steps and on
    :meth:`flush`, in the same file layout, so ``HDFBackend(path)`` reads it and
    a stopped run resumes from the last flushed step.  Blobs are kept as an
    array per walker (the block sampler's parts of the log-probability).
    """

    def __init__(self, filename: str, flush_every: int = 500, **kw) -> None:
        super().__init__(filename, **kw)
        self.flush_every = int(flush_every)
        self._buf: list = []

    def save_step(self, state: emcee.State, accepted: np.ndarray) -> None:
        """Keep the step in memory; write the buffer every ``flush_every`` steps."""
        blobs = None if state.blobs is None else np.array(state.blobs)
        self._buf.append(
            (
                np.array(state.coords),
                np.array(state.log_prob),
                np.array(accepted, dtype=float),
                state.random_state,
                blobs,
            )
        )
        if len(self._buf) >= self.flush_every:
            self.flush()

    def flush(self) -> None:
        """Write the buffered steps to the file (emcee's layout), so a stopped run resumes from them."""
        if not self._buf:
            return
        with self.open("a") as f:
            g = f[self.name]
            it = int(g.attrs["iteration"])
            n = len(self._buf)
            g["chain"][it : it + n] = np.stack([b[0] for b in self._buf])
            g["log_prob"][it : it + n] = np.stack([b[1] for b in self._buf])
            g["accepted"][:] += np.sum([b[2] for b in self._buf], axis=0)
            if self._buf[0][4] is not None:  # emcee's grow() made the blobs dataset
                g["blobs"][it : it + n] = np.stack([b[4] for b in self._buf])
            last = self._buf[-1][3]
            if last is not None:
                for i, v in enumerate(last):
                    g.attrs[f"random_state_{i}"] = v
            g.attrs["iteration"] = it + n
        self._buf = []


def _ignore_sigint():
    """Pool workers leave Ctrl-C to the parent, which stops between steps (see ``granmix.stats.ensemble._advance``)."""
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

    def __init__(self, problem, log_idx, groups=None):
        self.problem = problem
        self.log_idx = list(log_idx)
        self.groups = groups  #: with blocks: also each block's part, as emcee blobs (the core's block moves)

    def to_x(self, z):
        x = np.array(z, dtype=float, copy=True)
        x[..., self.log_idx] = np.exp(x[..., self.log_idx])
        return x

    def __call__(self, z):
        z = np.asarray(z, dtype=float)
        if self.groups is None:
            return self.problem.log_probability(self.to_x(z)) + np.sum(z[..., self.log_idx], axis=-1)
        parts = self.problem.log_probability_blocks(self.to_x(z), self.groups)
        for b, g in enumerate(self.groups):  # the Jacobian of each ln x goes with its block
            logs = [k for k in g if k in self.log_idx]
            if logs:
                parts[..., b] = parts[..., b] + np.sum(z[..., logs], axis=-1)
        # one row per walker: the total, then the blocks' parts (emcee reads them as blobs)
        return np.concatenate([parts.sum(axis=-1, keepdims=True), parts], axis=-1)


def ensemble_count(walkers: int, ensembles: int | None, widest: int) -> int:
    """The independent ensembles ``walkers`` are split into; ``GranmixError`` if they cannot be.

    ``ensembles=None``: as many as the walkers allow, up to four. Each ensemble needs a whole number
    of at least ``2 widest`` walkers (``widest``: the parameters of the largest block moved at once).
    """
    if ensembles is None:
        return max([k for k in range(1, 5) if walkers % k == 0 and walkers // k >= 2 * widest] or [1])
    n = int(ensembles)
    if n < 1 or walkers % n or walkers // n < 2 * widest:
        raise GranmixError(
            f"walkers = {walkers} in {n} ensembles: each ensemble needs a whole number of at least "
            f"2 x {widest} walkers (the largest block's parameters); use a multiple of {n} from {2 * widest * n}"
        )
    return n


def check_walkers(problem: CalibrationProblem, samp: dict) -> None:
    """Refuse, before any work, walkers that the config's ensembles and blocks cannot be split into."""
    independent = samp.get("blocks", "auto") == "independent" or (
        samp.get("blocks", "auto") == "auto" and samp.get("pool") in (None, "none")
    )
    blocks = problem.independent_blocks() if independent else [problem.varying]
    ensemble_count(int(samp["walkers"]), samp.get("ensembles"), max(len(b) for b in blocks))


#: chain-file attribute holding the number of independent ensembles (a chain resumes with its own)
ENSEMBLES_ATTR = "granmix_ensembles"


def sample_posterior(
    problem: CalibrationProblem,
    start: dict,
    stderr: dict,
    *,
    walkers: int = 64,
    steps: int = 1000,
    until_converged: bool = True,
    max_steps: int = 100000,
    seed: int = 1,
    chain_file: str | Path | None = None,
    pool: str | None = None,
    vectorize: bool = True,
    progress: bool = True,
    thin_target: int = 2000,
    blocks: str = "auto",
    target_ess: int = 10000,
    ensembles: int | None = None,
) -> SamplingResult:
    """Sample the posterior of ``problem`` with the sampling core, starting near ``start``.

    Parameters
    ----------
    problem : CalibrationProblem
        The likelihood and the priors (log-uniform parameters are sampled in ``ln x``).
    start, stderr : dict
        Least-squares values and standard errors: the walkers start in a small ball around them.
    walkers : int
        Walkers in all, a multiple of ``ensembles`` with at least twice the largest block's
        parameters in each ensemble.
    steps : int
        The first stretch of steps, before the stopping rule is looked at (without
        ``until_converged``: the chain's length).
    until_converged : bool
        Run on until every parameter has ``target_ess`` effective samples, R-hat over the ensembles
        is at most 1.01 and the kept chain is 20 ``tau`` long, or ``max_steps``.
    seed : int
        Seeds both the start ball and the moves: a run is reproducible.
    chain_file : path, optional
        emcee HDF5 chain (:class:`BufferedHDFBackend`); an existing one of the same shape resumes,
        with the number of ensembles it was sampled with.
    pool : str, optional
        ``"processes"`` or ``"mpi"`` for parallel likelihoods (default: vectorised in one process).
    progress : bool
        Log lines each time the rule is looked at (steps, smallest ESS, largest R-hat, an ETA).
    thin_target : int
        At most ``5 thin_target`` samples are kept after burn-in and thinning (``tau / 2``).
    blocks : {"auto", "independent", "joint"}
        ``"independent"``: when no dataset links two groups of parameters
        (:meth:`CalibrationProblem.independent_blocks`), each group is moved apart and mixes as fast
        as its own dimension allows; the chain file holds each block's log-probability as emcee
        blobs. ``"joint"``: every parameter moved at once (the only choice with a ``pool``).
        ``"auto"``: independent without a pool, else joint; a resumed chain goes on the way it was
        sampled.
    target_ess : int
        The effective sample size each parameter must reach.
    ensembles : int, optional
        The independent ensembles the walkers are split into (R-hat compares them; with one it is
        not checked). Default: as many as the walkers allow, up to four, each of at least twice the
        largest block's parameters. A config states it (``sampling.ensembles``, 4 in the shipped ones).

    Returns
    -------
    SamplingResult
        Samples, ``tau``, ESS, R-hat, acceptance, whether the rule was met, and the chain file.
    """
    from granmix.stats.ensemble import sample_to_ess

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
    for k, name in enumerate(names):
        spec, x0, se = problem.parameters[name], start[name], stderr.get(name)
        se = se if se is not None and math.isfinite(se) and se > 0 else None
        if k in log_idx:
            lo, hi = math.log(spec.min), math.log(spec.max)
            c = math.log(x0) if x0 > 0 else lo
            width = min(0.1, 0.1 * se / x0) if se and x0 > 0 else 0.01
        else:
            lo, hi, c = spec.min, spec.max, x0
            width = min(0.1 * se, 0.01 * (hi - lo)) if se else 0.01 * (hi - lo)
        width = min(width, 0.1 * (hi - lo))
        # a start on (or beyond) a bound, as a scale the fit put at 0, or a prior changed under it:
        # the ball moves inside, or its walkers would all be clipped to one value
        c = min(max(c, lo + 2 * width), hi - 2 * width)
        margin = 1e-6 * (hi - lo)
        p0[:, k] = np.clip(c + width * rng.standard_normal(walkers), lo + margin, hi - margin)
    if not np.all(np.isfinite(fn(p0))):
        raise GranmixError("some starting walkers have zero prior probability; check the bounds and the start values")
    backend = None
    stored_ensembles = None
    if chain_file:
        from pathlib import Path

        fresh = not Path(chain_file).exists()
        backend = BufferedHDFBackend(str(chain_file))
        if fresh or backend.iteration == 0 or backend.shape != (walkers, ndim):
            backend.reset(walkers, ndim)
        else:
            with backend.open() as f:
                stored_ensembles = int(f[backend.name].attrs.get(ENSEMBLES_ATTR, 1))
    if blocks not in ("auto", "joint", "independent"):
        raise GranmixError(f"blocks = {blocks!r}: use auto, joint or independent")
    resuming = backend is not None and backend.iteration > 0
    stored_blocks = bool(backend is not None and resuming and backend.has_blobs())
    if blocks == "auto":  # a chain continues as it was sampled: blocks leave their parts as blobs
        if resuming:
            blocks = "independent" if stored_blocks else "joint"
        else:
            blocks = "joint" if pool not in (None, "none") else "independent"
    if blocks == "independent" and pool not in (None, "none"):
        raise GranmixError(
            f"pool = {pool!r} with blocks = independent: each block is sampled vectorised in one process; "
            "use one or the other"
        )
    groups = None
    if blocks == "independent" and len(problem.independent_blocks()) > 1:
        groups = [[names.index(n) for n in b] for b in problem.independent_blocks()]
        fn = _LogProb(problem, log_idx, groups)
    if resuming and bool(groups) != stored_blocks:
        raise GranmixError(
            f"{chain_file}: its chain was sampled with blocks = {'independent' if stored_blocks else 'joint'}; "
            f"it cannot be continued with blocks = {blocks}"
        )
    widest = max(len(g) for g in groups) if groups else ndim
    n_ens = ensemble_count(walkers, stored_ensembles if stored_ensembles is not None else ensembles, widest)
    if backend is not None:
        with backend.open("a") as f:
            f[backend.name].attrs[ENSEMBLES_ATTR] = n_ens
    use_pool = _pool(pool)
    log = _log.info if progress else None
    try:
        run = sample_to_ess(
            fn,
            p0,
            n_ensembles=n_ens,
            groups=groups,
            seed=seed,
            target_ess=target_ess,
            first_steps=steps,
            max_steps=max_steps,
            stop_on_ess=until_converged,
            backend=backend,
            pool=use_pool,
            vectorize=vectorize,
            progress=log,
            label="[calibrate] posterior",
            on_chunk=lambda: _flush(backend),
        )
    finally:
        _flush(backend)
        if use_pool is not None:
            use_pool.close()
    if not run.converged:
        warnings.warn(
            f"the chain {run.reason}; extend it (more steps, max_steps) before trusting the intervals",
            RuntimeWarning,
            stacklevel=2,
        )
    tau = run.tau
    thin = max(1, int(np.min(tau) / 2))
    flat = fn.to_x(run.sampler.get_chain(discard=run.burn, thin=thin, flat=True))
    if flat.shape[0] > thin_target * 5:
        flat = flat[rng.choice(flat.shape[0], thin_target * 5, replace=False)]
    return SamplingResult(
        names=names,
        samples=flat,
        tau=np.asarray(tau),
        n_steps=run.n_steps,
        n_walkers=walkers,
        burn=run.burn,
        thin=thin,
        acceptance=run.acceptance,
        converged=bool(run.converged),
        chain_file=str(chain_file) if chain_file else None,
        wall_time_s=run.wall_time_s,
        log_parameters=[names[k] for k in log_idx],
        blocks=[[names[k] for k in g] for g in groups] if groups else None,
        ess=np.asarray(run.ess),
        rhat=np.asarray(run.rhat),
        n_ensembles=n_ens,
        stopped_because=run.reason,
        rule=run.rule,
    )


def _flush(backend):
    if isinstance(backend, BufferedHDFBackend):
        backend.flush()


def prior_sensitivity(
    problem: CalibrationProblem,
    base: SamplingResult,
    start: dict,
    stderr: dict,
    *,
    factor: float = 10.0,
    **sample_kw,
) -> pd.DataFrame:
    """How far each physical parameter's headline moves when a prior is widened or changes shape.

    Every varying parameter's prior is changed in turn, the discrepancy scales' included (they trade
    off with the physical parameters): *widened* (a log-uniform prior to ``[min / factor, max *
    factor]``, a uniform one by ``factor - 1`` widths on each side, not below 0 if it started at 0
    or above, a normal prior's sd times ``factor``) and *reshaped* (uniform and log-uniform swapped
    over the same bounds, where both are proper; a half-normal scale made log-uniform on
    ``[1e-3, max]``). The posterior is sampled again with ``sample_kw``
    (to convergence unless they say otherwise). One row per change and physical parameter: the
    base and changed median and 95 % HDI, the shift of the median in base posterior sd, and the
    Monte Carlo error of that shift (``1.25 sqrt(1 / ESS_base + 1 / ESS_changed)`` sd, with ESS the
    number of thinned samples over 2): a shift below it is noise, not prior dependence.
    """
    import copy

    import pandas as pd

    rows = []
    base_frame = base.summary_frame().set_index("parameter")
    physical = [n for n in base.names if not n.startswith("sigma")]
    changes: list[tuple[str, str, dict, str | None]] = []
    for n in base.names:
        spec = problem.parameters[n]
        if spec.prior == "log-uniform":
            changes.append((n, "widened", dict(min=spec.min / factor, max=spec.max * factor), None))
            changes.append((n, "reshaped", {}, "uniform"))
        elif spec.prior == "normal":
            changes.append((n, "widened", dict(prior_sd=float(spec.prior_sd or 1.0) * factor), None))
            if spec.min == 0 and spec.prior_mean == 0:  # a half-normal scale: against log-uniform from 1e-3
                changes.append((n, "reshaped", dict(min=1e-3), "log-uniform"))
        else:
            width = spec.max - spec.min
            lo = spec.min - (factor - 1) * width
            changes.append(
                (
                    n,
                    "widened",
                    dict(min=max(lo, 0.0) if spec.min >= 0 else lo, max=spec.max + (factor - 1) * width),
                    None,
                )
            )
            if spec.min > 0:
                changes.append((n, "reshaped", {}, "log-uniform"))
    kw = dict(sample_kw)
    kw.setdefault("until_converged", True)
    for n, kind, bounds, shape in changes:
        wide = copy.deepcopy(problem)
        ws = wide.parameters[n]
        for k, v in bounds.items():
            setattr(ws, k, v)
        if shape:
            ws.prior = shape
        what = f"{ws.prior} [{ws.min:g}, {ws.max:g}]" if ws.prior != "normal" else f"normal sd {ws.prior_sd:g}"
        samp = sample_posterior(wide, start, stderr, **kw)
        for m in physical:
            km = samp.names.index(m)
            x = samp.samples[:, km]
            log = problem.parameters[m].prior == "log-uniform"
            lo95, hi95 = hdi_in(x, 0.95, log=log)
            b = base_frame.loc[m]
            ess_b, ess_c = max(1.0, base.samples.shape[0] / 2.0), max(1.0, samp.samples.shape[0] / 2.0)
            rows.append(
                {
                    "changed_prior_of": n,
                    "change": kind,
                    "changed_prior": what,
                    "parameter": m,
                    "median": float(b["median"]),
                    "hdi95": f"[{b['hdi95_low']:.4g}, {b['hdi95_high']:.4g}]",
                    "median_changed": float(np.median(x)),
                    "hdi95_changed": f"[{lo95:.4g}, {hi95:.4g}]",
                    "shift_in_sd": float((np.median(x) - b["median"]) / b["sd"]) if b["sd"] > 0 else float("nan"),
                    "mc_error_in_sd": float(1.25 * math.sqrt(1.0 / ess_b + 1.0 / ess_c)),
                    "converged": bool(samp.converged),
                }
            )
    return pd.DataFrame(rows)
