"""What the saturated reference says about the model: where its viscous-to-inertial crossover lies.

The DEM's viscous limit is ``eta_r = eta_v (1 + alpha St)`` (Trulsson, Andreotti & Claudin's
``K = J + alpha I^2`` at fixed concentration, fitted per ``nu`` over the hard points by
:func:`granmix.analysis.suspension.viscous_limit_fit`). Its viscous and inertial parts are equal at
``St = 1 / alpha``, and at large ``St`` it tends to a Bagnold law ``tau = B rho_p d^2 gammadot^2``
with ``B = eta_v alpha``.

The model's counterparts, at the same ``nu`` and material:

* the crossover ``St_c`` where the collisional shear stress (eq (21), with ``T`` from eq (27),
  damped by eq (26)) equals the liquid's (eqs (28)-(30)), found by ``brentq`` in ``ln St`` at
  ``gammadot* = 1e-3`` (``eta0* = gammadot* / St``);
* the Bagnold coefficient ``B = tau* / gammadot*^2`` of its dry limit (``eta0 = 0``) at
  ``gammadot* = 1e-4``, the limit of eq (21) as the damping of eq (26) vanishes.

Each is a finding about the model (the equation that sets it is named), not a check of the data.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from granmix.model.material import Material

__all__ = ["model_crossover_stokes", "model_bagnold_coefficient", "crossover_findings", "bagnold_findings"]

#: the rate at which the model's crossover is sought, and the one of its dry Bagnold limit
CROSSOVER_RATE = 1e-3
BAGNOLD_RATE = 1e-4


def _share(material: Material, nu: float, stokes: float, rate: float) -> float:
    from granmix.model import steady_shear_star

    m = material.with_params(eta0=rate / stokes)
    r = steady_shear_star(m, np.array([nu]), np.array([rate]))
    return float(np.ravel(r.tau_col)[0] / np.ravel(r.tau_l)[0])


def model_crossover_stokes(material: Material, nu: float, *, rate: float = CROSSOVER_RATE) -> float | None:
    """``St`` at which the model's ``tau_col`` equals its ``tau_l`` at ``nu`` (``None`` if it does not in
    ``1e-4 <= St <= 1e6``).
    """
    from scipy.optimize import brentq

    def f(ln_st: float) -> float:
        return math.log(_share(material, nu, math.exp(ln_st), rate))

    lo, hi = math.log(1e-4), math.log(1e6)
    if f(lo) * f(hi) > 0:
        return None
    return math.exp(brentq(f, lo, hi, xtol=1e-10))


def model_bagnold_coefficient(material: Material, nu: float, *, rate: float = BAGNOLD_RATE) -> float:
    """``tau* / gammadot*^2`` of the model's dry limit at ``nu`` (eq (21) without the damping of eq (26))."""
    from granmix.model import steady_shear_star

    r = steady_shear_star(material.with_params(eta0=0.0), np.array([nu]), np.array([rate]))
    return float(np.ravel(r.tau_star)[0]) / rate**2


