"""Our reproduction DEM against other authors' tables of the same material."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from granmix._errors import GranmixError
from granmix.data.dataset import flagged

if TYPE_CHECKING:
    from granmix.data.dataset import Dataset

__all__ = ["compare_with_table"]


def compare_with_table(
    dem: Dataset,
    table: Dataset,
    *,
    shear_rate_star: float = 1e-4,
    nu_min: float = 0.50,
    nu_max: float = 0.57,
) -> pd.DataFrame:
    """``tau*`` and ``T / (d gammadot)^2`` of a ``simulated`` dataset over a ``tabulated`` one, at equal ``nu``.

    Only concentrations present in both (to 1e-6) and unflagged in ours; several seeds of ours
    are averaged, repeated rows of the table too. The ratios' errors are ours alone: the table
    states none. Raises ``ValueError`` if the materials differ in ``mu`` or ``e_n``.
    """
    for k in ("mu", "e_n"):
        a, b = dem.micro_parameter(k), table.micro_parameter(k)
        if abs(a - b) > 1e-9:
            raise GranmixError(
                f"{dem.id} and {table.id} are different materials ({k} = {a:g} and {b:g}): no like-for-like comparison"
            )
    d = dem.table
    d = d[np.isclose(d["shear_rate_star"], shear_rate_star) & ~flagged(d, "tau_star")]
    t = table.table[np.isclose(table.table["shear_rate_star"], shear_rate_star)]
    rows = []
    for nu in sorted(set(np.round(d["nu"], 6)) & set(np.round(t["nu"], 6))):
        if not nu_min - 1e-9 <= nu <= nu_max + 1e-9:
            continue
        g, h = d[np.isclose(d["nu"], nu)], t[np.isclose(t["nu"], nu)]
        tau, tau_sem = g["tau_star"].mean(), np.sqrt(np.sum(g["tau_star_sem"] ** 2)) / len(g)
        T, T_sem = g["T_scaled"].mean(), np.sqrt(np.sum(g["T_scaled_sem"] ** 2)) / len(g)
        tau_t, T_t = h["tau_star"].mean(), h["T_scaled"].mean()
        rows.append(
            {
                "nu": nu,
                "tau_star_dem": tau,
                "tau_star_dem_sem": tau_sem,
                "tau_star_table": tau_t,
                "tau_ratio": tau / tau_t,
                "tau_ratio_sem": tau_sem / tau_t,
                "T_scaled_dem": T,
                "T_scaled_dem_sem": T_sem,
                "T_scaled_table": T_t,
                "T_ratio": T / T_t,
                "T_ratio_sem": T_sem / T_t,
                "n_seeds": len(g),
                "n_table_rows": len(h),
            }
        )
    return pd.DataFrame(rows)
