"""Material parameters of the two-phase model.

A :class:`Material` holds every constant the model needs, in SI units:

========== ============ ======================================================
name       unit         meaning
========== ============ ======================================================
d          m            particle diameter
rho_p      kg m^-3      particle density
E_p        Pa           particle Young modulus
e_n        --           normal coefficient of restitution, 0 < e_n <= 1
mu         --           inter-particle friction coefficient, mu >= 0
eta0       Pa s         molecular viscosity of the liquid (0: dry material)
nu_c       --           critical concentration (eq (1) gives a default)
tan_phi_ss --           tan of the friction angle in simple shear (eq (18))
a0         --           quasi-static coefficient (eq (19)), calibrated
C_eta      --           liquid-viscosity coefficient (eq (30)), calibrated
========== ============ ======================================================

Derived quantities (paper, section "Calibration" and appendix):
``k_n = pi d E_p / 4`` (N/m), ``eps = e_n - mu exp(-3 mu / 2)``,
``eta0_star = eta0 / sqrt(rho_p d k_n)``.

Dimensionless materials use ``d = rho_p = k_n = 1``, i.e. ``E_p = 4 / pi``;
then ``eta0`` equals ``eta0_star``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from granmix._errors import GranmixError

__all__ = ["Material", "nu_c_from_friction", "effective_restitution", "E_P_DIMENSIONLESS"]

#: Young modulus that makes ``k_n = 1`` when ``d = 1`` (dimensionless units).
E_P_DIMENSIONLESS = 4.0 / math.pi


#: the densest packing of equal spheres, pi / sqrt(18) (Kepler's, proved by Hales): no concentration
#: of spheres exceeds it; every input that is a concentration is checked against it
NU_MAX = math.pi / math.sqrt(18.0)


def nu_c_from_friction(mu: float) -> float:
    """Critical concentration in steady simple shear, eq (1).

    ``nu_c = 0.582 + 0.058 exp(-5 mu)``.  A default only: the Table 1 values
    of the paper take precedence in the presets. A friction coefficient is not negative.
    """
    if isinstance(mu, bool) or not isinstance(mu, (int, float)) or not (math.isfinite(mu) and mu >= 0):
        raise GranmixError(f"friction mu = {mu!r} must be a finite number >= 0 (eq (1))")
    return 0.582 + 0.058 * math.exp(-5.0 * mu)


def effective_restitution(e_n: float, mu: float) -> float:
    """Effective restitution ``eps = e_n - mu exp(-3 mu / 2)`` (appendix).

    After Chialvo & Sundaresan (2013); accounts for friction and rotation.
    """
    return e_n - mu * math.exp(-1.5 * mu)


# (lower, upper, lower inclusive, upper inclusive, unit, description)
_RANGES = {
    "d": (0.0, math.inf, False, False, "m", "particle diameter"),
    "rho_p": (0.0, math.inf, False, False, "kg/m^3", "particle density"),
    "E_p": (0.0, math.inf, False, False, "Pa", "Young modulus"),
    "e_n": (0.0, 1.0, False, True, "-", "normal restitution"),
    "mu": (0.0, math.inf, True, False, "-", "friction coefficient"),
    "eta0": (0.0, math.inf, True, False, "Pa s", "liquid viscosity"),
    # below 0.64: Table 2's correlation length has (0.64 - nu) in a denominator and diverges there, so the
    # model has no material with nu_c >= 0.64 (eq (1) reaches 0.640 only for frictionless spheres)
    "nu_c": (0.4, 0.64, False, False, "-", "critical concentration"),
    "tan_phi_ss": (0.0, math.inf, False, False, "-", "tan of friction angle"),
    "a0": (0.0, math.inf, True, False, "-", "quasi-static coefficient"),
    "C_eta": (0.0, math.inf, False, False, "-", "viscosity coefficient"),
}


def _check(name: str, value) -> float:
    lo, hi, lo_inc, hi_inc, unit, what = _RANGES[name]
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise GranmixError(f"material parameter {name} ({what}) must be a number, got {value!r}") from None
    ok = math.isfinite(v) and (v >= lo if lo_inc else v > lo) and (v <= hi if hi_inc else v < hi)
    if not ok:
        lb = "[" if lo_inc else "("
        rb = "]" if hi_inc else ")"
        raise GranmixError(
            f"material parameter {name} ({what}, {unit}) = {value!r} is outside its allowed range "
            f"{lb}{lo:g}, {hi:g}{rb}"
        )
    return v


@dataclass(frozen=True)
class Material:
    """Immutable set of micro- and macro-parameters (SI units, see module docstring).

    Parameters are validated on construction; a value out of range raises
    ``ValueError`` naming the parameter and its allowed range.  Use
    :meth:`with_params` for a cheap modified copy (the fitting code does this
    thousands of times).
    """

    d: float
    rho_p: float
    E_p: float
    e_n: float
    mu: float
    eta0: float
    nu_c: float
    tan_phi_ss: float
    a0: float
    C_eta: float = 247.0
    name: str = field(default="custom", compare=False)

    def __post_init__(self):
        for key in _RANGES:
            object.__setattr__(self, key, _check(key, getattr(self, key)))
        with np.errstate(all="ignore"):
            scales = {"k_n": math.pi * self.d * self.E_p / 4.0}
            try:
                scales["stress scale k_n/d"] = scales["k_n"] / self.d
                scales["rate scale"] = math.sqrt(scales["k_n"] / (self.rho_p * self.d**3))
                scales["viscosity scale"] = math.sqrt(self.rho_p * self.d * scales["k_n"])
            except (ZeroDivisionError, OverflowError):
                scales["rate scale"] = math.inf
        bad = [k for k, v in scales.items() if not (math.isfinite(v) and v > 0)]
        if bad:
            raise GranmixError(
                f"material parameters d = {self.d!r}, rho_p = {self.rho_p!r}, E_p = {self.E_p!r} give a "
                f"{bad[0]} that is zero or not finite in double precision"
            )
        eps = effective_restitution(self.e_n, self.mu)
        if not (-1.0 < eps < 1.0):
            raise GranmixError(
                f"effective restitution eps = e_n - mu exp(-3 mu/2) = {eps:.4g} must lie in (-1, 1) "
                f"(e_n = {self.e_n}, mu = {self.mu})"
            )

    # -- derived quantities -------------------------------------------------
    @property
    def k_n(self) -> float:
        """Contact stiffness ``k_n = pi d E_p / 4`` (N/m)."""
        return math.pi * self.d * self.E_p / 4.0

    @property
    def eps(self) -> float:
        """Effective restitution ``e_n - mu exp(-3 mu / 2)`` (appendix)."""
        return effective_restitution(self.e_n, self.mu)

    @property
    def viscosity_scale(self) -> float:
        """``sqrt(rho_p d k_n)`` (Pa s): divides a viscosity to make it dimensionless."""
        return math.sqrt(self.rho_p * self.d * self.k_n)

    @property
    def stress_scale(self) -> float:
        """``k_n / d`` (Pa): divides a stress to make it dimensionless."""
        return self.k_n / self.d

    @property
    def rate_scale(self) -> float:
        """``sqrt(k_n / (rho_p d^3))`` (1/s): ``gammadot* = gammadot / rate_scale``."""
        return math.sqrt(self.k_n / (self.rho_p * self.d**3))

    @property
    def eta0_star(self) -> float:
        """Dimensionless liquid viscosity ``eta0 / sqrt(rho_p d k_n)``."""
        return self.eta0 / self.viscosity_scale

    @property
    def is_dry(self) -> bool:
        """Whether there is no liquid (``eta0 = 0``)."""
        return self.eta0 == 0.0

    # -- copies ----------------------------------------------------------------
    def with_params(self, **changes) -> "Material":
        """Copy with some parameters changed (validated).  ``m.with_params(a0=0.3)``."""
        unknown = set(changes) - set(_RANGES) - {"name"}
        if unknown:
            raise GranmixError(f"unknown material parameter(s): {sorted(unknown)}; known: {sorted(_RANGES)}")
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict:
        """Plain dict of the parameters (SI), without the name."""
        return {k: getattr(self, k) for k in _RANGES}

    @classmethod
    def dimensionless(
        cls,
        *,
        e_n: float,
        mu: float,
        nu_c: float,
        tan_phi_ss: float,
        a0: float,
        eta0_star: float = 0.0,
        C_eta: float = 247.0,
        name: str = "custom",
    ) -> Material:
        """Material in units ``d = rho_p = k_n = 1`` (so ``eta0 = eta0_star``)."""
        return cls(
            d=1.0,
            rho_p=1.0,
            E_p=E_P_DIMENSIONLESS,
            e_n=e_n,
            mu=mu,
            eta0=eta0_star,
            nu_c=nu_c,
            tan_phi_ss=tan_phi_ss,
            a0=a0,
            C_eta=C_eta,
            name=name,
        )
