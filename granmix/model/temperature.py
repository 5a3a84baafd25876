"""Granular temperature from the collisional energy balance, eq (27).

Eq (16), ``tau_col gammadot = Gamma_col + Lambda``, with eqs (21), (22) and
(26) gives eq (27).  With ``x = T^1/2`` and after division by ``x``::

    R(x) = F_3(nu, x) x^3 / L + c x - F_2(nu, x) gammadot^3 = 0,   c = 54 nu eta0 gammadot / d^2

Every term increases strictly with ``x`` and ``R(0+) < 0``: one positive root
for every ``nu`` and ``gammadot > 0`` (model-notes.md).

Reduction to a cubic
--------------------
Table 3 gives ``B_2 / A_2 = B_3 / A_3 = (5 sqrt(pi) / 24) sqrt(E_p / rho_p)``,
so ``g_2 / f_2 = g_3 / f_3 = r`` and eq (23) reads ``F_j = g_j / (x + r)`` for
``j = 2, 3`` at every ``nu`` (``r = 0`` above ``nu_c``).  Multiplying ``R`` by
``x + r > 0``::

    (g_3 / L) x^3 + c x^2 + c r x - g_2 gammadot^3 = 0,

a cubic with one sign change (one positive root, Descartes), which above
``nu_c`` is the cubic of model-notes.md.  Scaled by the dry root
``x_d = (g_2 L gammadot^3 / g_3)^(1/3)``, ``s = x / x_d`` solves
``p(s) = s^3 + alpha s^2 + beta s - 1 = 0`` with ``alpha, beta >= 0``.

Method
------
``p`` is increasing and convex for ``s > 0``; the root lies in
``[s0 / 3, s0]`` with ``s0 = min(1, alpha^-1/2, 1 / beta)`` (each term alone
equal to 1 bounds it from above; each at most 1/3 from below).  Newton's
method started at ``s0`` decreases monotonically to the root (convexity), with
quadratic convergence; the relative condition number of the root is below 1.
All points are iterated together as arrays; no Python loop per point.  The
result agrees with a per-point ``brentq`` on the unreduced ``R(x)`` to about
1e-14 (tests/model/test_temperature.py).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from numpy.typing import ArrayLike

if TYPE_CHECKING:  # annotations only
    from granmix.model.material import Material

import numpy as np

from .kinetic_theory import CollisionalCoefficients

__all__ = ["solve_sqrt_temperature", "granular_temperature", "cubic_coefficients"]

_MAX_ITER = 100


def cubic_coefficients(coef: CollisionalCoefficients, material: Material, shear_rate: ArrayLike) -> tuple:
    """Return ``x_d, alpha, beta`` of the scaled cubic (module docstring), broadcast."""
    rate = np.asarray(shear_rate, dtype=float)
    x_d = np.cbrt(coef.g2 * coef.L / coef.g3) * rate
    c = 54.0 * coef.nu * material.eta0 * rate / material.d**2
    alpha = c * coef.L / (coef.g3 * x_d)
    beta = alpha * coef.contact_speed / x_d
    return x_d, alpha, beta


def _solve_scaled_cubic(alpha, beta):
    """Positive root of ``s^3 + alpha s^2 + beta s - 1`` (arrays, ``alpha, beta >= 0``)."""
    with np.errstate(divide="ignore"):
        s = np.minimum(1.0, np.minimum(1.0 / np.sqrt(alpha), 1.0 / beta))
    s = s.ravel().copy()
    a = alpha.ravel()
    b = beta.ravel()
    active = np.flatnonzero((a > 0.0) | (b > 0.0))  # dry points: s = 1 exactly
    for _ in range(_MAX_ITER):
        if active.size == 0:
            return s
        sa, aa, ba = s[active], a[active], b[active]
        p = ((sa + aa) * sa + ba) * sa - 1.0
        dp = (3.0 * sa + 2.0 * aa) * sa + ba
        step = p / dp
        s[active] = sa - step
        # quadratic convergence: once the relative correction is below 1e-8 the
        # corrected value is exact to rounding (error ~ correction^2)
        active = active[np.abs(step) > 1e-8 * sa]
    raise RuntimeError(f"temperature solver did not converge for {active.size} points")  # pragma: no cover


def solve_sqrt_temperature(coef: CollisionalCoefficients, material: Material, shear_rate: ArrayLike) -> np.ndarray:
    """Return ``T^1/2`` (m/s) solving eq (27), broadcasting ``coef.nu`` with ``shear_rate``.

    Parameters
    ----------
    coef : CollisionalCoefficients
        Concentration-only coefficients (see :mod:`granmix.model.kinetic_theory`).
    material : Material
        Supplies ``eta0`` and ``d``.
    shear_rate : array_like
        Shear rate in 1/s, strictly positive and finite (checked by the caller).

    Returns
    -------
    numpy.ndarray
        ``T^1/2`` with the broadcast shape of ``nu`` and ``shear_rate``.
    """
    x_d, alpha, beta = np.broadcast_arrays(*cubic_coefficients(coef, material, shear_rate))
    s = _solve_scaled_cubic(alpha, beta)
    return x_d * s.reshape(x_d.shape)


def granular_temperature(coef: CollisionalCoefficients, material: Material, shear_rate: ArrayLike) -> np.ndarray:
    """Granular temperature ``T`` (m^2/s^2), eq (27)."""
    return solve_sqrt_temperature(coef, material, shear_rate) ** 2
