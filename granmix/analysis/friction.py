"""Macro-parameters against friction from dry DEM series: ``nu_J(mu)``, ``a0(mu)``, ``tan_phi_ss(mu)``.

For one friction, :func:`friction_point` takes the dry DEM dataset of that material and returns

* ``nu_J`` and ``a0`` from the quasi-static pressure above jamming at the lowest rate,
  ``p* = a0 (nu - nu_J)^(2/3)`` (eqs (17), (19); :func:`granmix.analysis.jamming.jamming_point`);
* ``tan_phi_ss``, the mean stress ratio ``tau*/p*`` of the steady points above jamming at the
  lowest rate (eq (18)), with the standard error of that mean.

The laws through such values (:func:`granmix.fitting.friction.fit_saturating_law`) live in
``granmix.data.friction_laws``, beside the shipped laws they produce.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # annotations only
    from granmix.data.dataset import Dataset

import numpy as np
import pandas as pd

from granmix._errors import GranmixError

from ..data.dataset import flagged, micro_parameter
from .jamming import jamming_point

__all__ = [
    "FRICTION_METHOD",
    "friction_point",
    "in_friction_series",
    "jamming_bracket",
    "rate_exponents",
]


#: how ``friction_point`` measures the jamming point, stated in each friction dataset
FRICTION_METHOD = (
    "nu_J: p* = a0 (nu - nu_J)^(2/3) (eqs (17), (19)) fitted by weighted least squares to the concentrations "
    "whose pressure is quasi-static (local rate exponent d ln p*/d ln gammadot* < 0.5 between the two lowest "
    "rates), at the lowest rate with three of them (else two); interval where chi2 rises by max(1, chi2/dof); checked "
    "against the model-free bracket (densest inertial nu, exponent > 1; loosest quasi-static nu). "
    "tan_phi_ss: mean tau*/p* of those points, standard error of the mean (eq (18))"
)


def in_friction_series(ds: Dataset) -> bool:
    """Whether ``ds`` is dry DEM of the friction series' packing: the one of ``granmix-dem-dry``.

    That is protocol ``dry`` or one made from it with another friction (diameters 1 +- 5 %, no
    liquid); the bidisperse partners of the saturated reference are another packing and are not.
    """
    proto = (ds.metadata.get("provenance") or {}).get("protocol") or {}
    return (
        ds.kind == "simulated"
        and proto.get("diameters") == [1.0]
        and proto.get("polydispersity") == 0.05
        and not proto.get("eta0_star")
    )


def rate_exponents(table: pd.DataFrame) -> pd.DataFrame:
    """The local exponent ``n = d ln p* / d ln gammadot*`` at each ``nu``, from its two lowest rates.

    Below jamming the stresses are inertial (Bagnold: ``n = 2``); above it the pressure is
    quasi-static and hardly depends on the rate (``n ~ 0``). Points whose ``p_star`` is flagged
    are left out. Returns one row per ``nu`` with two or more rates: ``nu``, ``rate_low``,
    ``rate_high``, ``n``, ``n_sd`` (from the standard errors) and ``regime``: ``quasi-static``
    (``n < 0.5``), ``inertial`` (``n > 1``) or ``transitional``.
    """
    t = table[~flagged(table, "p_star")]
    rows = []
    for nu, g in t.groupby("nu"):
        g = g.groupby("shear_rate_star", as_index=False).agg(
            p_star=("p_star", "mean"), p_star_sem=("p_star_sem", lambda s: float(np.sqrt(np.sum(s**2))) / len(s))
        )
        g = g.sort_values("shear_rate_star")
        if len(g) < 2 or not (g["p_star"].iloc[:2] > 0).all():
            continue
        cols = ("shear_rate_star", "p_star", "p_star_sem")
        (r1, r2), (p1, p2), (s1, s2) = (g[c].iloc[:2].to_numpy(float) for c in cols)
        n = float(np.log(p2 / p1) / np.log(r2 / r1))
        n_sd = float(np.hypot(s1 / p1, s2 / p2) / np.log(r2 / r1))
        regime = "quasi-static" if n < 0.5 else "inertial" if n > 1.0 else "transitional"
        rows.append({"nu": float(nu), "rate_low": r1, "rate_high": r2, "n": n, "n_sd": n_sd, "regime": regime})
    return pd.DataFrame(rows, columns=["nu", "rate_low", "rate_high", "n", "n_sd", "regime"])


def jamming_bracket(table: pd.DataFrame) -> dict:
    """``nu_J`` bracketed by the rate scaling: above the densest inertial ``nu``, up to the loosest quasi-static one.

    Model-free (no form of ``p*(nu)`` assumed); ``None`` where a side has no point.
    """
    ex = rate_exponents(table)
    inertial = ex.loc[ex["regime"] == "inertial", "nu"]
    qs = ex.loc[ex["regime"] == "quasi-static", "nu"]
    return {
        "nu_below": float(inertial.max()) if len(inertial) else None,
        "nu_above": float(qs.min()) if len(qs) else None,
        "exponents": ex.to_dict("records"),
    }


def friction_point(ds: Dataset, *, nu_min_above: float | None = None, rate_max: float = 1e-3) -> dict:
    """``nu_J``, ``a0`` and ``tan_phi_ss`` (with errors) of one dry DEM dataset.

    The points above jamming are those whose pressure is quasi-static by the rate scaling of
    :func:`rate_exponents` (``nu_min_above`` instead takes every ``nu > nu_min_above``). They
    are taken at the lowest rate that has at least three of them (else two, an exact fit; normally
    ``gammadot* = 1e-4``, ``1e-3`` where the campaign has not reached the lowest rate yet; which
    one is returned).
    A concentration denser than a quasi-static one is above jamming too (jamming is a threshold
    in ``nu``), so a point whose other rates are flagged still counts. Rates above ``rate_max``
    are not used for the fit: near jamming the pressure there is not yet quasi-static.
    ``nu_J`` and ``a0`` come from ``p* = a0 (nu - nu_J)^(2/3)`` fitted to them (eqs (17), (19),
    :func:`granmix.analysis.jamming.jamming_point`), ``tan_phi_ss`` is the mean of their
    ``tau*/p*`` (eq (18)) with the standard error of that mean, and ``nu_J`` is checked against
    the model-free bracket of :func:`jamming_bracket`.
    """
    t = ds.table[~flagged(ds.table, "p_star") & ~flagged(ds.table, "tau_star")]
    bracket = jamming_bracket(t)
    if nu_min_above is None:
        qs = [r["nu"] for r in bracket["exponents"] if r["regime"] == "quasi-static"]
        is_above = t["nu"] >= min(qs) - 1e-12 if qs else np.zeros(len(t), dtype=bool)
    else:
        is_above = t["nu"] > nu_min_above
    above, rate = None, None
    for need in (3, 2):  # the lowest rate with three concentrations, else with two (an exact fit)
        for r in sorted(v for v in t["shear_rate_star"].unique() if v <= rate_max * (1 + 1e-9)):
            cand = t[is_above & np.isclose(t["shear_rate_star"], r)]
            if cand["nu"].nunique() >= need:
                above, rate = cand, float(r)
                break
        if above is not None:
            break
    if above is None:
        raise GranmixError(
            f"{ds.id}: fewer than 2 concentrations with a quasi-static pressure at any one rate; "
            "at least 2 are needed for nu_J"
        )
    jam = jamming_point(above["nu"], above["p_star"], above["p_star_sem"])
    ratio = above["stress_ratio"].to_numpy(float)
    lo, hi = bracket["nu_below"], bracket["nu_above"]
    return {
        "dataset": ds.id,
        "mu": micro_parameter(ds, "mu"),
        "e_n": micro_parameter(ds, "e_n"),
        "shear_rate_star": rate,
        "nu_J": jam["nu_J"],
        "nu_J_low": jam["nu_J_low"],
        "nu_J_high": jam["nu_J_high"],
        "nu_J_fit": jam,
        "bracket_low": lo,
        "bracket_high": hi,
        "within_bracket": bool((lo is None or jam["nu_J_high"] > lo) and (hi is None or jam["nu_J_low"] <= hi)),
        "a0": jam["a"],
        "tan_phi_ss": float(ratio.mean()),
        "tan_phi_ss_sem": float(ratio.std(ddof=1) / np.sqrt(ratio.size)) if ratio.size > 1 else float("nan"),
        "n_points": int(len(above)),
        "nu_above": sorted(float(v) for v in above["nu"].unique()),
    }
