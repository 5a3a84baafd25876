"""Does a saturated DEM reference behave like a suspension? The acceptance checks of the saturated reference.

For rigid grains the relative viscosity ``eta_r = tau* / (eta0* gammadot*)`` depends on ``nu``
and the Stokes number ``St = gammadot* / eta0*`` only, so the points of one liquid variant run at
several ``eta0*`` (one dataset each) are put on one ``(nu, St)`` map by :func:`suspension_frame`.
The checks test the data, not the model, each returned with the numbers it rests on
(:func:`acceptance_checks`):

1. *viscous limit*: at ``nu = 0.50`` and ``0.55``, the hard points (``delta / h_min`` at most
   :data:`HARD_LIMIT`: the contacts do not reach into the lubrication's minimum gap) with
   ``St <= 1.5`` follow ``eta_r = eta_v (1 + alpha St)``, Trulsson, Andreotti & Claudin's
   ``K = J + alpha I^2`` at fixed concentration (``I^2 / J = St``), by weighted least squares:
   ``eta_v`` (the viscous limit), ``alpha`` and the reduced chi-square are reported; the check
   passes where the law fits (reduced chi-square at most :data:`VISCOUS_CHI2`) with ``eta_v`` to
   better than 20 %;
2. ``eta_r`` at the lowest common ``St`` increases with ``nu`` below jamming;
3. ``eta_v`` is within a factor 2 of Boyer et al.'s (2011) ``eta_s`` at the same distance from
   jamming: ``eta_s(phi_m - (nu_J - nu))``, with ``nu_J`` measured from our own runs
   (:func:`granmix.analysis.jamming.jamming_point`) and Boyer's ``phi_m = 0.585``; points closer than
   :data:`BOYER_MIN_DISTANCE` to ``nu_J`` are left out (there ``eta_s`` grows as ``(nu_J - nu)^-2``
   and the comparison says more about ``nu_J`` than about the liquid).

Every point states its hardness ``delta / h_min``: measured from the contact overlaps where the run
recorded them (protocol version 6), else estimated as ``pi p* / (nu Z)`` over ``h_min`` with
``Z = 4`` (:data:`Z_ESTIMATE`; the column ``hardness_source`` says which).

The agitation in the viscous regime is a test of the model, not of the data: eq (26) damps it,
so eqs (26)-(27) make ``T / (d gammadot)^2`` proportional to ``St`` there. It is reported as a
model finding (:func:`agitation_finding`), with the model's number beside the data's.

A variant that misses a check is still reported (and shipped if it is the faithful one), with
the miss and its numbers.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from granmix.data.dataset import Dataset
import pandas as pd

from granmix._errors import GranmixError

from ..data.dataset import flagged
from ..data.laws import BOYER_2011, boyer_relative_viscosity

__all__ = [
    "suspension_frame",
    "acceptance_checks",
    "agitation_finding",
    "passed_count",
    "equal_stokes_pairs",
    "viscous_limit_fit",
    "HARD_LIMIT",
    "VISCOUS_CHI2",
    "Z_ESTIMATE",
    "BOYER_FACTOR",
]

#: a point is hard when its contacts overlap by at most this fraction of the lubrication's minimum gap
HARD_LIMIT = 0.05
#: largest reduced chi-square of eta_v (1 + alpha St) for the viscous limit to count as found
VISCOUS_CHI2 = 4.0
#: coordination number assumed where a run did not record its overlaps (delta ~ pi p* / (nu Z))
Z_ESTIMATE = 4.0
#: Stokes numbers used for the viscous limit
VISCOUS_ST_MAX = 1.5
#: largest factor between eta_r and Boyer's eta_s at the same distance from jamming
BOYER_FACTOR = 2.0
#: points closer than this to the measured nu_J are not compared with Boyer's law
BOYER_MIN_DISTANCE = 0.02


def suspension_frame(datasets: list[Dataset]) -> pd.DataFrame:
    """One row per point of the lubricated ``datasets`` (one liquid variant at several ``eta0*``: one
    dataset per liquid, or datasets with an ``eta0_star`` column, each row at its own).

    Columns: ``dataset``, ``eta0_star``, ``nu``, ``shear_rate_star``, ``St``, ``eta_r``,
    ``eta_r_sem``, ``T_scaled``, ``T_scaled_sem``, ``steady`` (no ``tau_star`` flag), ``p_star``,
    ``delta_over_hmin`` and ``hardness_source`` (measured, or estimated as the module docstring says).
    """
    frames = []
    for ds in (part for d in datasets for part in d.by_liquid()):
        eta = ds.material.eta0_star
        if not eta > 0:
            raise GranmixError(f"dataset {ds.id!r} has no liquid (eta0* = {eta}): not a suspension reference")
        t = ds.table
        rate = t["shear_rate_star"].to_numpy(float)
        T = t["T_scaled"].to_numpy(float) if "T_scaled" in t else t["T_star"].to_numpy(float) / rate**2
        T_sem = t["T_scaled_sem"].to_numpy(float) if "T_scaled_sem" in t else t["T_star_sem"].to_numpy(float) / rate**2
        nu = t["nu"].to_numpy(float)
        proto = (ds.metadata.get("provenance") or {}).get("protocol") or {}
        diameters = proto.get("diameters") or [1.0, 1.4]
        h_abs = float(proto.get("h_min", 0.0005)) * float(np.mean(diameters))  # h_min of the mean pair, units of d
        if "overlap_over_hmin_mean" in t:
            hard = t["overlap_over_hmin_mean"].to_numpy(float)
            source = np.where(np.isfinite(hard), "measured (contact overlaps)", "")
        else:
            hard, source = np.full(nu.size, np.nan), np.full(nu.size, "", dtype=object)
        missing = ~np.isfinite(hard)
        estimate = np.pi * t["p_star"].to_numpy(float) / (nu * Z_ESTIMATE) / h_abs
        hard = np.where(missing, estimate, hard)
        source = np.where(missing, f"estimated: pi p* / (nu Z) / h_min, Z = {Z_ESTIMATE:g}", source)
        frames.append(
            pd.DataFrame(
                {
                    "dataset": ds.id,
                    "eta0_star": eta,
                    "nu": t["nu"].to_numpy(float),
                    "shear_rate_star": rate,
                    "St": rate / eta,
                    "eta_r": t["tau_star"].to_numpy(float) / (eta * rate),
                    "eta_r_sem": t["tau_star_sem"].to_numpy(float) / (eta * rate),
                    "T_scaled": T,
                    "T_scaled_sem": T_sem,
                    "steady": ~flagged(t, "tau_star"),
                    "p_star": t["p_star"].to_numpy(float),
                    "delta_over_hmin": hard,
                    "hardness_source": source,
                }
            )
        )
    if not frames:
        raise GranmixError("no datasets given")
    return pd.concat(frames, ignore_index=True).sort_values(["nu", "St"]).reset_index(drop=True)


def reduced_chi2_text(fit: dict) -> str:
    """``reduced chi2 X`` of a :func:`viscous_limit_fit`, or why there is none (no degree of freedom left)."""
    x = fit["reduced_chi2"]
    return f"reduced chi2 {x:.2g}" if np.isfinite(x) else "no reduced chi2 (as many points as parameters)"


def viscous_limit_fit(sub: pd.DataFrame) -> dict | None:
    """``eta_r = eta_v (1 + alpha St)`` by weighted least squares (linear in ``eta_v`` and
    ``eta_v alpha``); ``None`` with fewer than two distinct ``St``.

    Returns ``eta_v``, ``eta_v_err``, ``alpha``, ``alpha_err`` (first-order propagation of the
    covariance), ``reduced_chi2`` (``nan`` with no degree of freedom), ``n`` and the ``St`` range.
    Where the points scatter more than their errors (reduced chi-square above 1) both errors are
    widened by ``sqrt(reduced chi2)`` (``error_scale``; the unwidened ones are kept as
    ``eta_v_err_unscaled`` and ``alpha_err_unscaled``): one rule for every fit of this law, never
    narrowed.
    """
    st, y, e = (sub[c].to_numpy(float) for c in ("St", "eta_r", "eta_r_sem"))
    if np.unique(np.round(st, 8)).size < 2:
        return None
    X = np.column_stack([np.ones_like(st), st])
    w = 1.0 / e**2
    cov = np.linalg.inv(X.T @ (w[:, None] * X))
    a, b = cov @ (X.T @ (w * y))
    chi2 = float(np.sum(w * (y - X @ np.array([a, b])) ** 2))
    dof = st.size - 2
    alpha = b / a
    alpha_err = abs(alpha) * float(np.sqrt(cov[0, 0] / a**2 + cov[1, 1] / b**2 - 2 * cov[0, 1] / (a * b))) if b else 0.0
    scale = float(np.sqrt(max(1.0, chi2 / dof))) if dof > 0 else 1.0
    return {
        "eta_v": float(a),
        "eta_v_err": float(np.sqrt(cov[0, 0])) * scale,
        "alpha": float(alpha),
        "alpha_err": float(alpha_err) * scale,
        "eta_v_err_unscaled": float(np.sqrt(cov[0, 0])),
        "alpha_err_unscaled": float(alpha_err),
        "error_scale": scale,
        "reduced_chi2": chi2 / dof if dof > 0 else float("nan"),
        "n": int(st.size),
        "St_low": float(st.min()),
        "St_high": float(st.max()),
    }


def acceptance_checks(
    frame: pd.DataFrame, nu_J: float | None, *, plateau_nu: tuple[float, float] = (0.50, 0.55)
) -> dict:
    """The four checks of the module docstring on a :func:`suspension_frame`; ``nu_J`` from
    :func:`granmix.analysis.jamming.jamming_point` (``None``: check 3 is not made, and says why).

    Returns ``{check: {"passed": bool | None, "text": str, ...numbers}}``; ``passed`` is ``None``
    where the data do not reach the check (named points missing).
    """
    ok = frame[frame["steady"]]
    out = {}
    # 1. the viscous limit, from the hard points at low St
    fits = {}
    for nu in plateau_nu:
        sub = ok[np.isclose(ok["nu"], nu) & (ok["delta_over_hmin"] <= HARD_LIMIT) & (ok["St"] <= VISCOUS_ST_MAX)]
        fits[nu] = viscous_limit_fit(sub) if len(sub) >= 2 else None
    found = {nu: f for nu, f in fits.items() if f is not None}
    at = np.isin(np.round(ok["nu"].to_numpy(float), 6), np.round(np.asarray(plateau_nu, dtype=float), 6))
    soft = ok[at & (ok["delta_over_hmin"] > HARD_LIMIT)]
    hard_text = f"hard points: delta / h_min <= {HARD_LIMIT:g}; left out as soft: " + (
        ", ".join(f"nu = {r.nu:g}, St = {r.St:.3g} ({r.delta_over_hmin:.2g})" for r in soft.itertuples()) or "none"
    )
    if not found:
        out["viscous_limit"] = {
            "passed": None,
            "text": "fewer than two hard points with St <= 1.5 at "
            + ", ".join(f"{nu:g}" for nu in plateau_nu)
            + "; "
            + hard_text,
        }
    else:
        good = {
            nu: f
            for nu, f in found.items()
            if f["eta_v"] > 0
            and f["eta_v_err"] < 0.2 * f["eta_v"]
            and not (np.isfinite(f["reduced_chi2"]) and f["reduced_chi2"] > VISCOUS_CHI2)
        }
        out["viscous_limit"] = {
            "passed": len(good) == len(found),
            "by_nu": {f"{nu:g}": f for nu, f in found.items()},
            "not_reached": [f"{nu:g}" for nu in plateau_nu if nu not in found],
            "text": "; ".join(
                f"nu = {nu:g}: eta_v = {f['eta_v']:.3g} +- {f['eta_v_err']:.2g}, alpha = {f['alpha']:.3g} +- "
                f"{f['alpha_err']:.2g}, {reduced_chi2_text(f)} ({f['n']} hard points, St "
                f"{f['St_low']:.3g} to {f['St_high']:.3g})"
                for nu, f in found.items()
            )
            + "".join(f"; nu = {nu:g}: fewer than two hard points" for nu in plateau_nu if nu not in found)
            + "; "
            + hard_text,
        }
    # the lowest St that every concentration below jamming has
    below = ok[ok["nu"] < (nu_J if nu_J is not None else 0.58 + 1e-9)]
    common = None
    if len(below):
        per_nu = below.groupby("nu")["St"].apply(lambda s: set(np.round(s, 6)))
        shared = set.intersection(*per_nu.tolist()) if len(per_nu) else set()
        common = min(shared) if shared else None
    low = below[np.isclose(below["St"], common)] if common is not None else below.iloc[0:0]
    low = low.groupby("nu", as_index=False).agg(
        eta_r=("eta_r", "mean"), eta_r_sem=("eta_r_sem", "max"), St=("St", "first")
    )
    # 2. increasing with nu
    if len(low) >= 2:
        inc = bool(np.all(np.diff(low["eta_r"].to_numpy()) > 0))
        out["increases_with_nu"] = {
            "passed": inc,
            "St": common,
            "nu": low["nu"].tolist(),
            "eta_r": low["eta_r"].tolist(),
            "text": f"at St = {common:.3g}: "
            + ", ".join(f"eta_r({n:g}) = {e:.3g}" for n, e in zip(low["nu"], low["eta_r"])),
        }
    else:
        out["increases_with_nu"] = {"passed": None, "text": "fewer than two concentrations share a Stokes number"}
    # 3. Boyer at the same distance from jamming, for the viscous limit eta_v (not within
    # BOYER_MIN_DISTANCE of nu_J: there eta_s grows as (nu_J - nu)^-2 and an error of 0.001 in nu_J
    # alone changes it severalfold)
    vis = [(nu, f["eta_v"], f["eta_v_err"]) for nu, f in found.items()]
    if nu_J is None or not vis:
        out["boyer_factor_2"] = {
            "passed": None,
            "text": "no measured nu_J" if nu_J is None else "no viscous limit measured (check 1)",
        }
    else:
        near = [v for v in vis if nu_J - v[0] < BOYER_MIN_DISTANCE]
        vis = [v for v in vis if nu_J - v[0] >= BOYER_MIN_DISTANCE]
        nus = np.array([v[0] for v in vis])
        eta_v = np.array([v[1] for v in vis])
        phi = BOYER_2011["phi_m"] - (nu_J - nus)
        eta_b = np.where(phi > 0, boyer_relative_viscosity(np.clip(phi, 1e-6, None)), np.nan)
        ratio = eta_v / eta_b
        out["boyer_factor_2"] = {
            "passed": bool(len(vis)) and bool(np.all((ratio >= 1 / BOYER_FACTOR) & (ratio <= BOYER_FACTOR))),
            "nu_J": nu_J,
            "nu": nus.tolist(),
            "eta_v": eta_v.tolist(),
            "boyer_eta_s": eta_b.tolist(),
            "ratio": ratio.tolist(),
            "text": f"nu_J = {nu_J:.3f}: "
            + ", ".join(
                f"nu = {n:g}: eta_v {e:.3g} vs Boyer {b:.3g} (x{r:.2g})" for n, e, b, r in zip(nus, eta_v, eta_b, ratio)
            )
            + (
                f"; not compared, closer than {BOYER_MIN_DISTANCE:g} to nu_J: nu = "
                + ", ".join(f"{v[0]:g}" for v in near)
                if near
                else ""
            ),
        }
    return out


def agitation_finding(frame: pd.DataFrame, material: object, *, nu: float = 0.50) -> dict | None:
    """The agitation of the steady points at ``nu`` against the model's (eqs (26)-(27)), at the same
    ``eta0*`` and ``gammadot*``: ``T / (d gammadot)^2`` of the data and of the model, and their ratio.

    A finding about the model, not a check of the data: eq (26)'s damping makes the model's
    agitation in the viscous regime proportional to ``St``, while a suspension's velocity
    fluctuations scale with ``gammadot d``. ``None`` without such points.
    """
    from granmix.model import steady_shear_star

    sub = frame[frame["steady"] & np.isclose(frame["nu"], nu)].sort_values("St")
    if sub.empty:
        return None
    rows = []
    for r in sub.itertuples():
        m = material.with_params(eta0=r.eta0_star)
        res = steady_shear_star(m, np.array([r.nu]), np.array([r.shear_rate_star]))
        model = float(np.asarray(res.T_scaled).ravel()[0])
        rows.append({"St": float(r.St), "data": float(r.T_scaled), "model": model, "ratio": float(r.T_scaled) / model})
    low = rows[0]
    return {
        "nu": nu,
        "points": rows,
        "equation": "eqs (26)-(27): the viscous damping Lambda = 54 nu eta0 T / d^2 balances the production",
        "text": f"nu = {nu:g}, St = {low['St']:.3g}: T / (d gammadot)^2 = {low['data']:.3g} in the DEM, "
        f"{low['model']:.3g} in the model (x{low['ratio']:.3g}); eq (26)'s damping makes the model's agitation "
        "fall with St in the viscous regime, the DEM's does not",
    }


def passed_count(checks: dict) -> str:
    """``'2 of 4 passed (1 not reached)'``."""
    vals = [c["passed"] for c in checks.values()]
    n_none = sum(v is None for v in vals)
    return f"{sum(v is True for v in vals)} of {len(vals)} passed" + (f" ({n_none} not reached)" if n_none else "")


def equal_stokes_pairs(frame: pd.DataFrame) -> pd.DataFrame:
    """Points of one ``nu`` and equal ``St`` run at different ``eta0*``: the hard-particle scaling check.

    For rigid grains ``eta_r`` depends on ``nu`` and ``St`` only, so such points must agree within
    their errors. One row per pair: both ``eta0*``, both ``eta_r`` with errors, their ratio and
    ``z = (a - b) / hypot(sem_a, sem_b)``.
    """
    rows = []
    f = frame[frame["steady"]]
    for (nu, st), g in f.groupby([f["nu"].round(4), f["St"].round(6)]):
        g = g.sort_values("eta0_star")
        for i in range(len(g)):
            for j in range(i + 1, len(g)):
                a, b = g.iloc[i], g.iloc[j]
                if a["eta0_star"] == b["eta0_star"]:
                    continue
                rows.append(
                    {
                        "nu": float(nu),
                        "St": float(st),
                        "eta0_star_a": a["eta0_star"],
                        "gammadot_a": a["shear_rate_star"],
                        "eta_r_a": a["eta_r"],
                        "eta_r_sem_a": a["eta_r_sem"],
                        "eta0_star_b": b["eta0_star"],
                        "gammadot_b": b["shear_rate_star"],
                        "eta_r_b": b["eta_r"],
                        "eta_r_sem_b": b["eta_r_sem"],
                        "ratio": a["eta_r"] / b["eta_r"],
                        "z": (a["eta_r"] - b["eta_r"]) / np.hypot(a["eta_r_sem"], b["eta_r_sem"]),
                    }
                )
    return pd.DataFrame(rows)
