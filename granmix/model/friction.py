"""The appendix formula for ``tan phi'_ss`` (Berzi & Jenkins 2015), offered beside Table 1's values.

``tan phi'_ss = 4 J / (5 sqrt(pi) (1 + e_n)) * d gammadot / T^1/2``, evaluated
above ``nu_c`` for the dry material, where eq (27) gives
``T^1/2 = (g_2 L / g_3)^(1/3) gammadot`` exactly (``F_j = g_j T^-1/2``), so the
ratio ``d gammadot / T^1/2`` is a constant of the material.  For
``e_n = 0.7, mu = 0.5, nu_c = 0.587`` it gives 0.406, about 5 % above the
0.386 of Table 1 (model-notes.md).  The presets keep Table 1's values; use
``material.with_params(tan_phi_ss=appendix_tan_phi_ss(material))`` to switch.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # annotations only
    from granmix.model.material import Material

import math

import numpy as np

from .kinetic_theory import CollisionalCoefficients, J_jammed_limit

__all__ = ["appendix_tan_phi_ss"]


def appendix_tan_phi_ss(material: Material) -> float:
    """``tan phi'_ss`` from the appendix formula for ``material`` (its ``eta0`` is ignored: dry limit)."""
    m = material
    c = CollisionalCoefficients(np.array([min(m.nu_c + 1e-3, 0.99)]), m)
    sqrtT_over_rate = float(np.cbrt(c.g2[0] * c.L[0] / c.g3[0]))
    return 4.0 * J_jammed_limit(m.e_n) / (5.0 * math.sqrt(math.pi) * (1.0 + m.e_n)) * m.d / sqrtT_over_rate
