"""Reduce a LAMMPS time series to means with standard errors from block averages.

The series rows are already short-time averages (``fix ave/time``).  For each
quantity we estimate the integrated autocorrelation time ``tau_int`` (in rows)
with Sokal's automatic window (window ``M`` grows until ``M >= 5 tau_int``),
then group the rows into blocks of at least ``2 tau_int`` rows (and at least
one row), and report the mean, the standard error of the block means,
``tau_int`` and the number of blocks.  Fewer than 8 blocks is flagged in
``warnings``: the error bar is then unreliable.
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


def integrated_autocorrelation_time(x: ArrayLike, c: float = 5.0) -> float:
    """Integrated autocorrelation time of the series ``x`` in samples (>= 0.5), Sokal window."""
    x = np.asarray(x, dtype=float)
    n = x.size
    if n < 4 or np.ptp(x) == 0:
        return 0.5
    y = x - x.mean()
    f = np.fft.rfft(y, n=2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n]
    acf /= acf[0]
    taus = 2.0 * np.cumsum(acf) - 1.0  # tau(M) = 1 + 2 sum_{t=1..M} rho(t)
    m = np.arange(n) < c * taus
    window = int(np.argmin(m)) if not m.all() else n - 1
    return max(0.5, float(taus[window]) / 2.0)


def block_statistics(x: ArrayLike, tau_int: float) -> tuple[float, float, int, int]:
    """Mean, standard error, block length and number of blocks for series ``x``."""
    x = np.asarray(x, dtype=float)
    blen = max(1, int(math.ceil(2.0 * tau_int)))
    nb = x.size // blen
    if nb < 2:
        return float(x.mean()), float("nan"), blen, nb
    means = x[: nb * blen].reshape(nb, blen).mean(axis=1)
    return float(x.mean()), float(means.std(ddof=1) / math.sqrt(nb)), blen, nb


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
            out["warnings"].append(f"{name}: only {nb} blocks longer than 2 tau_int; its error bar is unreliable")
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
    t = min(tau_int, a.size / 20.0)
    ma, sa, _, _ = block_statistics(a, t)
    mb, sb, _, _ = block_statistics(b, t)
    if not (np.isfinite(sa) and np.isfinite(sb)):
        return None
    scale = max(abs(ma), abs(mb), 1e-300)
    if abs(ma - mb) > 4.0 * math.hypot(sa, sb) and abs(ma - mb) > 0.1 * scale:
        return f"first half {ma:.4g} +- {sa:.2g}, second half {mb:.4g} +- {sb:.2g}"
    return None
