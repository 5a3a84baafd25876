"""Published laws with stated constants, turned into datasets of kind ``published-law``.

Boyer, Guazzelli & Pouliquen (2011), Phys. Rev. Lett. 107, 188301: dense
non-Brownian suspensions under imposed particle pressure (constants as in
``docs/data-plan.md``)::

    Iv       = eta_f gammadot / P_p
    mu(Iv)   = mu1 + (mu2 - mu1) / (1 + I0 / Iv) + Iv + (5/2) phi_m Iv^(1/2)
    phi(Iv)  = phi_m / (1 + Iv^(1/2))
    eta_s    = tau / (eta_f gammadot) = 1 + (5/2) phi / (1 - phi / phi_m) + mu_c(phi) (phi / (phi_m - phi))^2
    mu_c     = mu1 + (mu2 - mu1) / (1 + I0 phi^2 / (phi_m - phi)^2)
    eta_n    = (phi / (phi_m - phi))^2

``mu1 = 0.32 +- 0.03``, ``mu2 = 0.7``, ``I0 = 0.005``, ``phi_m = 0.585 +- 0.002``.
The uncertainty of ``eta_s`` is propagated to first order from the two
stated uncertainties (independent): ``sigma^2 = (d eta_s/d phi_m 0.002)^2 +
(d eta_s/d mu1 0.03)^2``, derivatives analytic.  Near ``phi_m`` the law is
strongly non-linear in ``phi_m``; the table also carries the envelope
``eta_s(phi_m -+ 0.002, mu1 -+ 0.03)`` so a user can see where the linear
error is too optimistic.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["BOYER_2011", "boyer_relative_viscosity", "boyer_mu_of_Iv", "boyer_phi_of_Iv", "boyer_table"]

BOYER_2011 = {"mu1": 0.32, "mu1_err": 0.03, "mu2": 0.7, "I0": 0.005, "phi_m": 0.585, "phi_m_err": 0.002}


def boyer_mu_of_Iv(
    Iv: ArrayLike, mu1: float = 0.32, mu2: float = 0.7, I0: float = 0.005, phi_m: float = 0.585
) -> np.ndarray:
    """Friction law ``mu(Iv)``."""
    Iv = np.asarray(Iv, dtype=float)
    return mu1 + (mu2 - mu1) / (1.0 + I0 / Iv) + Iv + 2.5 * phi_m * np.sqrt(Iv)


def boyer_phi_of_Iv(Iv: ArrayLike, phi_m: float = 0.585) -> np.ndarray:
    """Volume fraction law ``phi(Iv) = phi_m / (1 + Iv^1/2)``."""
    return phi_m / (1.0 + np.sqrt(np.asarray(Iv, dtype=float)))


def boyer_relative_viscosity(
    phi: ArrayLike, mu1: float = 0.32, mu2: float = 0.7, I0: float = 0.005, phi_m: float = 0.585
) -> np.ndarray:
    """Shear viscosity ``eta_s(phi) = tau / (eta_f gammadot)`` at constant volume fraction."""
    phi = np.asarray(phi, dtype=float)
    q = phi / (phi_m - phi)
    mu_c = mu1 + (mu2 - mu1) / (1.0 + I0 * q * q)
    return 1.0 + 2.5 * phi / (1.0 - phi / phi_m) + mu_c * q * q


def _derivatives(phi, mu1, mu2, I0, phi_m):
    """Analytic ``d eta_s / d phi_m`` and ``d eta_s / d mu1``."""
    D = phi_m - phi
    q = phi / D
    dq = -phi / D**2  # dq/dphi_m
    s = 1.0 + I0 * q * q
    mu_c = mu1 + (mu2 - mu1) / s
    dmu_c = -(mu2 - mu1) * 2.0 * I0 * q * dq / s**2
    # 2.5 phi / (1 - phi/phi_m) = 2.5 phi phi_m / (phi_m - phi)
    dein = 2.5 * phi * (D - phi_m) / D**2
    d_phim = dein + dmu_c * q * q + mu_c * 2.0 * q * dq
    d_mu1 = (1.0 - 1.0 / s) * q * q
    return d_phim, d_mu1


def boyer_table(phi: ArrayLike | None = None) -> pd.DataFrame:
    """The law on a grid of ``phi`` (default 0.30..0.58 by 0.01) as a DataFrame."""
    import pandas as pd

    c = BOYER_2011
    if phi is None:
        phi = np.round(np.arange(0.30, 0.5801, 0.01), 4)
    eta = boyer_relative_viscosity(phi, c["mu1"], c["mu2"], c["I0"], c["phi_m"])
    d_phim, d_mu1 = _derivatives(phi, c["mu1"], c["mu2"], c["I0"], c["phi_m"])
    err = np.hypot(d_phim * c["phi_m_err"], d_mu1 * c["mu1_err"])
    lo = boyer_relative_viscosity(phi, c["mu1"] - c["mu1_err"], c["mu2"], c["I0"], c["phi_m"] + c["phi_m_err"])
    hi = boyer_relative_viscosity(phi, c["mu1"] + c["mu1_err"], c["mu2"], c["I0"], c["phi_m"] - c["phi_m_err"])
    Iv = (c["phi_m"] / phi - 1.0) ** 2  # inverse of phi(Iv)
    return pd.DataFrame(
        {
            "nu": phi,
            "relative_viscosity": eta,
            "relative_viscosity_err": err,
            "relative_viscosity_low": lo,
            "relative_viscosity_high": hi,
            "viscous_number": Iv,
            "friction_coefficient": boyer_mu_of_Iv(Iv, c["mu1"], c["mu2"], c["I0"], c["phi_m"]),
            "normal_viscosity": (phi / (c["phi_m"] - phi)) ** 2,
        }
    )


def boyer_metadata() -> dict:
    """Metadata of the ``boyer-2011-law`` dataset: the law, its constants and where they are stated."""
    cols = {
        "nu": {"unit": "-", "description": "particle volume fraction phi"},
        "relative_viscosity": {"unit": "-", "description": "eta_s(phi) = tau / (eta_f gammadot), constant volume"},
        "relative_viscosity_err": {
            "unit": "-",
            "description": "1-sigma, first-order propagation of phi_m +- 0.002 and mu1 +- 0.03",
        },
        "relative_viscosity_low": {"unit": "-", "description": "eta_s with phi_m + 0.002, mu1 - 0.03 (lower envelope)"},
        "relative_viscosity_high": {
            "unit": "-",
            "description": "eta_s with phi_m - 0.002, mu1 + 0.03 (upper envelope)",
        },
        "viscous_number": {"unit": "-", "description": "Iv at which phi(Iv) = phi: (phi_m / phi - 1)^2"},
        "friction_coefficient": {"unit": "-", "description": "mu(Iv) at that Iv"},
        "normal_viscosity": {"unit": "-", "description": "eta_n = P_p / (eta_f gammadot) = (phi / (phi_m - phi))^2"},
    }
    return {
        "id": "boyer-2011-law",
        "title": "Rheology of dense non-Brownian suspensions: the mu(Iv), phi(Iv) law at constant volume",
        "kind": "published-law",
        "citation": {
            "authors": "Boyer F., Guazzelli E., Pouliquen O.",
            "year": 2011,
            "title": "Unifying suspension and granular rheology",
            "journal": "Phys. Rev. Lett. 107, 188301",
            "doi": "10.1103/PhysRevLett.107.188301",
        },
        "source": "closed-form law and constants as stated in the paper (mu1 = 0.32 +- 0.03 measured; mu2 = 0.7, "
        "I0 = 0.005 from earlier literature; phi_m = 0.585 +- 0.002); evaluated by granmix.data.laws",
        "material": None,
        "material_note": "PMMA 1.10 mm and PS 0.58 mm spheres in viscous fluids, imposed particle pressure. The law "
        "is compared with the model's Newtonian limit, tau / (eta0 gammadot) -> F_eta(nu) as St -> 0.",
        "columns": cols,
        "dimensionless": {"relative_viscosity": "tau / (eta_f gammadot)", "viscous_number": "eta_f gammadot / P_p"},
        "uncertainty": {
            "relative_viscosity": {
                "column": "relative_viscosity_err",
                "kind": "1-sigma, propagated",
                "source": "first-order propagation of the stated phi_m and mu1 errors",
            }
        },
        "licence": "the law's constants are facts from the cited paper; this table: CC0",
        "provenance": {
            "generator": "granmix.data.laws.boyer_table",
            "grid": "phi = 0.30 .. 0.58, step 0.01",
            "constants": BOYER_2011,
        },
        "note": "Experimental reference for the Newtonian (viscous) regime, standing in for the experiments of "
        "Fall et al. (2010) until digitised points of them exist.",
    }
