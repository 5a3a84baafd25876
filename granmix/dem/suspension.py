"""Does a saturated DEM reference behave like a suspension? The acceptance checks of the saturated reference.

For rigid grains the relative viscosity ``eta_r = tau* / (eta0* gammadot*)`` depends on ``nu``
and the Stokes number ``St = gammadot* / eta0*`` only, so the points of one liquid variant run at
several ``eta0*`` (one dataset each) are put on one ``(nu, St)`` map by :func:`suspension_frame`.
The checks, each returned with the numbers it rests on (:func:`acceptance_checks`):

1. *Newtonian plateau*: at ``nu = 0.50`` and ``0.55``, ``eta_r`` varies by at most 25 % over at
   least a decade of ``St`` (two steady points ten times apart in ``St`` or more, all points
   between them inside the band);
2. ``eta_r`` at the lowest common ``St`` increases with ``nu`` below jamming;
3. ``eta_r`` there is within a factor 2 of Boyer et al.'s (2011) ``eta_s`` at the same distance
   from jamming: ``eta_s(phi_m - (nu_J - nu))``, with ``nu_J`` measured from our own runs
   (:func:`granmix.dem.jamming.jamming_point`) and Boyer's ``phi_m = 0.585``; points closer than
   :data:`BOYER_MIN_DISTANCE` to ``nu_J`` are left out of this one (there ``eta_s`` grows as
   ``(nu_J - nu)^-2`` and the comparison says more about ``nu_J`` than about the liquid);
4. the agitation ``T / (d gammadot)^2`` falls as ``St`` falls in the viscous regime (at ``nu``
   = 0.50 and 0.55, between the two lowest ``St``).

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
    "passed_count",
    "equal_stokes_pairs",
    "PLATEAU_BAND",
    "BOYER_FACTOR",
]

#: largest max/min - 1 of eta_r over the plateau decade
PLATEAU_BAND = 0.25
#: largest factor between eta_r and Boyer's eta_s at the same distance from jamming
BOYER_FACTOR = 2.0
#: points closer than this to the measured nu_J are not compared with Boyer's law
BOYER_MIN_DISTANCE = 0.02


def suspension_frame(datasets: list[Dataset]) -> pd.DataFrame:
    """One row per point of the lubricated ``datasets`` (one liquid variant at several ``eta0*``).

    Columns: ``dataset``, ``eta0_star``, ``nu``, ``shear_rate_star``, ``St``, ``eta_r``,
    ``eta_r_sem``, ``T_scaled``, ``T_scaled_sem``, ``steady`` (no ``tau_star`` flag).
    """
    frames = []
    for ds in datasets:
        eta = ds.material.eta0_star
        if not eta > 0:
            raise GranmixError(f"dataset {ds.id!r} has no liquid (eta0* = {eta}): not a suspension reference")
        t = ds.table
        rate = t["shear_rate_star"].to_numpy(float)
        T = t["T_scaled"].to_numpy(float) if "T_scaled" in t else t["T_star"].to_numpy(float) / rate**2
        T_sem = t["T_scaled_sem"].to_numpy(float) if "T_scaled_sem" in t else t["T_star_sem"].to_numpy(float) / rate**2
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
                }
            )
        )
    if not frames:
        raise GranmixError("no datasets given")
    return pd.concat(frames, ignore_index=True).sort_values(["nu", "St"]).reset_index(drop=True)


def _plateau(sub: pd.DataFrame) -> dict:
    """Widest St window (ratio >= 10) whose eta_r stay within the band; ``sub`` sorted by St."""
    st, eta = sub["St"].to_numpy(), sub["eta_r"].to_numpy()
    best = None
    for i in range(st.size):
        for j in range(i + 1, st.size):
            if st[j] / st[i] < 10.0 * (1 - 1e-9):
                continue
            spread = eta[i : j + 1].max() / eta[i : j + 1].min() - 1.0
            cand = {"St_low": float(st[i]), "St_high": float(st[j]), "spread": float(spread)}
            if best is None or spread < best["spread"]:
                best = cand
    return best or {"St_low": float("nan"), "St_high": float("nan"), "spread": float("nan")}


def acceptance_checks(
    frame: pd.DataFrame, nu_J: float | None, *, plateau_nu: tuple[float, float] = (0.50, 0.55)
) -> dict:
    """The four checks of the module docstring on a :func:`suspension_frame`; ``nu_J`` from
    :func:`granmix.dem.jamming.jamming_point` (``None``: check 3 is not made, and says why).

    Returns ``{check: {"passed": bool | None, "text": str, ...numbers}}``; ``passed`` is ``None``
    where the data do not reach the check (named points missing).
    """
    ok = frame[frame["steady"]]
    out = {}
    # 1. plateau
    res = {}
    for nu in plateau_nu:
        sub = ok[np.isclose(ok["nu"], nu)].sort_values("St")
        res[nu] = _plateau(sub) if len(sub) >= 2 else None
    if any(r is None for r in res.values()):
        out["newtonian_plateau"] = {
            "passed": None,
            "text": "not enough steady points at " + ", ".join(f"{nu:g}" for nu, r in res.items() if r is None),
        }
    else:
        passed = all(r["spread"] <= PLATEAU_BAND for r in res.values())
        out["newtonian_plateau"] = {
            "passed": passed,
            "by_nu": {f"{nu:g}": r for nu, r in res.items()},
            "text": "; ".join(
                f"nu = {nu:g}: eta_r varies by {100 * r['spread']:.0f} % from St = {r['St_low']:.3g} to "
                f"{r['St_high']:.3g}"
                for nu, r in res.items()
            )
            + f" (at most {100 * PLATEAU_BAND:.0f} % over a decade is required)",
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
    # 3. Boyer at the same distance from jamming (not within BOYER_MIN_DISTANCE of it: there eta_s grows
    # as (nu_J - nu)^-2 and an error of 0.001 in nu_J alone changes it severalfold)
    near = low[(nu_J - low["nu"]) < BOYER_MIN_DISTANCE] if nu_J is not None else low.iloc[0:0]
    low = low[(nu_J - low["nu"]) >= BOYER_MIN_DISTANCE] if nu_J is not None else low
    if nu_J is None or not len(low):
        out["boyer_factor_2"] = {"passed": None, "text": "no measured nu_J" if nu_J is None else "no points"}
    else:
        phi = BOYER_2011["phi_m"] - (nu_J - low["nu"].to_numpy())
        eta_b = np.where(phi > 0, boyer_relative_viscosity(np.clip(phi, 1e-6, None)), np.nan)
        ratio = low["eta_r"].to_numpy() / eta_b
        passed = bool(np.all((ratio >= 1 / BOYER_FACTOR) & (ratio <= BOYER_FACTOR)))
        out["boyer_factor_2"] = {
            "passed": passed,
            "nu_J": nu_J,
            "St": common,
            "nu": low["nu"].tolist(),
            "eta_r": low["eta_r"].tolist(),
            "boyer_eta_s": eta_b.tolist(),
            "ratio": ratio.tolist(),
            "text": f"nu_J = {nu_J:.3f}, St = {common:.3g}: "
            + ", ".join(
                f"nu = {n:g}: {e:.3g} vs Boyer {b:.3g} (x{r:.2g})"
                for n, e, b, r in zip(low["nu"], low["eta_r"], eta_b, ratio)
            )
            + (
                f"; not compared, closer than {BOYER_MIN_DISTANCE:g} to nu_J: nu = "
                + ", ".join(f"{n:g}" for n in near["nu"])
                if len(near)
                else ""
            ),
        }
    # 4. agitation falls as St falls
    res = {}
    for nu in plateau_nu:
        sub = ok[np.isclose(ok["nu"], nu)].sort_values("St")
        # the lowest St against the next one at least twice as large: two runs of one St (another
        # liquid at the same gammadot*/eta0*) test the hard-particle scaling, not the trend with St
        later = sub[sub["St"] >= 2.0 * sub["St"].iloc[0]] if len(sub) else sub
        if len(later):
            a, b = sub.iloc[0], later.iloc[0]
            res[nu] = {
                "St": [float(a["St"]), float(b["St"])],
                "T_scaled": [float(a["T_scaled"]), float(b["T_scaled"])],
                "falls": bool(a["T_scaled"] < b["T_scaled"]),
            }
    if len(res) < len(plateau_nu):
        out["agitation_falls_with_St"] = {"passed": None, "text": "fewer than two steady points at each nu"}
    else:
        out["agitation_falls_with_St"] = {
            "passed": all(r["falls"] for r in res.values()),
            "by_nu": {f"{k:g}": v for k, v in res.items()},
            "text": "; ".join(
                f"nu = {nu:g}: T/(d gammadot)^2 = {r['T_scaled'][0]:.3g} at St = {r['St'][0]:.3g}, "
                f"{r['T_scaled'][1]:.3g} at {r['St'][1]:.3g}"
                for nu, r in res.items()
            ),
        }
    return out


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
