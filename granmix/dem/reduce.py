"""Reduce a LAMMPS time series to means with standard errors from block averages.

The series rows are already short-time averages (``fix ave/time``).  For each
quantity the integrated autocorrelation time ``tau = 1 + 2 sum_t rho(t)`` (in rows) is
emcee's estimate (``emcee.autocorr.integrated_time``, Sokal's automatic window with
``c = 5``): one convention in the whole project, the chains' and the DEM's. The standard
error of the mean is ``sqrt(var tau / n)``, checked by batch means over blocks of at least
``5 tau`` rows (block means that far apart are nearly independent); the larger of the two is
reported where there are 8 such blocks or more. Fewer than 8 is flagged in ``warnings``: the
error bar is then unreliable. (Until 2026-12-18 the error was the scatter of blocks of one
autocorrelation time, which underestimates it by about a quarter for these series: the
``sem_method`` of each result says which.)
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    from pathlib import Path
from granmix._errors import GranmixError

__all__ = [
    "read_series",
    "integrated_autocorrelation_time",
    "block_statistics",
    "reduce_series",
    "stationarity",
    "channel_split",
]


def read_series(path: str | Path) -> tuple[list[str], np.ndarray]:
    """Read a ``fix ave/time`` file: returns ``(columns, array)``; ``ValueError`` naming the line if malformed."""
    header = None
    rows = []
    with open(path) as fh:
        for lineno, line in enumerate(fh, start=1):
            s = line.strip()
            if not s:
                continue
            if s.startswith("#"):
                header = s.lstrip("# ").split()
                continue
            parts = s.split()
            try:
                vals = [float(v) for v in parts]
            except ValueError:
                raise GranmixError(f"{path}:{lineno}: not a number in {s!r}") from None
            if header is not None and len(vals) != len(header):
                raise GranmixError(f"{path}:{lineno}: {len(vals)} values, header has {len(header)}")
            rows.append(vals)
    if header is None or not rows:
        raise GranmixError(f"{path}: no header or no data rows (the run did not reach the measurement)")
    arr = np.array(rows)
    if not np.all(np.isfinite(arr)):
        bad = int(np.argmax(~np.all(np.isfinite(arr), axis=1)))
        raise GranmixError(f"{path}: non-finite value in data row {bad + 1} (the run diverged)")
    return header, arr


#: how the standard errors of a result were computed (recorded with every result)
SEM_METHOD = (
    "sqrt(var tau / n), tau = 1 + 2 sum rho (emcee.autocorr.integrated_time, c = 5), checked by batch means over "
    "blocks >= 5 tau (the larger is reported)"
)
#: the method of results reduced before 2026-12-18 (they do not record one)
OLD_SEM_METHOD = "scatter of block means, blocks of one autocorrelation time (granmix before 2026-12-18)"


def integrated_autocorrelation_time(x: ArrayLike, c: float = 5.0) -> float:
    """Integrated autocorrelation time ``tau = 1 + 2 sum_t rho(t)`` of ``x`` in samples (>= 1): emcee's
    estimator with Sokal's window (``emcee.autocorr.integrated_time``, ``c``, no length check).
    """
    import emcee

    x = np.asarray(x, dtype=float)
    if x.size < 4 or np.ptp(x) == 0:
        return 1.0
    return max(1.0, float(emcee.autocorr.integrated_time(x, c=c, tol=0, quiet=True)[0]))


#: batch-means blocks are at least this many autocorrelation times long
BLOCK_TAUS = 5.0


def block_statistics(x: ArrayLike, tau_int: float) -> tuple[float, float, int, int]:
    """Mean, standard error, block length and number of blocks of series ``x`` with autocorrelation
    time ``tau_int`` (the module docstring's rule: ``sqrt(var tau / n)``, or the batch means over
    blocks of at least :data:`BLOCK_TAUS` ``tau`` where there are 8 or more and they give more).
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    if n < 2:
        return float(x.mean()), float("nan"), 1, n
    se = math.sqrt(float(np.var(x, ddof=1)) * tau_int / n)
    blen = max(1, int(math.ceil(BLOCK_TAUS * tau_int)))
    nb = n // blen
    if nb >= 8:
        means = x[: nb * blen].reshape(nb, blen).mean(axis=1)
        se = max(se, float(means.std(ddof=1) / math.sqrt(nb)))
    return float(x.mean()), se, blen, nb


