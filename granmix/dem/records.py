"""DEM results as dataset rows: the record of a finished point, its flags and its machine time."""

from __future__ import annotations


__all__ = ["machine_time_s", "point_to_record"]


def _flag(warning: str) -> str:
    """Short flag for a reducer warning: '<q> non-stationary' or '<q> few blocks'."""
    name = warning.split(":")[0].split(" ")[0]
    return f"{name} non-stationary" if "non-stationary" in warning else f"{name} few blocks"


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
    row["tau_star_n_blocks"] = res["tau_star_n_blocks"]
    row["strain_transient"] = res["strain_window"][0]
    row["strain_end"] = res["strain_window"][1]
    row["wall_time_s"] = machine_time_s(res)
    row["flags"] = "; ".join(sorted({_flag(w) for w in res.get("warnings", [])}))
    row["input_sha256_16"] = res["input_sha256_16"]
    return row
