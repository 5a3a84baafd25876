"""Stresses of the two-phase model in steady simple shear (eqs (17)-(35)).

``tau = tau_qs + tau_col + tau_l`` (eq (33)), with

* ``sigma_qs = F_0 k_n / d`` (eq (17)), ``F_0 = a0 (nu - nu_c)^(2/3)`` above
  ``nu_c``, else 0 (eq (19)); ``tau_qs = sigma_qs tan_phi_ss`` (eq (18));
* ``sigma_col = F_1 T`` (eq (20)), ``tau_col = F_2 T^1/2 gammadot`` (eq (21)),
  ``Gamma_col = F_3 T^2 / (L gammadot)`` (eq (22)), ``F_j`` from eq (23);
* ``Lambda = 54 nu eta0 T / d^2`` (eq (26)), ``T`` from eq (27);
* ``tau_l = eta0 F_eta(nu) gammadot`` (eqs (28)-(30), (35)).

The liquid normal stress is not modelled beyond eq (11): the result reports
the granular normal stress ``sigma_g = sigma_qs + sigma_col`` (eq (15)).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from granmix._errors import GranmixError

from .kinetic_theory import CollisionalCoefficients, f_eta, harmonic_F, viscosity_function, viscosity_function_of_f_eta
from .material import Material
from .temperature import solve_sqrt_temperature

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "steady_shear",
    "steady_shear_star",
    "SteadyShearResult",
    "StressBasis",
    "check_concentration",
    "check_shear_rate",
    "REGIMES",
]

#: The flow regime named by the dominant stress contribution, in the order of ``tau_qs, tau_col, tau_l``:
#: quasi-static (solid-like), collisional (Bagnoldian), viscous (Newtonian). The same words as the
#: validation's regimes (which add soft/high-rate, a rate limit, not a stress contribution).
REGIMES = ("solid-like", "Bagnoldian", "Newtonian")


def check_concentration(nu: ArrayLike, name: str = "nu") -> np.ndarray:
    """Return ``nu`` as a float array; an error naming the first value outside ``(0, NU_MAX]``
    (:data:`granmix.model.material.NU_MAX`, the densest packing of spheres, 0.7405).
    """
    from .material import NU_MAX

    try:
        arr = np.asarray(nu, dtype=float)
    except (TypeError, ValueError):
        raise GranmixError(f"concentration {name} = {nu!r} is not a number or an array of numbers") from None
    bad = ~(np.isfinite(arr) & (arr > 0.0) & (arr <= NU_MAX))
    if bad.any():
        idx = np.flatnonzero(bad.ravel())[0]
        raise GranmixError(
            f"concentration {name} must be finite, above 0 and at most {NU_MAX:.4f} (no packing of spheres is "
            f"denser); got {float(arr.ravel()[idx])!r} at index {idx}"
        )
    return arr


def check_shear_rate(shear_rate: ArrayLike, name: str = "shear rate") -> np.ndarray:
    """Return the rate as a float array; ``ValueError`` naming the first non-positive or non-finite value."""
    arr = np.asarray(shear_rate, dtype=float)
    bad = ~(np.isfinite(arr) & (arr > 0.0))
    if bad.any():
        idx = np.flatnonzero(bad.ravel())[0]
        raise GranmixError(f"{name} must be positive and finite; got {float(arr.ravel()[idx])!r} at index {idx}")
    return arr


def _check_material(material):
    if not isinstance(material, Material):
        raise TypeError(f"expected a granmix Material, got {type(material).__name__}; use granmix.presets.get(name)")


@dataclass(frozen=True)
class SteadyShearResult:
    """Model state and stresses at each (``nu``, ``shear_rate``) point, SI units.

    Arrays share the broadcast shape of the inputs.  Dimensionless views
    (``tau_star``, ``shear_rate_star``, ``T_scaled``, ...) are properties.
    """

    material: Material
    nu: np.ndarray
    shear_rate: np.ndarray  #: 1/s
    T: np.ndarray  #: granular temperature, m^2/s^2 (eq (27))
    tau_qs: np.ndarray  #: Pa (eq (18))
    tau_col: np.ndarray  #: Pa (eq (21))
    tau_l: np.ndarray  #: Pa (eq (28))
    sigma_qs: np.ndarray  #: Pa (eq (17))
    sigma_col: np.ndarray  #: Pa (eq (20))
    F_eta: np.ndarray  #: liquid viscosity function (eq (30))

    @property
    def Lambda(self) -> np.ndarray:
        """Energy passed from grains to liquid, ``54 nu eta0 T / d^2`` (W/m^3), eq (26)."""
        return 54.0 * self.nu * self.material.eta0 * self.T / self.material.d**2

    @property
    def Gamma_col(self) -> np.ndarray:
        """Collisional dissipation ``F_3 T^2 / (L gammadot)`` (W/m^3), eq (22)."""
        c = CollisionalCoefficients(self.nu, self.material)
        F3 = harmonic_F(c.f3, c.g3, np.sqrt(self.T))
        return F3 * self.T * self.T / (c.L * self.shear_rate)

    # -- sums -------------------------------------------------------------------
    @property
    def tau(self) -> np.ndarray:
        """Total shear stress (Pa), eq (33)."""
        return self.tau_qs + self.tau_col + self.tau_l

    @property
    def tau_g(self) -> np.ndarray:
        """Granular shear stress ``tau_qs + tau_col`` (Pa), eq (14)."""
        return self.tau_qs + self.tau_col

    @property
    def sigma_g(self) -> np.ndarray:
        """Granular normal stress ``sigma_qs + sigma_col`` (Pa), eq (15)."""
        return self.sigma_qs + self.sigma_col

    # -- dimensionless ----------------------------------------------------------
    def _s(self, stress):
        return stress / self.material.stress_scale

    tau_star = property(lambda self: self._s(self.tau), doc="``tau d / k_n``")
    tau_qs_star = property(lambda self: self._s(self.tau_qs))
    tau_col_star = property(lambda self: self._s(self.tau_col))
    tau_l_star = property(lambda self: self._s(self.tau_l))
    sigma_g_star = property(lambda self: self._s(self.sigma_g))

    @property
    def shear_rate_star(self) -> np.ndarray:
        """``gammadot d sqrt(rho_p d / k_n)``."""
        return self.shear_rate / self.material.rate_scale

    @property
    def T_scaled(self) -> np.ndarray:
        """``T / (d gammadot)^2`` (Fig 9)."""
        return self.T / (self.material.d * self.shear_rate) ** 2

    @property
    def apparent_viscosity(self) -> np.ndarray:
        """``tau* / gammadot*`` (Figs 2, 7b, 8b)."""
        return self.tau_star / self.shear_rate_star

    @property
    def stokes_number(self) -> np.ndarray:
        """``St = rho_p gammadot d^2 / eta0`` (inf for a dry material)."""
        m = self.material
        with np.errstate(divide="ignore"):
            return m.rho_p * self.shear_rate * m.d**2 / m.eta0 if m.eta0 > 0 else np.full_like(self.shear_rate, np.inf)

    @property
    def relative_viscosity(self) -> np.ndarray:
        """``(tau / gammadot) / eta0`` (Fig 4); NaN-free only for a saturated material."""
        if self.material.eta0 == 0:
            raise GranmixError("relative viscosity needs eta0 > 0; the material is dry")
        return self.tau / self.shear_rate / self.material.eta0

    @property
    def stress_ratio(self) -> np.ndarray:
        """``tau_g / sigma_g`` (granular stress ratio)."""
        return self.tau_g / self.sigma_g

    @property
    def regime(self) -> np.ndarray:
        """The regime of the dominant contribution to ``tau``: ``solid-like`` (quasi-static), ``Bagnoldian``
        (collisional) or ``Newtonian`` (viscous).
        """
        idx = np.argmax(np.stack([self.tau_qs, self.tau_col, self.tau_l]), axis=0)
        return np.asarray(REGIMES, dtype=object)[idx]

    def to_frame(self) -> pd.DataFrame:
        """A pandas DataFrame, one row per point, SI and dimensionless columns."""
        import pandas as pd

        cols = {
            "nu": self.nu,
            "shear_rate": self.shear_rate,
            "shear_rate_star": self.shear_rate_star,
            "T": self.T,
            "T_scaled": self.T_scaled,
            "tau": self.tau,
            "tau_qs": self.tau_qs,
            "tau_col": self.tau_col,
            "tau_l": self.tau_l,
            "sigma_qs": self.sigma_qs,
            "sigma_col": self.sigma_col,
            "sigma_g": self.sigma_g,
            "tau_star": self.tau_star,
            "tau_qs_star": self.tau_qs_star,
            "tau_col_star": self.tau_col_star,
            "tau_l_star": self.tau_l_star,
            "sigma_g_star": self.sigma_g_star,
            "apparent_viscosity": self.apparent_viscosity,
            "Lambda": self.Lambda,
            "Gamma_col": self.Gamma_col,
            "F_eta": self.F_eta,
            "regime": self.regime,
        }
        return pd.DataFrame({k: np.ravel(np.broadcast_to(v, self.T.shape)) for k, v in cols.items()})


def steady_shear(material: Material, nu: ArrayLike, shear_rate: ArrayLike) -> SteadyShearResult:
    """Solve the model at concentrations ``nu`` and shear rates (1/s), broadcast together.

    Parameters
    ----------
    material : Material
        e.g. ``granmix.presets.get("saturated-soil")``.
    nu : array_like
        Solid concentration, strictly in (0, 1).
    shear_rate : array_like
        Shear rate in 1/s, positive and finite.

    Returns
    -------
    SteadyShearResult

    Raises
    ------
    ValueError
        On a concentration outside (0, 1), a non-positive or non-finite rate, or NaN.
    """
    _check_material(material)
    nu = check_concentration(nu)
    rate = check_shear_rate(shear_rate)
    nu_b, rate_b = np.broadcast_arrays(nu, rate)
    with np.errstate(all="ignore"):  # extreme inputs are refused after the solve, naming the point
        return _solve(material, nu, rate, nu_b, rate_b)


def _solve(material, nu, rate, nu_b, rate_b):
    if nu_b.size <= _CHUNK:
        coef = CollisionalCoefficients(nu, material)
        x = solve_sqrt_temperature(coef, material, rate)
        return _check_representable(_assemble(material, coef, nu_b, rate_b, x))
    # Large inputs: work through cache-sized chunks of the flattened points
    # (a loop over blocks of points, not over points).
    nu_f = np.ascontiguousarray(nu_b).ravel()
    rate_f = np.ascontiguousarray(rate_b).ravel()
    parts = []
    for start in range(0, nu_f.size, _CHUNK):
        sl = slice(start, start + _CHUNK)
        coef = CollisionalCoefficients(nu_f[sl], material)
        x = solve_sqrt_temperature(coef, material, rate_f[sl])
        parts.append(_assemble(material, coef, nu_f[sl], rate_f[sl], x))
    return _check_representable(_concatenate(parts, nu_b.shape))


def _check_representable(res):
    """``ValueError`` naming the first point where ``T`` or a stress is not a positive finite number
    in double precision (a rate so extreme that ``T`` under- or overflows); else ``res``.
    """
    with np.errstate(all="ignore"):
        ok = np.isfinite(res.T) & (res.T > 0) & np.isfinite(res.tau_col) & np.isfinite(res.tau_l)
    if not ok.all():
        i = np.unravel_index(int(np.argmin(ok)), ok.shape)
        rate = float(res.shear_rate[i])
        raise GranmixError(
            f"the model cannot be evaluated in double precision at nu = {float(res.nu[i]):g}, shear rate = "
            f"{rate:g} 1/s (gammadot* = {rate / res.material.rate_scale:g}): the granular temperature under- or "
            "overflows; dimensionless rates from about 1e-12 to 1e2 are supported"
        )
    return res


_CHUNK = 1 << 15


def _concatenate(parts, shape):
    m = parts[0].material
    arrays = {}
    for name in ("nu", "shear_rate", "T", "tau_qs", "tau_col", "tau_l", "sigma_qs", "sigma_col", "F_eta"):
        arrays[name] = np.concatenate([getattr(p, name) for p in parts]).reshape(shape)
    return SteadyShearResult(material=m, **arrays)


def _assemble(m, coef, nu, rate, x):
    T = x * x
    F1 = harmonic_F(coef.f1, coef.g1, x)
    F2 = coef.g2 / (x + coef.contact_speed)  # eq (23), see kinetic_theory
    jam = nu > m.nu_c
    dnu = np.where(jam, nu - m.nu_c, 0.0)
    sigma_qs = (m.a0 * m.k_n / m.d) * np.cbrt(dnu * dnu)  # eqs (17), (19)
    F_eta = np.broadcast_to(viscosity_function(coef.nu, m.nu_c, m.C_eta), T.shape)
    return SteadyShearResult(
        material=m,
        nu=np.array(nu),
        shear_rate=np.array(rate),
        T=T,
        tau_qs=sigma_qs * m.tan_phi_ss,
        tau_col=F2 * x * rate,
        tau_l=m.eta0 * F_eta * rate,
        sigma_qs=sigma_qs,
        sigma_col=F1 * T,
        F_eta=np.array(F_eta),
    )


#: the largest dimensionless rate evaluated: at ``gammadot* ~ 1`` a grain already passes its neighbour
#: within one contact time (the DEM grids stop there); far beyond it there is no granular state to
#: describe, and near ``1e150`` the stresses overflow
MAX_SHEAR_RATE_STAR = 1e3


def steady_shear_star(material: Material, nu: ArrayLike, shear_rate_star: ArrayLike) -> SteadyShearResult:
    """As :func:`steady_shear`, with the dimensionless rate ``gammadot* = gammadot d sqrt(rho_p d / k_n)``
    (at most :data:`MAX_SHEAR_RATE_STAR`).
    """
    _check_material(material)
    rate_star = check_shear_rate(shear_rate_star, name="dimensionless shear rate")
    if np.any(rate_star > MAX_SHEAR_RATE_STAR):
        raise GranmixError(
            f"dimensionless shear rate {float(np.max(rate_star)):g} is above {MAX_SHEAR_RATE_STAR:g}: a grain would "
            "pass its neighbour a thousand times within one contact; no granular state is modelled there"
        )
    return steady_shear(material, nu, rate_star * material.rate_scale)


class StressBasis:
    """``tau*`` at fixed points as a cheap function of ``a0`` and ``C_eta``.

    The temperature (eq (27)) and ``tau_col`` do not depend on ``a0`` or
    ``C_eta``; ``tau_qs*`` is linear in ``a0`` and ``tau_l*`` depends on
    ``C_eta`` only through ``F_eta`` (eq (30)).  Built once per set of points,
    it makes a likelihood evaluation a few array operations.  Rebuild it if
    any other parameter (``nu_c``, ``tan_phi_ss``, ``eta0``, ...) changes.
    """

    def __init__(self, material: Material, nu: ArrayLike, shear_rate_star: ArrayLike) -> None:
        res = steady_shear_star(material, nu, shear_rate_star)
        m = material
        self.material = m
        self.nu = res.nu
        self.shear_rate_star = res.shear_rate_star
        self.tau_col_star = res.tau_col_star
        self._sigma_qs_per_a0 = np.where(res.nu > m.nu_c, np.abs(res.nu - m.nu_c) ** (2.0 / 3.0), 0.0)
        self._qs_per_a0 = self._sigma_qs_per_a0 * m.tan_phi_ss
        self.sigma_col_star = res.sigma_col / m.stress_scale
        self._eta_rate = m.eta0_star * res.shear_rate_star
        #: below nu_c F_eta needs eq (30); at and above it F_eta = C_eta, folded in without evaluating eq (30)
        self._below = res.nu < m.nu_c
        self._nu_below = res.nu[self._below]
        #: eq (35) at the points below nu_c: it does not depend on C_eta
        self._f_eta_below = f_eta(self._nu_below, m.nu_c)

    def linear_parts(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, E, f_eta)`` at the stored points, with ``tau* = a0 A + B + E F_eta(C_eta)``.

        ``A`` is ``tau_qs* / a0`` (eqs (17), (19)), ``B`` the collisional ``tau_col*`` (eq (14)), ``E``
        ``eta0* gammadot*`` (eq (36)) and ``f_eta`` eq (35) (``inf`` at and above ``nu_c``), from which
        :func:`~granmix.model.kinetic_theory.viscosity_function_of_f_eta` gives ``F_eta`` (eq (30)).
        """
        fe = np.full(self.nu.shape, np.inf)
        fe[self._below] = self._f_eta_below
        return self._qs_per_a0.copy(), self.tau_col_star.copy(), self._eta_rate.copy(), fe

    @classmethod
    def concatenate(cls, bases: list[StressBasis]) -> StressBasis:
        """One basis over the points of ``bases`` in order, each point keeping its own material's constants.

        A likelihood over several datasets (materials) with shared ``a0`` and ``C_eta`` then costs one
        evaluation instead of one per dataset. ``material`` is the first basis's (the others' differ
        only in constants already folded into the per-point arrays).
        """
        if not bases:
            raise GranmixError("StressBasis.concatenate needs at least one basis")
        new = cls.__new__(cls)
        new.material = bases[0].material
        for name in (
            "nu",
            "shear_rate_star",
            "tau_col_star",
            "_sigma_qs_per_a0",
            "_qs_per_a0",
            "sigma_col_star",
            "_eta_rate",
            "_below",
        ):
            setattr(new, name, np.concatenate([getattr(b, name) for b in bases]))
        new._nu_below = new.nu[new._below]
        new._f_eta_below = np.concatenate([b._f_eta_below for b in bases])
        return new

    @staticmethod
    def _check(a0: ArrayLike, C_eta: ArrayLike | None = None) -> None:
        a = np.asarray(a0, dtype=float)
        if not np.all(np.isfinite(a) & (a >= 0)):
            raise GranmixError(
                f"a0 must be finite and not negative; got {a.ravel()[~(np.isfinite(a) & (a >= 0)).ravel()][0]!r}"
            )
        if C_eta is not None:
            c = np.asarray(C_eta, dtype=float)
            if not np.all(np.isfinite(c) & (c > 0)):
                raise GranmixError(
                    f"C_eta must be finite and positive; got {c.ravel()[~(np.isfinite(c) & (c > 0)).ravel()][0]!r}"
                )

    def tau_star(self, a0: ArrayLike, C_eta: ArrayLike, *, checked: bool = True) -> np.ndarray:
        """``tau*`` at the stored points for the given ``a0`` and ``C_eta`` (arrays broadcast: walkers x points).

        ``checked``: refuse a negative or non-finite ``a0`` and a ``C_eta`` that is not positive (a
        likelihood that masks such walkers itself passes ``False``).
        """
        if checked:
            self._check(a0, C_eta)
        C = np.asarray(C_eta, dtype=float)
        if self._nu_below.size == self.nu.size:  # all below nu_c: eq (30) everywhere
            F_eta = viscosity_function_of_f_eta(self._f_eta_below, C)
        elif not self._nu_below.size:  # all at or above: F_eta = C_eta, no eq (30) at all
            F_eta = C
        else:
            F_eta = np.empty(np.broadcast_shapes(C.shape, self.nu.shape))
            F_eta[...] = C
            F_eta[..., self._below] = viscosity_function_of_f_eta(self._f_eta_below, C)
        return a0 * self._qs_per_a0 + self.tau_col_star + self._eta_rate * F_eta

    def pressure_star(self, a0: ArrayLike, *, checked: bool = True) -> np.ndarray:
        """The granular normal stress ``sigma_g* = sigma_qs* + sigma_col*`` (eqs (15), (17), (19), (20)) at the
        stored points for the given ``a0`` (arrays broadcast: walkers x points); it does not depend on ``C_eta``.
        """
        if checked:
            self._check(a0)
        return np.asarray(a0, dtype=float) * self._sigma_qs_per_a0 + self.sigma_col_star
