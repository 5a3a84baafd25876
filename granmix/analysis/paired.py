"""What paired runs say straight from their differences, without the calibration's machinery."""

from __future__ import annotations

import numpy as np
import pandas as pd

from granmix.data.dataset import flagged

__all__ = ["direct_C_eta"]


def direct_C_eta(table: pd.DataFrame, eta0_star: float, nu_c: float) -> dict:
    """``C_eta`` straight from paired differences above ``nu_c``, where eq (36) makes them
    ``C_eta eta0* gammadot*``: the weighted least-squares slope through the origin,
    ``sum(x D / u^2) / sum(x^2 / u^2)`` with ``x = eta0* gammadot*``, its standard error
    ``sum(x^2 / u^2)^(-1/2)`` and the reduced chi-square of the line (a value above 1 says the
    pairs scatter more than their errors: eq (36)'s constant ``C_eta`` does not hold point to point).
    Flagged pairs are left out. Independent of the calibration machinery: a cross-check of it.
    """
    ok = (table["nu"].to_numpy(float) > nu_c) & ~flagged(table, "tau_star")
    x = eta0_star * table["shear_rate_star"].to_numpy(float)[ok]
    d = table["delta_tau_star"].to_numpy(float)[ok]
    u = table["delta_tau_star_sem"].to_numpy(float)[ok]
    if x.size == 0:
        return {"n": 0, "note": f"no steady pair above nu_c = {nu_c}"}
    w = 1.0 / u**2
    c = float(np.sum(w * x * d) / np.sum(w * x * x))
    se = float(np.sum(w * x * x) ** -0.5)
    chi2 = float(np.sum(w * (d - c * x) ** 2))
    return {
        "C_eta": c,
        "C_eta_sem": se,
        "n": int(x.size),
        "reduced_chi2": chi2 / max(1, x.size - 1),
        "nu": sorted(set(np.round(table["nu"].to_numpy(float)[ok], 4).tolist())),
        "eta0_star": eta0_star,
        "nu_c": nu_c,
    }
