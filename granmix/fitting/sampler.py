"""Posterior sampling with emcee: the chain, its HDF5 backend, the pool, Ctrl-C between steps.

The chain starts in a small ball around the least-squares optimum (lmfit issue #601: MCMC after a
fit, not instead of one). After every run the integrated autocorrelation time ``tau`` of each
parameter, the acceptance fraction and ``N / tau`` are reported; a chain shorter than ``50 tau`` gives
a warning, not an error (emcee issues #374, #195). With ``until_converged`` the chain is extended
until ``N > 50 max(tau)`` or ``max_steps``. Burn-in is ``2 max(tau)`` and thinning
``max(1, tau_min / 2)``. Chains are stored in emcee's HDF5 backend so a run resumes.
Parameters that no dataset links are moved apart (:class:`BlockStretchMove`), each block at the
pace of its own dimension.
"""

from __future__ import annotations

import logging
import math
import sys
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import emcee
import numpy as np

from granmix._errors import GranmixError

from .problem import CalibrationProblem

if TYPE_CHECKING:
    from pathlib import Path

    import pandas as pd
from granmix.stats.intervals import hdi_in

__all__ = ["SamplingResult", "sample_posterior", "prior_sensitivity", "BlockStretchMove"]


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
    #: relative change of each tau between the chain's first half and the whole chain
    tau_change: np.ndarray | None = None
    #: the same for the largest tau: the convergence rule's number
    max_tau_change: float | None = None
    #: the independent blocks, each sampled as an ensemble of its own (None: one joint ensemble)
    blocks: list | None = None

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
                }
            )
        return pd.DataFrame(rows)

    def diagnostics(self) -> dict:
        """Plain data for ``summary.json``: ``tau``, ``N / tau``, acceptance, convergence and its rule."""
        return {
            "tau": dict(zip(self.names, map(float, self.tau))),
            "acceptance_fraction": self.acceptance,
            "n_steps": self.n_steps,
            "n_walkers": self.n_walkers,
            "burn": self.burn,
            "thin": self.thin,
            "N_over_tau": dict(zip(self.names, map(float, self.n_steps / self.tau))),
            "converged_N_gt_50_tau": self.converged,
            "tau_change_last_doubling": (
                dict(zip(self.names, map(float, self.tau_change))) if self.tau_change is not None else None
            ),
            "max_tau_change_last_doubling": self.max_tau_change,
            "convergence_rule": f"N > 50 max(tau), and max(tau) within {100 * TAU_STABLE:.0f} % of its value at N / 2",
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

    def __init__(self, problem, log_idx, groups=None):
        self.problem = problem
        self.log_idx = list(log_idx)
        self.groups = groups  #: with blocks: also each block's part, as emcee blobs (:class:`BlockStretchMove`)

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


class BlockStretchMove(emcee.moves.Move):
    """The stretch move (Goodman & Weare 2010) made in each independent block of parameters apart.

    When no dataset links two blocks (:meth:`CalibrationProblem.independent_blocks`), the
    posterior is the product of one factor per block. Each half-step proposes a stretch in every
    block at once, each with its own ``z`` and its own partner from the other half of the ensemble,
    evaluates all of them in one vectorised call, and accepts or rejects each block on its own
    factor (``ln p_b``, the blobs of :class:`_LogProb`), with the factor ``z^(d_b - 1)`` of its
    own dimension. Each block's update is the stretch move on that block's factor, so the product
    leaves the whole posterior invariant. The stretch move's autocorrelation time grows with the
    dimension it moves in: a block of two parameters mixes in tens of steps where twelve together
    need hundreds, for the cost of one joint step.

    ``accepted`` counts, per walker and step, the fraction of blocks that moved (emcee's
    acceptance fraction is then the mean over blocks).
    """

    def __init__(self, groups: list, a: float = 2.0) -> None:
        self.groups = [np.asarray(g, dtype=int) for g in groups]
        self.a = float(a)
        ndim = int(sum(g.size for g in self.groups))
        self._block_of = np.empty(ndim, dtype=int)  # each column's block
        for b, g in enumerate(self.groups):
            self._block_of[g] = b
        self._dims = np.array([g.size for g in self.groups], dtype=float)

    def propose(self, model: Any, state: emcee.State) -> tuple[emcee.State, np.ndarray]:
        """One step of every walker: two half-ensembles, each block accepted on its own factor."""
        nwalkers, ndim = state.coords.shape
        nb, cols, block_of = len(self.groups), np.arange(ndim), self._block_of
        coords = np.array(state.coords, dtype=float, copy=True)
        parts = np.array(state.blobs, dtype=float, copy=True).reshape(nwalkers, nb)
        moved = np.zeros(nwalkers)
        halves = np.arange(nwalkers) % 2
        model.random.shuffle(halves)
        for half in (0, 1):
            mine, other = np.flatnonzero(halves == half), np.flatnonzero(halves != half)
            s = coords[mine]
            # per walker and block: a stretch z and a partner from the other half
            z = ((self.a - 1.0) * model.random.rand(mine.size, nb) + 1.0) ** 2 / self.a
            partner = coords[other[model.random.randint(other.size, size=(mine.size, nb))][:, block_of], cols]
            q = partner - (partner - s) * z[:, block_of]
            factors = (self._dims - 1.0) * np.log(z)
            _, new_parts = model.compute_log_prob_fn(q)
            new_parts = np.asarray(new_parts, dtype=float).reshape(mine.size, nb)
            with np.errstate(invalid="ignore"):  # -inf - -inf: never accepted
                accept = factors + new_parts - parts[mine] > np.log(model.random.rand(mine.size, nb))
            coords[mine] = np.where(accept[:, block_of], q, s)
            parts[mine] = np.where(accept, new_parts, parts[mine])
            moved[mine] = accept.mean(axis=1)
        new = emcee.State(coords, log_prob=parts.sum(axis=1), blobs=parts, random_state=state.random_state)
        return new, moved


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


#: the autocorrelation time counts as settled when it changes by at most this over the last doubling of N
TAU_STABLE = 0.05


def tau_change_over_last_doubling(sampler: emcee.EnsembleSampler, tau: np.ndarray) -> np.ndarray:
    """``|tau(N) - tau(N / 2)| / tau(N)`` per parameter: emcee's documentation advises watching the
    estimate settle as the chain grows, not only ``N > 50 tau``.
    """
    chain = sampler.get_chain()
    half = chain[: chain.shape[0] // 2]
    if half.shape[0] < 20:
        return np.full(np.shape(tau), np.inf)
    tau_half = emcee.autocorr.integrated_time(half, quiet=True, tol=0)
    return np.abs(np.asarray(tau) - tau_half) / np.asarray(tau)


def max_tau_change(sampler: emcee.EnsembleSampler, tau: np.ndarray) -> float:
    """``|max tau(N) - max tau(N / 2)| / max tau(N)``: whether the longest autocorrelation has settled.

    The convergence rule of :func:`sample_posterior` uses it, not the per-parameter changes: each
    parameter's estimate carries a noise of several per cent at ``N / tau`` of order 100 with 32
    walkers, so requiring every one of a dozen to move by under 5 % would extend a settled chain
    to its step limit.
    """
    chain = sampler.get_chain()
    half = chain[: chain.shape[0] // 2]
    if half.shape[0] < 20:
        return float("inf")
    tau_half = emcee.autocorr.integrated_time(half, quiet=True, tol=0)
    return float(abs(np.max(tau) - np.max(tau_half)) / np.max(tau))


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
    blocks: str = "auto",
) -> SamplingResult:
    """Sample the posterior of ``problem`` with emcee's ensemble sampler, starting near ``start``.

    Parameters
    ----------
    problem : CalibrationProblem
        The likelihood and the priors (log-uniform parameters are sampled in ``ln x``).
    start, stderr : dict
        Least-squares values and standard errors: the walkers start in a small ball around them.
    walkers, steps : int
        Ensemble size (at least twice the varying parameters) and the first run's length.
    until_converged : bool
        Extend the chain until ``N > 50 max(tau)`` and ``max(tau)`` has settled (within
        :data:`TAU_STABLE` of its value at ``N / 2``), or ``max_steps``.
    seed : int
        Seeds both the start ball and emcee's moves: a run is reproducible.
    chain_file : path, optional
        emcee HDF5 chain (:class:`BufferedHDFBackend`); an existing one of the same shape resumes.
    pool : str, optional
        ``"processes"`` or ``"mpi"`` for parallel likelihoods (default: vectorised in one process).
    progress : bool
        A progress bar on a terminal, and log lines when the chain is extended.
    thin_target : int
        At most ``5 thin_target`` samples are kept after burn-in (``2 tau``) and thinning (``tau / 2``).
    blocks : {"auto", "independent", "joint"}
        ``"independent"``: when no dataset links two groups of parameters
        (:meth:`CalibrationProblem.independent_blocks`), each group is moved apart
        (:class:`BlockStretchMove`) and mixes as fast as its own dimension allows; the chain file
        and the result are the same shape as a joint run's, with each block's log-probability as
        emcee blobs. ``"joint"``: the stretch move in all parameters at once (the only choice with
        a ``pool``). ``"auto"``: independent without a pool, else joint; a resumed chain goes on
        the way it was sampled.

    Returns
    -------
    SamplingResult
        Samples, ``tau``, acceptance, whether the chain converged, and the chain file.
    """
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
    if chain_file:
        from pathlib import Path

        fresh = not Path(chain_file).exists()
        backend = BufferedHDFBackend(str(chain_file))
        if fresh or backend.iteration == 0 or backend.shape != (walkers, ndim):
            backend.reset(walkers, ndim)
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
    use_pool = _pool(pool)
    vec = vectorize and use_pool is None
    groups = None
    if blocks == "independent" and len(problem.independent_blocks()) > 1:
        groups = [[names.index(n) for n in b] for b in problem.independent_blocks()]
        fn = _LogProb(problem, log_idx, groups)
    if resuming and bool(groups) != stored_blocks:
        raise GranmixError(
            f"{chain_file}: its chain was sampled with blocks = {'independent' if stored_blocks else 'joint'}; "
            f"it cannot be continued with blocks = {blocks}"
        )
    moves = BlockStretchMove(groups) if groups else None
    sampler = emcee.EnsembleSampler(
        walkers, ndim, fn, pool=use_pool, vectorize=vec, backend=backend, parameter_names=None, moves=moves
    )
    sampler.random_state = np.random.RandomState(seed).get_state()
    t0 = time.perf_counter()
    initial = p0 if (backend is None or backend.iteration == 0) else backend.get_last_sample()  # resume
    show = progress and _has_tqdm() and sys.stderr.isatty()  # a bar only on a terminal, never in a log
    try:
        state = _run_steps(sampler, initial, max(0, steps - sampler.iteration), show)
        _flush(backend)
        tau = sampler.get_autocorr_time(quiet=True, tol=0)
        change = max_tau_change(sampler, tau)
        while (
            until_converged
            and (sampler.iteration < 50 * np.max(tau) or change > TAU_STABLE)
            and sampler.iteration < max_steps
        ):
            # at least 50 tau, and long enough that the estimate of tau can be seen to settle
            more = int(min(max_steps - sampler.iteration, max(1000, 50 * np.max(tau) - sampler.iteration + 500)))
            if progress:
                _log.info(
                    f"  chain {sampler.iteration} steps, N/tau = {sampler.iteration / np.max(tau):.1f}; "
                    f"extending by {more}"
                )
            state = _run_steps(sampler, state, more, show)
            _flush(backend)
            tau = sampler.get_autocorr_time(quiet=True, tol=0)
            change = max_tau_change(sampler, tau)
    finally:
        _flush(backend)
        if use_pool is not None:
            use_pool.close()
    n = sampler.iteration
    long_enough = bool(n > 50 * np.max(tau))
    stable = bool(change <= TAU_STABLE)
    per_parameter = tau_change_over_last_doubling(sampler, tau)
    converged = long_enough and stable
    if not long_enough:
        warnings.warn(
            f"chain of {n} steps is shorter than 50 autocorrelation times (max tau = {np.max(tau):.1f}, "
            f"N/tau = {n / np.max(tau):.1f}); extend it (until_converged / more steps) before trusting "
            f"the intervals",
            RuntimeWarning,
            stacklevel=2,
        )
    elif not stable:
        warnings.warn(
            f"the longest autocorrelation time is still changing: it moved by {100 * change:.0f} % over the last "
            f"doubling of the chain (at most {100 * TAU_STABLE:.0f} % is taken as settled); extend the chain",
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
        tau_change=np.asarray(per_parameter),
        max_tau_change=float(change),
        chain_file=str(chain_file) if chain_file else None,
        wall_time_s=time.perf_counter() - t0,
        log_parameters=[names[k] for k in log_idx],
        blocks=[[names[k] for k in g] for g in groups] if groups else None,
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
