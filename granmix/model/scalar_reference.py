"""A slow, scalar transcription of the model, for cross-checks only.

Written straight from the paper's appendix and ``model-notes.md`` with the
``math`` module, independently of the vectorised code (no shared helper), and
solved per point with :func:`scipy.optimize.brentq` on the plain (non-log)
residual of eq (27).  The tests compare the fast solver with it, and
``benchmarks/bench_temperature.py`` times it as the per-point baseline.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from scipy.optimize import brentq

if TYPE_CHECKING:
    from .material import Material

__all__ = ["reference_point"]


def _g0(nu, nu_c):
    g_cs = (2.0 - nu) / (2.0 * (1.0 - nu) ** 3)
    if nu <= 0.4:
        return g_cs
    pre = (nu_c + nu - 0.8) * (nu_c - nu) / (nu_c - 0.4) ** 2  # printed prefactor, = 1 - w
    return pre * g_cs + (1.0 - pre) * 2.0 / (nu_c - nu)


def _J(nu, e, nu_c):
    den = 24.0 - 6.0 * (1.0 - e) ** 2 - 5.0 * (1.0 - e * e)
    if nu >= nu_c:
        return (1.0 + e) / 2.0 + math.pi * (1.0 + e) ** 2 * (3.0 * e - 1.0) / (4.0 * den)
    ng = nu * _g0(nu, nu_c)
    return (1.0 + e) / 2.0 + math.pi / 32.0 * (5.0 + 2.0 * (1.0 + e) * (3.0 * e - 1.0) * ng) * (
        5.0 + 4.0 * (1.0 + e) * ng
    ) / (den * ng * ng)


def reference_point(m: Material, nu: float, shear_rate: float) -> dict:
    """``T`` and the stresses at one point of material ``m`` (SI), by ``brentq``."""
    e, eps, nu_c, rho, d, E = m.e_n, m.e_n - m.mu * math.exp(-1.5 * m.mu), m.nu_c, m.rho_p, m.d, m.E_p
    jammed = nu >= nu_c
    J = _J(nu, e, nu_c)
    nb = min(nu, nu_c)
    L = (
        d
        * d
        * math.sqrt(4.0 * J / (15.0 * (1.0 - eps * eps)))
        * (1.0 + 26.0 * (1.0 - eps) / 15.0 * max(nb - 0.49, 0.0) / (0.64 - nb))
    )
    se = math.sqrt(E * rho)
    g1 = 5.0 / 12.0 * math.sqrt(math.pi) * (1.0 + e) * se * nu
    g2 = d / 3.0 * se * nu * J
    g3 = 2.5 * (1.0 - eps * eps) * se * nu
    if jammed:
        F = [lambda x, g=g: g / x for g in (g1, g2, g3)]
    else:
        g0 = _g0(nu, nu_c)
        f1 = 4.0 * rho * nu * nu * g0 * ((1.0 + e) / 2.0 + 1.0 / (4.0 * nu * g0))
        f2 = 8.0 / (5.0 * math.sqrt(math.pi)) * rho * d * nu * nu * g0 * J
        f3 = 12.0 / math.sqrt(math.pi) * (1.0 - eps * eps) * rho * nu * nu * g0
        F = [lambda x, f=f, g=g: f * g / x / (f + g / x) for f, g in ((f1, g1), (f2, g2), (f3, g3))]
    gd = shear_rate
    c = 54.0 * nu * m.eta0 * gd / d**2  # eq (27) divided by T^1/2: (54 / d^2) nu eta0 gammadot T^1/2

    def R(x):
        return F[2](x) * x**3 / L + c * x - F[1](x) * gd**3

    x0 = d * gd  # T^1/2 is of order d gammadot
    lo, hi = x0, x0
    while R(lo) > 0.0:
        lo /= 4.0
    while R(hi) < 0.0:
        hi *= 4.0
    x = brentq(R, lo, hi, xtol=lo * 1e-17, rtol=8.9e-16, maxiter=500)
    T = x * x
    F0 = m.a0 * (nu - nu_c) ** (2.0 / 3.0) if nu > nu_c else 0.0
    k_n = math.pi * d * E / 4.0
    sigma_qs = F0 * k_n / d
    fe = (1.0 - nu / nu_c) ** (-2.5 * nu_c) if nu < nu_c else math.inf
    F_eta = m.C_eta if jammed else m.C_eta * fe / (fe + m.C_eta)
    tau_qs = sigma_qs * m.tan_phi_ss
    tau_col = F[1](x) * x * gd
    tau_l = m.eta0 * F_eta * gd
    return {
        "T": T,
        "tau_qs": tau_qs,
        "tau_col": tau_col,
        "tau_l": tau_l,
        "tau": tau_qs + tau_col + tau_l,
        "sigma_qs": sigma_qs,
        "sigma_col": F[0](x) * T,
    }
