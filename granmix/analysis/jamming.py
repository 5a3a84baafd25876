"""The jamming point of a packing from its quasi-static pressure: ``p* = a (nu - nu_J)^(2/3)``.

Above jamming the pressure of slowly sheared soft spheres follows the quasi-static law of eqs
(17) and (19), ``sigma_qs d / k_n = a0 (nu - nu_c)^(2/3)``; fitted to points at a low rate, its root
``nu_J`` is the packing's jamming point (the model's ``nu_c``) and its prefactor the model's ``a0``.
Used by the friction series (:mod:`granmix.analysis.friction`) and the saturated reference's dry
partners.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from granmix._errors import GranmixError

__all__ = ["jamming_point"]


def jamming_point(
    nu: ArrayLike, p_star: ArrayLike, p_sem: ArrayLike, *, exponent: float = 2.0 / 3.0, nu_min: float = 0.50
) -> dict:
    """``nu_J`` and ``a`` of ``p* = a (nu - nu_J)^exponent`` fitted to points above jamming.

    The eq (17)/(19) form of the quasi-static pressure (``a`` is then the model's ``a0``; the
    points should be at a rate low enough that the collisional part is small). Weighted least
    squares, profiled over ``nu_J`` on a fine grid below the smallest ``nu`` (``a`` is linear);
    the interval is where ``chi2`` rises by 1 (by the reduced chi2 if that exceeds 1, so that a
    scatter larger than the error bars widens it). Returns ``nu_J``, ``nu_J_low``, ``nu_J_high``,
    ``a``, ``chi2``, ``dof``, ``n``.
    """
    nu, y, s = (np.asarray(v, dtype=float) for v in (nu, p_star, p_sem))
    if nu.size < 2:
        raise GranmixError(f"jamming point: {nu.size} point(s) above jamming; at least 2 are needed")
    grid = np.linspace(nu_min, nu.min() - 1e-5, 4000)
    x = np.clip(nu[None, :] - grid[:, None], 0.0, None) ** exponent
    w = 1.0 / s**2
    a = np.sum(w * x * y, axis=1) / np.sum(w * x * x, axis=1)
    chi2 = np.sum(w * (y - a[:, None] * x) ** 2, axis=1)
    k = int(np.argmin(chi2))
    dof = nu.size - 2
    scale = max(1.0, chi2[k] / dof) if dof > 0 else 1.0
    inside = grid[chi2 <= chi2[k] + scale]
    return {
        "nu_J": float(grid[k]),
        "nu_J_low": float(inside.min()),
        "nu_J_high": float(inside.max()),
        "a": float(a[k]),
        "chi2": float(chi2[k]),
        "dof": dof,
        "n": int(nu.size),
        "at_grid_edge": bool(k in (0, grid.size - 1)),
    }
