"""The physics core: the two-phase model of Vescovi, Marveggio & di Prisco in steady simple shear.

Pure, vectorised functions; this part imports nothing from the other parts of
granmix.  Equation numbers refer to the seed paper.
"""

from . import presets
from .material import Material, effective_restitution, nu_c_from_friction
from .pressure import PressureImposedResult, steady_shear_at_pressure, steady_shear_at_pressure_star
from .stresses import REGIMES, SteadyShearResult, StressBasis, steady_shear, steady_shear_star

__all__ = [
    "Material",
    "effective_restitution",
    "nu_c_from_friction",
    "steady_shear",
    "steady_shear_star",
    "steady_shear_at_pressure",
    "steady_shear_at_pressure_star",
    "PressureImposedResult",
    "SteadyShearResult",
    "StressBasis",
    "REGIMES",
    "presets",
]
