"""Boyer's own frame: the friction ``mu = tau / P_p`` against the viscous number ``J = eta0 gammadot / P_p``.

Boyer, Guazzelli & Pouliquen (2011) put dense suspensions on one curve,
``mu(J) = mu1 + (mu2 - mu1) / (1 + I0 / J) + J + 5/2 phi_m J^(1/2)``, measured at imposed particle
pressure. The saturated DEM reference is put in the same frame with its own stresses
(``mu = tau* / p*``, ``J = eta0* gammadot* / p*``), and the model with its granular normal stress
``sigma_g = sigma_qs + sigma_col`` (eqs (15), (17), (20)) as the particle pressure:
``mu = tau / sigma_g``, ``J = eta0 gammadot / sigma_g``. Each is scored against the law at its own
``J`` (RMS and bias of ``log10 mu``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from granmix.data.laws import BOYER_2011, boyer_mu_of_Iv

if TYPE_CHECKING:
    from granmix.model.material import Material

__all__ = ["reference_in_boyer_frame", "model_in_boyer_frame", "score_against_boyer_law"]


def reference_in_boyer_frame(frame: pd.DataFrame) -> pd.DataFrame:
    """The steady points of a :func:`granmix.analysis.suspension.suspension_frame` as ``(J, mu)``."""
    f = frame[frame["steady"]].copy()
    tau = f["eta_r"] * f["eta0_star"] * f["shear_rate_star"]
    f["mu"] = tau / f["p_star"]
    f["J"] = f["eta0_star"] * f["shear_rate_star"] / f["p_star"]
    return f[(f["p_star"] > 0) & np.isfinite(f["mu"])]


def model_in_boyer_frame(material: Material, states: pd.DataFrame) -> pd.DataFrame:
    """The model at the reference's own states (``nu``, ``eta0_star``, ``shear_rate_star`` per row), as
    ``(J, mu)`` with its particle pressure the granular normal stress ``sigma_qs + sigma_col``.
    """
    from granmix.model import steady_shear_star

    rows = []
    for st in states.itertuples():
        m = material.with_params(eta0=st.eta0_star)
        r = steady_shear_star(m, np.array([st.nu]), np.array([st.shear_rate_star]))
        sigma_g = float(np.ravel(r.sigma_qs + r.sigma_col)[0])
        rows.append(
            {
                "nu": st.nu,
                "eta0_star": st.eta0_star,
                "shear_rate_star": st.shear_rate_star,
                "mu": float(np.ravel(r.tau)[0]) / sigma_g,
                "J": m.eta0 * float(np.ravel(r.shear_rate)[0]) / sigma_g,
            }
        )
    return pd.DataFrame(rows)


def score_against_boyer_law(points: pd.DataFrame, what: str) -> dict:
    """RMS and bias of ``log10(mu / mu_Boyer(J))`` over ``points`` (with ``J`` and ``mu`` columns)."""
    c = BOYER_2011
    law = boyer_mu_of_Iv(points["J"].to_numpy(float), c["mu1"], c["mu2"], c["I0"], c["phi_m"])
    r = np.log10(points["mu"].to_numpy(float) / law)
    return {
        "what": what,
        "n_points": int(r.size),
        "rmse_log10_mu": float(np.sqrt(np.mean(r**2))) if r.size else float("nan"),
        "bias_log10_mu": float(np.mean(r)) if r.size else float("nan"),
        "J_range": [float(points["J"].min()), float(points["J"].max())] if r.size else None,
    }
