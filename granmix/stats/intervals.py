"""Intervals of a posterior: highest-density intervals of samples and of a density on a grid."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["hdi", "hdi_in", "hdi_from_grid", "quantile_from_grid"]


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


def hdi_from_grid(grid: np.ndarray, density: np.ndarray, mass: float = 0.95) -> tuple[float, float]:
    """Highest-density interval holding ``mass`` of a density tabulated on an even ``grid``."""
    p = density / density.sum()
    order = np.argsort(p)[::-1]
    keep = np.zeros(p.size, dtype=bool)
    keep[order[: int(np.searchsorted(np.cumsum(p[order]), mass)) + 1]] = True
    return float(grid[keep].min()), float(grid[keep].max())


def quantile_from_grid(grid: np.ndarray, density: np.ndarray, q: float) -> float:
    """The ``q`` quantile of a density tabulated on ``grid`` (its cumulative sum, interpolated)."""
    c = np.cumsum(density)
    return float(np.interp(q, c / c[-1], grid))
