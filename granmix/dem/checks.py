"""A re-run of a DEM campaign against the runs it replaces: the same states, point by point.

(The checks of numerical settings and of the seeds' scatter are analyses of what the runs say:
:mod:`granmix.analysis.seeds`.)
"""

from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["compare_reruns", "RERUN_STATE"]

#: the columns that name a state of a re-run campaign
RERUN_STATE = ["nu", "shear_rate_star", "seed"]


def compare_reruns(new: pd.DataFrame, old: pd.DataFrame, on: list[str] | None = None) -> dict:
    """A campaign run again (another protocol version: another deck and error rule) against the original.

    Per state both tables hold (matched on the columns ``on``, by default :data:`RERUN_STATE`
    ``(nu, shear_rate_star, seed)``; a campaign of several protocols or time steps matches on the
    point's ``key``): the new over the old standard error
    of ``tau*`` and ``p*``, and the shift of the mean in units of the combined error (the two are
    independent trajectories of one state, so with honest errors its RMS is about 1).

    Returns ``{"states": [...], "median_sem_ratio": {q: ...}, "n": ...}``; a state flagged
    non-stationary in either run is listed but left out of the medians.
    """
    on = list(on or RERUN_STATE)
    state = on + [c for c in RERUN_STATE if c not in on]
    m = new.merge(old[[c for c in old.columns if c not in state or c in on]], on=on, suffixes=("_new", "_old"))
    rows = []
    ratios: dict[str, list[float]] = {"tau_star": [], "p_star": []}
    for r in m.to_dict("records"):
        steady = not any(
            f"{q} non-stationary" in str(r[f"flags_{w}"] or "") for q in ("tau_star", "p_star") for w in ("new", "old")
        )
        row = {k: r[k] for k in state}
        for q in ("tau_star", "p_star"):
            ratio = r[f"{q}_sem_new"] / r[f"{q}_sem_old"]
            z = (r[f"{q}_new"] - r[f"{q}_old"]) / float(np.hypot(r[f"{q}_sem_new"], r[f"{q}_sem_old"]))
            row.update({f"{q}_sem_ratio": float(ratio), f"{q}_shift_z": float(z)})
            if steady:
                ratios[q].append(float(ratio))
        row["steady_in_both"] = steady
        # a deck whose dynamics did not change (version 5 to 6 adds outputs only) repeats the trajectory
        # bit for bit: the two means are one measurement, and their shift says nothing about the errors
        row["same_trajectory"] = all(r[f"{q}_new"] == r[f"{q}_old"] for q in ("tau_star", "p_star"))
        rows.append(row)
    independent = [r for r in rows if r["steady_in_both"] and not r["same_trajectory"]]
    return {
        "states": rows,
        "n": len(rows),
        "n_steady_in_both": sum(r["steady_in_both"] for r in rows),
        "n_independent": len(independent),
        "median_sem_ratio": {q: float(np.median(v)) if v else None for q, v in ratios.items()},
        "rms_shift_z": {
            q: float(np.sqrt(np.mean([r[f"{q}_shift_z"] ** 2 for r in independent]))) if independent else None
            for q in ("tau_star", "p_star")
        },
        "note": "ratio: standard error of the version 6 re-run (current rule) over that of the "
        "original run (old rule); shift_z: (new - old) / hypot(sem_new, sem_old); its RMS is over the states "
        "whose two runs are independent trajectories (with honest errors about 1), not those that repeated "
        "the original's trajectory exactly (same_trajectory: one series reduced by two rules)",
    }
