"""Auxiliary functions of the extended kinetic theory (paper appendix, Tables 2-3).

Pure, vectorised functions of the concentration ``nu`` (any array shape) and
scalar material constants.  The readings of ``g0``, ``J`` above ``nu_c`` and
of ``F_j`` (eq (23)) follow ``docs/model-notes.md``:

* ``g0`` is Carnahan-Starling for ``nu <= 0.4`` and the printed blend for
  ``0.4 < nu < nu_c``; it is infinite for ``nu >= nu_c`` (not used there).
* ``J`` takes its limit ``nu g0 -> inf`` for ``nu >= nu_c``.
* ``F_j = f_j g_j T^-1/2 / (f_j + g_j T^-1/2)`` below ``nu_c`` and
  ``g_j T^-1/2`` above; with ``f_j = inf`` above ``nu_c`` one formula,
  ``F_j = g_j / (T^1/2 + g_j / f_j)``, covers both.

Units: ``f_1, f_3`` in kg/m^3, ``f_2`` in kg/m^2, ``g_1, g_3`` in kg/(m^2 s),
``g_2`` in Pa s, ``L`` in m^2 (``L = d^2 ...``).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    from .material import Material

__all__ = [
    "radial_distribution",
    "J_function",
    "J_jammed_limit",
    "F_function",
    "correlation_length",
    "harmonic_F",
    "CollisionalCoefficients",
    "viscosity_function",
    "f_eta",
]


def radial_distribution(nu: ArrayLike, nu_c: ArrayLike) -> np.ndarray:
    """Radial distribution function at contact ``g0(nu)`` (appendix, Table 2).

    ``g_CS = (2 - nu) / (2 (1 - nu)^3)`` for ``nu <= 0.4``;
    ``(1 - w) g_CS + w 2 / (nu_c - nu)``, ``w = ((nu - 0.4) / (nu_c - 0.4))^2``,
    for ``0.4 < nu < nu_c``; ``inf`` for ``nu >= nu_c``.
    """
    nu = np.asarray(nu, dtype=float)
    one_minus = 1.0 - nu
    g_cs = (2.0 - nu) / (2.0 * one_minus * one_minus * one_minus)
    t = np.maximum(nu - 0.4, 0.0) / (nu_c - 0.4)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = g_cs + (t * t) * (2.0 / (nu_c - nu) - g_cs)  # (1 - w) g_CS + w 2 / (nu_c - nu)
    return np.where(nu >= nu_c, np.inf, out)


def _J_denominator(e_n):
    return 24.0 - 6.0 * (1.0 - e_n) ** 2 - 5.0 * (1.0 - e_n**2)


def J_jammed_limit(e_n: ArrayLike) -> float:
    """Limit of ``J`` as ``nu g0 -> inf``, used for ``nu >= nu_c``.

    ``J_inf = A4 + pi (1 + e_n)^2 (3 e_n - 1) / (4 [24 - 6 (1 - e_n)^2 - 5 (1 - e_n^2)])``.
    """
    return (1.0 + e_n) / 2.0 + math.pi * (1.0 + e_n) ** 2 * (3.0 * e_n - 1.0) / (4.0 * _J_denominator(e_n))


def J_function(nu: ArrayLike, e_n: ArrayLike, nu_c: ArrayLike, g0: ArrayLike | None = None) -> np.ndarray:
    """``J(nu)`` of Table 2, with ``A4 = (1 + e_n) / 2``; ``J_inf`` for ``nu >= nu_c``.

    ``g0`` may be passed when already computed (``radial_distribution(nu, nu_c)``).
    """
    nu = np.asarray(nu, dtype=float)
    if g0 is None:
        g0 = radial_distribution(nu, nu_c)
    with np.errstate(invalid="ignore", divide="ignore"):
        inv = 1.0 / (nu * g0)  # 0 for nu >= nu_c, where g0 = inf
    a4 = (1.0 + e_n) / 2.0
    # the printed fraction divided through by (nu g0)^2, so that nu g0 = inf gives J_inf
    return a4 + (math.pi / 32.0) * (5.0 * inv + 2.0 * (1.0 + e_n) * (3.0 * e_n - 1.0)) * (
        5.0 * inv + 4.0 * (1.0 + e_n)
    ) / _J_denominator(e_n)


def F_function(nu: ArrayLike, e_n: ArrayLike, nu_c: ArrayLike, g0: ArrayLike | None = None) -> np.ndarray:
    """``F(nu) = A4 + 1 / (4 nu g0)`` of Table 2 (``A4`` for ``nu >= nu_c``)."""
    nu = np.asarray(nu, dtype=float)
    if g0 is None:
        g0 = radial_distribution(nu, nu_c)
    with np.errstate(divide="ignore"):
        return (1.0 + e_n) / 2.0 + 1.0 / (4.0 * nu * g0)


def correlation_length(
    nu: ArrayLike, d: float, e_n: ArrayLike, eps: ArrayLike, nu_c: ArrayLike, J: ArrayLike | None = None
) -> np.ndarray:
    """Correlation length ``L(nu)`` of Table 2, in m^2.

    ``L = d^2 sqrt(4 J / (15 (1 - eps^2))) [1 + 26 (1 - eps) / 15 max(nu - 0.49, 0) / (0.64 - nu)]``
    for ``nu <= nu_c``; constant above, with ``nu_c`` in the bracket and ``J = J_inf``.
    """
    nu = np.asarray(nu, dtype=float)
    nu_b = np.minimum(nu, nu_c)
    bracket = 1.0 + 26.0 * (1.0 - eps) / 15.0 * np.maximum(nu_b - 0.49, 0.0) / (0.64 - nu_b)
    if J is None:
        J = J_function(nu, e_n, nu_c)
    return d**2 * np.sqrt(4.0 * J / (15.0 * (1.0 - eps**2))) * bracket


class CollisionalCoefficients:
    """The concentration-only parts of eqs (20)-(23): ``f_j``, ``g_j``, ``L``.

    Computed once per concentration array and reused by the temperature
    solver and the stresses (they do not depend on the shear rate, ``a0`` or
    ``C_eta``).  ``f_j`` is ``inf`` for ``nu >= nu_c``.

    ``contact_speed`` is ``r = g_2 / f_2 = g_3 / f_3``
    ``= (5 sqrt(pi) / 24) sqrt(E_p / rho_p) / (nu g0)`` (m/s; 0 above ``nu_c``):
    Table 3 gives ``B_2 / A_2 = B_3 / A_3``, so ``F_2`` and ``F_3`` share the
    same denominator, ``F_j = g_j / (T^1/2 + r)``.
    """

    __slots__ = ("nu", "g0", "f1", "f2", "f3", "g1", "g2", "g3", "L", "J", "jammed", "contact_speed")

    def __init__(self, nu: ArrayLike, material: Material) -> None:
        m = material
        nu = np.asarray(nu, dtype=float)
        e_n, eps, nu_c, rho, d = m.e_n, m.eps, m.nu_c, m.rho_p, m.d
        sqrt_er = math.sqrt(m.E_p * rho)
        jammed = nu >= nu_c
        g0 = radial_distribution(nu, nu_c)
        J = J_function(nu, e_n, nu_c, g0)
        Ff = F_function(nu, e_n, nu_c, g0)
        # Table 3
        A1 = 4.0 * rho
        A2 = 8.0 / (5.0 * math.sqrt(math.pi)) * rho * d
        A3 = 12.0 / math.sqrt(math.pi) * (1.0 - eps**2) * rho
        B1 = 5.0 / 12.0 * math.sqrt(math.pi) * (1.0 + e_n) * sqrt_er
        B2 = d / 3.0 * sqrt_er
        B3 = 5.0 / 2.0 * (1.0 - eps**2) * sqrt_er
        nu2g0 = nu * nu * g0  # inf above nu_c
        self.f1 = A1 * nu2g0 * Ff
        self.f2 = A2 * nu2g0 * J
        self.f3 = A3 * nu2g0
        self.g1 = B1 * nu
        self.g2 = B2 * nu * J
        self.g3 = B3 * nu
        self.L = correlation_length(nu, d, e_n, eps, nu_c, J)
        self.contact_speed = (B2 / A2) / (nu * g0)
        self.g0 = g0
        self.J = J
        self.nu = nu
        self.jammed = jammed


def harmonic_F(f: ArrayLike, g: ArrayLike, sqrt_T: ArrayLike) -> np.ndarray:
    """Eq (23): ``F_j = f_j g_j T^-1/2 / (f_j + g_j T^-1/2) = g_j / (T^1/2 + g_j / f_j)``."""
    return g / (sqrt_T + g / f)


def f_eta(nu: ArrayLike, nu_c: ArrayLike) -> np.ndarray:
    """Krieger-Dougherty-type viscosity function, eq (35): ``(1 - nu / nu_c)^(-2.5 nu_c)``.

    Defined for ``nu < nu_c``; ``inf`` at and above ``nu_c``.
    """
    nu = np.asarray(nu, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = (1.0 - nu / nu_c) ** (-2.5 * nu_c)
    return np.where(nu >= nu_c, np.inf, out)


def viscosity_function(nu: ArrayLike, nu_c: ArrayLike, C_eta: ArrayLike) -> np.ndarray:
    """Non-dimensional liquid viscosity ``F_eta(nu)``, eq (30).

    ``C_eta f_eta / (f_eta + C_eta)`` for ``nu <= nu_c``, ``C_eta`` above.
    """
    return viscosity_function_of_f_eta(f_eta(nu, nu_c), C_eta)


def viscosity_function_of_f_eta(fe: ArrayLike, C_eta: ArrayLike) -> np.ndarray:
    """Eq (30) from ``f_eta`` (eq (35)) already evaluated: ``C_eta f_eta / (f_eta + C_eta)``, ``C_eta`` where
    ``f_eta`` is infinite (at and above ``nu_c``).

    ``f_eta`` depends on ``nu`` and ``nu_c`` only, so a likelihood at fixed points evaluates it once.
    """
    fe = np.asarray(fe, dtype=float)
    with np.errstate(invalid="ignore"):
        out = C_eta * fe / (fe + C_eta)
    return np.where(np.isinf(fe), C_eta, out)
