"""The paper's calibration, eq (40): straight lines of tau* vs gammadot* for each nu > nu_c.

For ``nu > nu_c`` the model gives exactly (eq (40))
``tau* = a0 (nu - nu_c)^(2/3) tan_phi_ss + [2 / (3 sqrt(pi)) nu J + C_eta eta0*] gammadot*``.
For each ``nu`` a weighted straight line through the points with
``gammadot* < 1e-2`` gives a slope and an intercept; the slope gives
``C_eta = (slope - 2 nu J / (3 sqrt(pi))) / eta0*`` and the intercept
``a0 = intercept / ((nu - nu_c)^(2/3) tan_phi_ss)``.  The paper averages
``C_eta`` over the ``nu`` values; we do the same for both, and also report
the spread (standard deviation over ``nu``).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from granmix.data import load
from granmix.data.dataset import flagged
from granmix.model.kinetic_theory import J_jammed_limit

if TYPE_CHECKING:
    import pandas as pd

    from granmix.model import Material

__all__ = ["eq40_calibration"]


def eq40_calibration(
    dataset_id: str, shear_rate_star_max: float = 0.0099, material: Material | None = None
) -> tuple[pd.DataFrame, dict]:
    """Per-``nu`` line fits and the averaged ``a0`` and ``C_eta``; returns ``(DataFrame, summary dict)``."""
    import pandas as pd

    ds = load(dataset_id).require_points()
    m = material or ds.material
    df = ds.with_dimensionless()
    u = ds.uncertainty("tau_star")
    # points flagged non-stationary or drift-biased are not steady states: left out, as in the fits
    sel = (df["nu"] > m.nu_c) & (df["shear_rate_star"] <= shear_rate_star_max) & ~flagged(df, "tau_star")
    rows = []
    for nu, g in df[sel].groupby("nu"):
        if g["shear_rate_star"].nunique() < 2:
            continue
        x = g["shear_rate_star"].to_numpy(float)
        y = g["tau_star"].to_numpy(float)
        w = 1.0 / np.maximum(u[g.index.to_numpy()], 1e-300)
        (slope, intercept), cov = np.polyfit(x, y, 1, w=w, cov="unscaled")
        kin = 2.0 / (3.0 * math.sqrt(math.pi)) * nu * J_jammed_limit(m.e_n)
        C = (slope - kin) / m.eta0_star if m.eta0_star > 0 else float("nan")
        a0 = intercept / ((nu - m.nu_c) ** (2.0 / 3.0) * m.tan_phi_ss)
        rows.append(
            {
                "nu": nu,
                "n_points": len(g),
                "shear_rate_star_max": float(x.max()),
                "slope": slope,
                "slope_err": math.sqrt(cov[0, 0]),
                "intercept": intercept,
                "intercept_err": math.sqrt(cov[1, 1]),
                "kinetic_slope": kin,
                "a0": a0,
            }
            | ({"C_eta": C} if m.eta0_star > 0 else {})
        )
    lines = pd.DataFrame(rows)
    if lines.empty:
        return lines, {"dataset": dataset_id, "n_lines": 0, "note": "fewer than two rates per nu above nu_c"}
    negative = int((lines["slope"] < 0).sum())
    summary = {
        "dataset": dataset_id,
        "n_lines": len(lines),
        "n_negative_slopes": negative,
        "columns": {
            "slope": "d tau* / d gammadot* of the weighted line through the points of one nu (gammadot* <= the limit)",
            "intercept": "tau* at gammadot* = 0 of that line: eq (40) makes it a0 (nu - nu_c)^(2/3) tan_phi_ss",
            "kinetic_slope": "the model's granular slope 2 / (3 sqrt(pi)) nu J_inf (eq (39))",
            "a0": "intercept / ((nu - nu_c)^(2/3) tan_phi_ss)",
            "C_eta": "(slope - kinetic_slope) / eta0* (lubricated data only)",
        },
        "a0_mean": float(lines["a0"].mean()),
        "a0_sd": float(lines["a0"].std(ddof=1)) if len(lines) > 1 else float("nan"),
    }
    if negative:
        summary["note"] = (
            f"{negative} of {len(lines)} slopes are negative: at these rates the rate dependence of tau* is "
            "below the scatter of the points, so this method measures the intercepts (a0), not the slopes"
        )
    if m.eta0_star > 0:
        summary.update(
            C_eta_mean=float(lines["C_eta"].mean()),
            C_eta_sd=float(lines["C_eta"].std(ddof=1)) if len(lines) > 1 else float("nan"),
        )
    return lines, summary