def reduce_series(columns: list[str], arr: np.ndarray, rows_per_strain: float) -> dict:
    """Reduce the measurement series to the quantities of a simulated dataset row.

    Returns a dict with ``tau_star``, ``p_star``, ``stress_ratio``, ``T_star``
    (``T / (d^2 k_n / m)`` in lj units, i.e. ``T`` with ``d = rho_p = k_n = 1``)
    and for each ``<q>_sem``, ``<q>_tau_int_strain``, ``<q>_n_blocks``, plus
    ``warnings``.
    """
    col = {c: i for i, c in enumerate(columns)}
    pxy = arr[:, col["c_ptens[4]"]]
    pxx, pyy, pzz = (arr[:, col[f"c_ptens[{k}]"]] for k in (1, 2, 3))
    series = {
        "tau_star": -pxy,
        "p_star": (pxx + pyy + pzz) / 3.0,
        # protocol version 2 writes T as the variance about the mean peculiar velocity (v_Tvar)
        "T_star": arr[:, col["v_Tvar"]] if "v_Tvar" in col else arr[:, col["c_Tgran"]],
    }
    series["stress_ratio"] = series["tau_star"] / series["p_star"]
    out = {
        "n_rows": int(arr.shape[0]),
        "warnings": [],
        "sem_method": SEM_METHOD,
        "T_definition": (
            "variance of v - u(y) about its mean (drift removed)"
            if "v_Tvar" in col
            else "mean of |v - u(y)|^2 / 3 (drift of the whole box, if any, included)"
        ),
    }
    if "v_udrift" in col:
        out["drift_speed_mean"] = float(np.mean(arr[:, col["v_udrift"]]))
    out.update(channel_split(col, arr))
    for name, x in series.items():
        tau = integrated_autocorrelation_time(x)
        mean, sem, blen, nb = block_statistics(x, tau)
        out[name] = mean
        out[f"{name}_sem"] = sem
        out[f"{name}_tau_int_strain"] = tau / rows_per_strain
        out[f"{name}_n_blocks"] = nb
        if nb < 8:
            out["warnings"].append(f"{name}: only {nb} blocks longer than 5 tau; its error bar is unreliable")
        drift = stationarity(x, tau)
        if drift is not None:
            out["warnings"].append(f"{name} non-stationary: {drift}")
    return out


def channel_split(col: dict, arr: np.ndarray) -> dict:
    """Protocol version 6: ``tau*`` and ``p*`` by channel, each with its block standard error.

    ``kinetic`` (velocities relative to the imposed flow), ``contacts`` and, with a liquid,
    ``lubrication`` (all pair forces less the contacts). The channels add up to the total row by
    row. Empty for older versions, which did not record them.
    """
    if "c_ppair[4]" not in col:
        return {}
    pair = (-arr[:, col["c_ppair[4]"]], arr[:, col["c_ppair"]])
    channels = {"kinetic": (-arr[:, col["c_pkin[4]"]], arr[:, col["c_pkin"]])}
    if "c_pcont[4]" in col:
        cont = (-arr[:, col["c_pcont[4]"]], arr[:, col["c_pcont"]])
        channels["contacts"] = cont
        channels["lubrication"] = (pair[0] - cont[0], pair[1] - cont[1])
    else:
        channels["contacts"] = pair
    out = {}
    for channel, (tau, p) in channels.items():
        for name, x in ((f"tau_star_{channel}", tau), (f"p_star_{channel}", p)):
            mean, sem, _, _ = block_statistics(x, integrated_autocorrelation_time(x))
            out[name], out[f"{name}_sem"] = mean, sem
    return out


def stationarity(x: ArrayLike, tau_int: float) -> str | None:
    """``None`` if the two halves of ``x`` agree, else a description of the drift.

    The halves differ when their means are more than 4 combined standard errors and
    more than 10 % apart; a series jumps when its ten chunk means span more than a factor 3.
    The error bar of such a series does not describe a steady state.
    """
    x = np.asarray(x, dtype=float)
    if x.size < 8:
        return None
    # a jump: the means of ten consecutive chunks of a positive quantity span more than a factor 3
    # (seen as a sudden drift of the whole box in the temperature of protocol version 1)
    chunks = np.array([c.mean() for c in np.array_split(x, 10) if c.size])
    if np.all(chunks > 0) and chunks.max() > 3.0 * chunks.min():
        return f"jump: the means of ten consecutive chunks range from {chunks.min():.3g} to {chunks.max():.3g}"
    a, b = x[: x.size // 2], x[x.size // 2 :]
    # a drifting series has a meaningless (huge) tau_int: keep at least 10 blocks per half
    t = min(tau_int, a.size / (10.0 * BLOCK_TAUS))
    ma, sa, _, _ = block_statistics(a, t)
    mb, sb, _, _ = block_statistics(b, t)
    if not (np.isfinite(sa) and np.isfinite(sb)):
        return None
    scale = max(abs(ma), abs(mb), 1e-300)
    if abs(ma - mb) > 4.0 * math.hypot(sa, sb) and abs(ma - mb) > 0.1 * scale:
        return f"first half {ma:.4g} +- {sa:.2g}, second half {mb:.4g} +- {sb:.2g}"
    return None