def crossover_findings(viscous_fits: dict, material: Material) -> list[dict]:
    """One finding per ``nu`` of ``viscous_fits`` (``{nu: viscous_limit_fit result}``): the DEM's and the
    model's crossover ``St`` and Bagnold coefficient, with the DEM's errors (first-order propagation).

    Where the data do not resolve ``alpha`` from zero (``alpha < 2 alpha_err``) the DEM's crossover is
    reported as a bound only, ``St > 1 / (alpha + 2 alpha_err)`` (``crossover_St_dem_lower``), and its
    Bagnold coefficient ``eta_v alpha`` is not given.
    """
    out = []
    for key, f in sorted(viscous_fits.items(), key=lambda kv: float(kv[0])):
        nu = float(key)
        a, ae, ev, eve = f["alpha"], f["alpha_err"], f["eta_v"], f["eta_v_err"]
        if not ev > 0:
            continue
        if not a > 2 * ae:
            st_model = model_crossover_stokes(material, nu)
            bound = 1.0 / (a + 2 * ae) if a + 2 * ae > 0 else float("inf")
            st_text = f"{st_model:.3g}" if st_model is not None else "none in 1e-4 to 1e6"
            out.append(
                {
                    "nu": nu,
                    "crossover_St_dem": None,
                    "crossover_St_dem_lower": bound,
                    "crossover_St_model": st_model,
                    "bagnold_dem": None,
                    "bagnold_model": model_bagnold_coefficient(material, nu),
                    "equation": "eqs (21), (26)-(27): the viscous damping of the agitation holds the collisional "
                    "stress down until the Stokes number is large",
                    "text": f"nu = {nu:g}: the DEM's viscous limit has alpha = {a:.3g} +- {ae:.2g}, not resolved from "
                    f"zero, so its viscous-to-inertial crossover is only bounded: St > {bound:.3g} "
                    "(1 / (alpha + 2 se)); "
                    f"the model's is at St = {st_text} (tau_col = tau_l)",
                }
            )
            continue
        st_dem, st_dem_err = 1.0 / a, ae / a**2
        b_dem = ev * a
        b_dem_err = b_dem * math.sqrt((eve / ev) ** 2 + (ae / a) ** 2)  # correlation neglected: an upper bound
        st_model = model_crossover_stokes(material, nu)
        b_model = model_bagnold_coefficient(material, nu)
        st_text = f"{st_model:.3g}" if st_model is not None else "none in 1e-4 to 1e6"
        out.append(
            {
                "nu": nu,
                "crossover_St_dem": st_dem,
                "crossover_St_dem_err": st_dem_err,
                "crossover_St_model": st_model,
                "bagnold_dem": b_dem,
                "bagnold_dem_err": b_dem_err,
                "bagnold_model": b_model,
                "equation": "eqs (21), (26)-(27): the viscous damping of the agitation holds the collisional "
                "stress down until the Stokes number is large",
                "text": f"nu = {nu:g}: the viscous-to-inertial crossover is at St = {st_dem:.3g} +- {st_dem_err:.2g} "
                f"in the DEM (1 / alpha of its viscous limit) and at St = {st_text} in the model (tau_col = tau_l); "
                f"the Bagnold coefficient tau / (rho_p d^2 gammadot^2) is {b_dem:.3g} +- {b_dem_err:.2g} in the DEM "
                f"(eta_v alpha) and {b_model:.3g} in the model's dry limit",
            }
        )
    return out


def bagnold_findings(inertial: dict, material: Material) -> list[dict]:
    """The Bagnold coefficient measured on dry partners against the model's dry limit, per ``nu``.

    ``inertial``: ``{nu: {"bagnold_dry", "bagnold_dry_err", "n_dry", ...}}`` as
    :func:`granmix.analysis.viscous_map.inertial_branch` returns it (dry runs of the packing, no
    liquid, ``B = tau* / gammadot*^2``). The model's is eq (21) at ``eta0 = 0``
    (:func:`model_bagnold_coefficient`); their ratio is the finding.
    """
    out = []
    for key, row in sorted(inertial.items(), key=lambda kv: float(kv[0])):
        nu = float(key)
        b, be = row["bagnold_dry"], row["bagnold_dry_err"]
        model = model_bagnold_coefficient(material, nu)
        out.append(
            {
                "nu": nu,
                "bagnold_dry": b,
                "bagnold_dry_err": be,
                "bagnold_model": model,
                "ratio": model / b,
                "equation": "eq (21) with T from eq (27) at eta0 = 0: the kinetic theory's collisional stress",
                "text": f"nu = {nu:g}: the Bagnold coefficient tau / (rho_p d^2 gammadot^2) of the dry partners is "
                f"{b:.3g} +- {be:.2g} ({row['n_dry']} rates), the model's dry limit {model:.3g} (x{model / b:.2g})",
            }
        )
    return out
