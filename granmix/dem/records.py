"""DEM results as dataset rows: the record of a finished point, its flags and its machine time."""

from __future__ import annotations

__all__ = [
    "machine_time_s",
    "point_to_record",
    "drift_stress_fraction",
    "drift_flags",
    "DRIFT_LIMIT",
    "VERSION6_COLUMNS",
]

#: what a protocol version 6 result adds to its dataset row (absent before)
VERSION6_COLUMNS = (
    "tau_star_contacts",
    "tau_star_contacts_sem",
    "tau_star_lubrication",
    "tau_star_lubrication_sem",
    "tau_star_kinetic",
    "tau_star_kinetic_sem",
    "p_star_contacts",
    "p_star_lubrication",
    "p_star_kinetic",
    "overlap_mean",
    "overlap_mean_sem",
    "overlap_max",
    "overlap_over_hmin_mean",
    "overlap_over_hmin_max",
    "contacts_per_particle",
)

#: a point whose box drift carries at least this fraction of ``p*`` as kinetic stress is flagged
DRIFT_LIMIT = 0.01


def _flag(warning: str) -> str:
    """Short flag for a reducer warning: '<q> non-stationary' or '<q> few blocks'."""
    name = warning.split(":")[0].split(" ")[0]
    return f"{name} non-stationary" if "non-stationary" in warning else f"{name} few blocks"


def drift_stress_fraction(res: dict) -> float | None:
    """Lower bound on the fraction of ``p*`` that is the kinetic stress of the box's drift.

    ``compute pressure`` with ``temp/deform`` subtracts the imposed shear profile, not a drift of
    the whole box: a mean peculiar velocity ``U`` adds ``rho_p nu <U_x^2>`` to ``P_xx`` (so at least
    ``nu U^2 / 3`` to ``p*`` in units ``d = rho_p = k_n = 1``, with ``U`` the recorded mean drift
    speed, ``<U^2> >= <|U|>^2``) and ``rho_p nu <U_x U_y>`` to ``P_xy``. The drift comes from the
    checkpoints of protocol versions up to 4 (``docs/dem.md``, "The drift at segment boundaries");
    ``None`` for results that do not record it (version 1).
    """
    u = res.get("drift_speed_mean")
    if u is None or not res.get("p_star"):
        return None
    return float(res["point"]["nu"]) * float(u) ** 2 / 3.0 / abs(float(res["p_star"]))


def drift_flags(res: dict) -> list[str]:
    """``tau_star``, ``p_star`` and ``stress_ratio`` flagged ``drift-biased`` when the drift carries at
    least :data:`DRIFT_LIMIT` of ``p*`` (:func:`drift_stress_fraction`); ``T_star`` is measured about
    the drift from version 2 and is not flagged.
    """
    f = drift_stress_fraction(res)
    if f is None or f < DRIFT_LIMIT:
        return []
    return [f"{q} drift-biased" for q in ("p_star", "stress_ratio", "tau_star")]


def machine_time_s(res: dict) -> float:
    """Core-seconds a point took: its recorded wall time, or the sum of its LAMMPS loop times if larger.

    The wall time of runs before a stop is carried over in ``wall_time_previous_s.txt`` when the
    runner sees LAMMPS stop; if the runner itself was killed first it is lost, but the loop time
    of every finished segment stays in the logs (a lower bound: set-up and the unfinished
    segment of a stopped run are not in it).
    """
    return max(float(res.get("wall_time_s") or 0.0), float(res.get("lammps_loop_time_s") or 0.0))


def point_to_record(res: dict) -> dict:
    """Flatten a result into one row of the simulated dataset."""
    p = res["point"]
    row = {
        "nu": p["nu"],
        "shear_rate_star": p["shear_rate_star"],
        "seed": p["seed"],
        "n_particles": p["n_particles"],
        "dt_fraction": p.get("dt_fraction", 0.02),
    }
    for q in ("tau_star", "p_star", "stress_ratio", "T_star"):
        row[q] = res[q]
        row[f"{q}_sem"] = res[f"{q}_sem"]
    row["tau_star_tau_int_strain"] = res["tau_star_tau_int_strain"]
    # which standard errors: "acf" (sqrt(var tau / n), emcee's tau, checked by blocks of 5 tau) from
    # 2026-12-18 on; "blocks-1tau" before (block means of one autocorrelation time: about a quarter too small)
    row["sem_method"] = "acf" if res.get("sem_method") else "blocks-1tau"
    for q in VERSION6_COLUMNS:  # the stress by channel and the overlaps (protocol version 6)
        if res.get(q) is not None:  # a dry run has no h_min: no ratio, rather than an empty cell
            row[q] = res[q]
    row["tau_star_n_blocks"] = res["tau_star_n_blocks"]
    row["strain_transient"] = res["strain_window"][0]
    row["strain_end"] = res["strain_window"][1]
    row["wall_time_s"] = machine_time_s(res)
    row["flags"] = "; ".join(sorted({_flag(w) for w in res.get("warnings", [])} | set(drift_flags(res))))
    frac = drift_stress_fraction(res)
    row["drift_stress_fraction"] = "not recorded" if frac is None else f"{frac:.3g}"
    row["input_sha256_16"] = res["input_sha256_16"]
    return row
