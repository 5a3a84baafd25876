"""Turn a campaign's finished points into a dataset of kind ``simulated``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from granmix._errors import GranmixError

from ..data.dataset import write_dataset
from .logs import loop_time, point_progress
from .plan import campaign_status, require_undamaged
from .protocols import PREPARATION_STEPS, PROTOCOLS, WITHDRAWN_VERSIONS
from .records import VERSION6_COLUMNS, machine_time_s, point_to_record
from .rerun import rerun_comparison

if TYPE_CHECKING:
    from .protocols import StatePoint

__all__ = ["collect_dataset", "estimated_cost_s", "measured_speeds", "point_steps", "steps_done"]

#: measured on the development machine, N = 1000, one core (steps per second); used only when a
#: campaign has no finished point of the protocol to measure its own speed from
_STEPS_PER_S = {"dry": 3700.0, "lubricated": 1500.0}


def point_steps(pt: StatePoint) -> int:
    """MD steps of a whole point: preparation, transient and measurement."""
    from .protocols import measurement_plan, transient_segments

    return sum(PREPARATION_STEPS) + sum(transient_segments(pt)) + measurement_plan(pt).n_measure


def steps_done(pt: StatePoint, work: Path) -> int:
    """MD steps of ``pt`` already kept in checkpoints in its work folder (0 if none)."""
    from .protocols import measurement_plan, transient_segments

    work = Path(work)
    if not work.exists():
        return 0
    k, kt = point_progress(work)
    segs = transient_segments(pt)
    if k:
        return sum(PREPARATION_STEPS) + sum(segs) + k * measurement_plan(pt).segment_steps
    return sum(PREPARATION_STEPS) + sum(segs[:kt]) if kt else 0


def measured_speeds(done_results: list[dict]) -> list[tuple[str, float, float, float]]:
    """``(protocol, nu, log10 gammadot*, steps per second at N = 1000)`` of finished points.

    Points shorter than 30 s are left out: their start-up dominates their wall time.
    """
    from .protocols import StatePoint

    out = []
    for r in done_results:
        wall = machine_time_s(r)
        if wall < 30.0:
            continue
        pt = StatePoint(**r["point"])
        out.append(
            (pt.protocol, pt.nu, float(np.log10(pt.shear_rate_star)), point_steps(pt) / wall * pt.n_particles / 1000.0)
        )
    return out


def estimated_cost_s(
    pt: StatePoint, work: Path | None = None, speeds: list[tuple[str, float, float, float]] | None = None
) -> float:
    """Wall time (s, one core) still needed by point ``pt``.

    Parameters
    ----------
    pt : StatePoint
    work : path, optional
        The point's work folder: the steps kept in its checkpoints are not counted again.
    speeds : list, optional
        :func:`measured_speeds` of the campaign's finished points. The speed of the nearest
        one of the same protocol (in ``nu / 0.02`` and ``log10 gammadot*``) is used: in these
        runs it varies eightfold with the state (a dilute dry packing has few contacts). Without
        one, the protocol's development-machine speed :data:`_STEPS_PER_S` is used.
    """
    same = [s for s in (speeds or []) if s[0] == pt.protocol]
    if same:
        lr = float(np.log10(pt.shear_rate_star))
        speed = min(same, key=lambda s: abs(s[1] - pt.nu) / 0.02 + abs(s[2] - lr))[3]
    else:
        from .protocols import PROTOCOLS

        speed = _STEPS_PER_S["lubricated" if PROTOCOLS[pt.protocol].eta0_star > 0 else "dry"]
    left = point_steps(pt) - (steps_done(pt, work) if work is not None else 0)
    return max(left, 0) / (speed * 1000.0 / pt.n_particles)


_MATERIAL = {
    "dry": "chialvo-2012-dry",
    "lubricated": "ness-sun-2015",
    "ns2015": "ness-sun-2015",
    "ns2015-drag": "ness-sun-2015",
    "bidisperse-dry": "ness-sun-2015",
}

_COLUMNS = {
    "nu": ("-", "concentration (solid volume fraction) of the periodic box"),
    "shear_rate_star": ("-", "imposed shear rate, erate of fix deform, d = rho_p = k_n = 1"),
    "seed": ("-", "random seed of the packing"),
    "n_particles": ("-", "number of spheres"),
    "tau_star": ("-", "-P_xy (compute pressure with temp/deform), time average"),
    "tau_star_sem": ("-", "standard error of the mean, by the rule the row's sem_method names"),
    "p_star": ("-", "(P_xx + P_yy + P_zz) / 3"),
    "p_star_sem": ("-", "standard error"),
    "stress_ratio": ("-", "tau* / p*"),
    "stress_ratio_sem": ("-", "standard error"),
    "T_star": ("-", "granular temperature <|v - u(y)|^2> / 3, eq (12), lj units"),
    "T_star_sem": ("-", "standard error"),
    "T_scaled": ("-", "T / (d gammadot)^2"),
    "T_scaled_sem": ("-", "standard error"),
    "tau_star_tau_int_strain": (
        "-",
        "integrated autocorrelation time of tau*, in strain units (1 + 2 sum rho for sem_method acf; half that "
        "for blocks-1tau)",
    ),
    "sem_method": (
        "text",
        "acf: standard errors sqrt(var tau / n) with emcee's tau, checked by batch means over blocks of 5 tau; "
        "blocks-1tau: the scatter of block means one autocorrelation time long (results reduced before "
        "2026-12-18, whose series are not kept: about a quarter too small for these series)",
    ),
    "tau_star_contacts": ("-", "the contacts' part of tau* (protocol version 6; empty before)"),
    "tau_star_contacts_sem": ("-", "standard error"),
    "tau_star_lubrication": ("-", "the lubrication's part of tau*: all pair forces less the contacts (version 6)"),
    "tau_star_lubrication_sem": ("-", "standard error"),
    "tau_star_kinetic": ("-", "the kinetic part of tau*, velocities relative to the imposed flow (version 6)"),
    "tau_star_kinetic_sem": ("-", "standard error"),
    "p_star_contacts": ("-", "the contacts' part of p* (version 6)"),
    "p_star_lubrication": ("-", "the lubrication's part of p* (version 6)"),
    "p_star_kinetic": ("-", "the kinetic part of p* (version 6)"),
    "overlap_mean": ("-", "mean contact overlap a_i + a_j - r_ij over contacts and snapshots, units of d (version 6)"),
    "overlap_mean_sem": ("-", "scatter of the snapshot means over sqrt(n)"),
    "overlap_max": ("-", "largest contact overlap of all snapshots, in units of d"),
    "overlap_over_hmin_mean": ("-", "mean of delta_ij / h_min,ij: the softness of the lubricated contacts (version 6)"),
    "overlap_over_hmin_max": ("-", "largest delta_ij / h_min,ij"),
    "contacts_per_particle": ("-", "coordination number Z over the snapshots (version 6)"),
    "tau_star_n_blocks": ("-", "number of blocks in the error estimate"),
    "strain_transient": ("-", "strain discarded as transient"),
    "strain_end": ("-", "total strain at the end of the measurement"),
    "wall_time_s": ("s", "machine time of the point on one core, all its runs (resumes included)"),
    "flags": (
        "text",
        "reducer warnings, e.g. 'T_star non-stationary' (that quantity's halves disagree: not a "
        "steady state) or 'tau_star drift-biased' (the box's drift carries >= 1 % of p* as kinetic "
        "stress, see drift_stress_fraction); the fitting and validation leave flagged values out",
    ),
    "drift_stress_fraction": (
        "text",
        "lower bound on the fraction of p* that is the kinetic stress of the box's mean drift, "
        "nu U^2 / (3 p*), as a number; 'not recorded' where the run did not record the drift (version 1)",
    ),
}


def _sem_source(table: pd.DataFrame) -> str:
    """How the standard errors of the rows of ``table`` were computed (its ``sem_method`` column)."""
    rules = {
        "acf": "sqrt(var / n) with n / tau samples, tau the integrated autocorrelation time of "
        "emcee.autocorr.integrated_time, checked by batch means over blocks of at least 5 tau (granmix.dem.reduce)",
        "blocks-1tau": "the scatter of block means one autocorrelation time long (the rule before 2026-12-18; "
        "about a quarter too small for these series)",
    }
    used = [m for m in ("acf", "blocks-1tau") if m in set(table["sem_method"])]
    if len(used) == 1:
        return rules[used[0]]
    return "by row, see the column sem_method: " + "; ".join(f"{m}: {rules[m]}" for m in used)


def material_spec(proto: str) -> dict | None:
    """The dataset's material: the base preset, with the micro-parameters of a custom protocol.

    For a changed friction, ``nu_c`` follows eq (1) and ``tan_phi_ss`` the appendix formula
    (the paper: both follow from ``mu``); ``a0`` and ``C_eta`` stay the preset's (to be calibrated).
    ``None`` (no model material) where eq (1) gives ``nu_c >= 0.64`` (frictionless spheres).
    """
    from granmix.model import nu_c_from_friction, presets
    from granmix.model.friction import appendix_tan_phi_ss

    from .protocols import BASES

    base = BASES[proto]
    spec = {"preset": _MATERIAL[base]}
    p = PROTOCOLS[proto]
    m = presets.get(_MATERIAL[base])
    if proto == base and p.eta0_star == m.eta0_star:
        return spec
    spec.update(mu=p.mu, e_n=p.e_n, eta0=p.eta0_star)
    if p.mu != m.mu:
        spec["nu_c"] = nu_c_from_friction(p.mu)
        if not spec["nu_c"] < 0.64:  # Table 2's correlation length diverges at 0.64: the model has no such material
            return None
        spec["tan_phi_ss"] = appendix_tan_phi_ss(m.with_params(mu=p.mu, e_n=p.e_n, nu_c=spec["nu_c"]))
    return spec


def _withdrawn_runs(folder) -> list:
    """Results moved to ``folder/withdrawn/`` because their protocol version was withdrawn.

    They are kept (not shipped as points) so that the record says what was run, why it does
    not count, and what machine time it cost.
    """
    out = []
    for f in sorted((Path(folder) / "withdrawn").glob("*.json")):
        r = json.loads(f.read_text())
        v = r["point"].get("protocol_version", 1)
        out.append(
            {
                "key": r["key"],
                "protocol_version": v,
                "input_sha256_16": r.get("input_sha256_16"),
                "wall_time_s": round(machine_time_s(r), 1),
                "reason": WITHDRAWN_VERSIONS.get(v, "withdrawn by hand; see the campaign's history"),
            }
        )
    return out


def _status_of_protocol(folder, protocol: str | None, dt_fraction: float | None = None) -> dict:
    """``campaign_status`` restricted to the points of ``protocol`` (all points if ``None``) and, if
    given, of one time step ``dt_fraction``.
    """
    st = campaign_status(folder)
    require_undamaged(st)
    if dt_fraction is not None:
        st = dict(
            st,
            points=[p for p in st["points"] if p.dt_fraction == dt_fraction],
            done=[r for r in st["done"] if r["point"].get("dt_fraction", 0.02) == dt_fraction],
            failed=[r for r in st["failed"] if r["point"].get("dt_fraction", 0.02) == dt_fraction],
            pending=[p for p in st["pending"] if p.dt_fraction == dt_fraction],
        )
    if protocol is None:
        return st
    if protocol not in {p.protocol for p in st["points"]}:
        raise GranmixError(
            f"{folder}: the plan has no points of protocol {protocol!r}; it has "
            f"{', '.join(sorted({p.protocol for p in st['points']}))}"
        )
    keep = lambda r: r["point"]["protocol"] == protocol  # noqa: E731
    return dict(
        st,
        points=[p for p in st["points"] if p.protocol == protocol],
        done=[r for r in st["done"] if keep(r)],
        failed=[r for r in st["failed"] if keep(r)],
        pending=[p for p in st["pending"] if p.protocol == protocol],
    )


def collect_dataset(
    folder: str | Path,
    *,
    dataset_id: str,
    out_root: Path,
    protocol: str | None = None,
    extra_metadata: dict | None = None,
    dt_fraction: float | None = None,
    time_step_column: bool = False,
) -> Path:
    """Write the finished points of a campaign (of one ``protocol``, if the plan has several) as a dataset.

    ``extra_metadata`` is merged into the metadata (its ``provenance`` into the provenance): for
    example the acceptance checks of a suspension reference, or what a dataset supersedes.
    ``dt_fraction`` keeps only the points of that time step (a campaign that checks the time step
    runs one state at several). The ``dt_fraction`` column is written where the time step varies,
    or with ``time_step_column`` (a dataset to be merged with others where it does).
    """
    st = _status_of_protocol(folder, protocol, dt_fraction)
    done = st["done"]
    if not done:
        raise GranmixError(
            f"{folder}: no finished points to collect" + (f" of protocol {protocol!r}" if protocol else "")
        )
    protos = {r["point"]["protocol"] for r in done}
    if len(protos) != 1:
        raise GranmixError(
            f"{folder}: points of several protocols {sorted(protos)}; collect one protocol per dataset (--protocol)"
        )
    proto = protos.pop()
    rows, unresolved = [], []
    for r in done:
        rec = point_to_record(r)
        # a mean within two standard errors of zero (or below it) is not a measured stress: it is
        # reported as an upper bound in the provenance, not as a point on a log axis
        if not rec["tau_star"] > 2.0 * rec["tau_star_sem"]:
            unresolved.append(
                {
                    "key": r["key"],
                    "nu": rec["nu"],
                    "shear_rate_star": rec["shear_rate_star"],
                    "tau_star": rec["tau_star"],
                    "tau_star_sem": rec["tau_star_sem"],
                    "tau_star_upper_bound_2se": max(rec["tau_star"], 0.0) + 2.0 * rec["tau_star_sem"],
                }
            )
            continue
        rows.append(rec)
    df = pd.DataFrame(rows).sort_values(["nu", "shear_rate_star", "seed", "dt_fraction"]).reset_index(drop=True)
    df["flags"] = df["flags"].fillna("")
    several_dt = df["dt_fraction"].nunique() > 1 or time_step_column  # runs of one state at other time steps
    df["T_scaled"] = df["T_star"] / df["shear_rate_star"] ** 2
    df["T_scaled_sem"] = df["T_star_sem"] / df["shear_rate_star"] ** 2
    # a column of protocol version 6 that only some rows recorded (a re-run in progress) is left out
    # until every row has it, and the provenance says so: never an empty or made-up cell
    partial = [k for k in VERSION6_COLUMNS if k in df and df[k].isna().any()]
    partial_counts = {k: df[k].notna().sum() for k in partial}
    df = df.drop(columns=partial)
    cols = {k: {"unit": u, "description": d} for k, (u, d) in _COLUMNS.items() if k in df or k not in VERSION6_COLUMNS}
    if several_dt:
        cols = dict(
            list(cols.items())[:4]
            + [
                (
                    "dt_fraction",
                    {
                        "unit": "-",
                        "description": (
                            "time step as a fraction of the contact time t_c; runs of one state with another time step "
                            "are independent runs (their packings differ)"
                        ),
                    },
                )
            ]
            + list(cols.items())[4:]
        )
    seeds = []
    for (nu, rate), g in df.groupby(["nu", "shear_rate_star"]):
        if len(g) > 1:  # independent packings: is their scatter what the block-average errors say?
            x, e = g["tau_star"].to_numpy(), g["tau_star_sem"].to_numpy()
            w = 1.0 / e**2
            m = float(np.sum(w * x) / np.sum(w))
            seeds.append(
                {
                    "nu": float(nu),
                    "shear_rate_star": float(rate),
                    "seeds": g["seed"].astype(int).tolist(),
                    "tau_star": x.tolist(),
                    "tau_star_sem": e.tolist(),
                    "reduced_chi2": float(np.sum(w * (x - m) ** 2) / (len(g) - 1)),
                    # a flagged seed is not steady: its disagreement with the others is
                    # expected, and only the unflagged seeds enter the fit
                    "flags": g["flags"].astype(str).tolist(),
                }
            )
    r0 = done[0]
    p = PROTOCOLS[proto]
    speeds = measured_speeds(done)
    failed = [
        {
            "key": r["key"],
            "nu": r["point"]["nu"],
            "shear_rate_star": r["point"]["shear_rate_star"],
            "seed": r["point"]["seed"],
            "reason": r.get("reason"),
        }
        for r in st["failed"]
    ]
    withdrawn = _withdrawn_runs(folder)
    meta: dict[str, Any] = {
        "id": dataset_id,
        "title": f"granmix reproduction DEM, protocol '{proto}' ({p.reference}): tau*, p*, T vs nu and gammadot*",
        "kind": "simulated",
        "citation": {
            "authors": "granmix contributors",
            "year": 2026,
            "title": f"Reproduction DEM runs with LAMMPS: {p.reference}",
            "journal": "this repository",
            "note": "OUR data, made by following the authors' protocol; NOT the points of the cited paper",
        },
        "source": f"protocol '{proto}' of granmix.dem.protocols ({p.reference})",
        "material": material_spec(proto),
        "material_note": "micro-parameters of the preset (mu, e_n, eta0*) are those of the runs; nu_c, tan_phi_ss, a0 "
        "and C_eta are the paper's and are what a calibration tests against these data",
        "columns": cols,
        "dimensionless": {
            "tau_star": "tau d / k_n",
            "shear_rate_star": "gammadot d sqrt(rho_p d / k_n)",
            "units": "LAMMPS units lj with d (smallest/mean diameter) = rho_p = k_n = 1",
        },
        "uncertainty": {
            q: {
                "column": f"{q}_sem",
                "seed_scale": q,
                "kind": "standard uncertainty of what a new seed gives: the column (the standard error of the "
                "mean of one trajectory) times the seed-to-seed factor of granmix/data/dem_seed_scale.json",
                "source": _sem_source(df) + "; the factor is measured on every shipped condition run at two or "
                "more seeds (granmix.analysis.seeds.seed_error_scale), 1 where the seeds agree with the column",
            }
            for q in ("tau_star", "p_star", "stress_ratio", "T_star", "T_scaled")
        },
        "licence": "CC-BY-4.0 (granmix reproduction data)",
        "provenance": {
            "engine": r0["lammps_version"],
            "protocol": p.as_dict(),
            "host": r0["host"],
            "platform": r0["platform"],
            "points": {
                r["key"]: {
                    "input_sha256_16": r["input_sha256_16"],
                    "seed": r["point"]["seed"],
                    "n_particles": r["point"]["n_particles"],
                    "strain_window": r["strain_window"],
                    "dt": r["dt"],
                    "steps_measured": r["steps_measured"],
                    "n_blocks_tau": r["tau_star_n_blocks"],
                    "wall_time_s": round(machine_time_s(r), 1),
                    "warnings": r.get("warnings", []),
                }
                for r in done
            },
            "failed_points": failed,
            "unresolved_points": unresolved,
            "seed_consistency": seeds,
            "pending_points": [
                {
                    "key": pt.key,
                    "nu": pt.nu,
                    "shear_rate_star": pt.shear_rate_star,
                    "seed": pt.seed,
                    "reason": "not run yet (machine time); resume with granmix dem run",
                    # the whole point, from committed results only (a checkpoint of a run in progress is
                    # not in the repository: counting it would make the dataset depend on this machine)
                    "estimated_core_hours": round(estimated_cost_s(pt, None, speeds) / 3600, 2),
                }
                for pt in st["pending"]
            ],
            "withdrawn_runs": withdrawn,
            "machine_time_withdrawn_core_hours": round(sum(w["wall_time_s"] for w in withdrawn) / 3600, 3),
            "machine_time_core_hours": round(
                sum(max(machine_time_s(r), loop_time(Path(folder) / "work" / r["key"])) for r in done) / 3600, 3
            ),
        },
    }
    if partial_counts:
        meta["provenance"]["columns_left_out"] = {
            k: f"recorded by {int(n)} of {len(df)} rows (protocol version 6); shipped once every row has it"
            for k, n in partial_counts.items()
        }
    rerun = rerun_comparison(folder, {r["key"] for r in done} | {pt.key for pt in st["pending"]})
    if rerun is not None:
        newer = set(st["superseded"])
        by_rerun = [r for r in done if r["key"] in newer]
        rerun["rows_by_rerun"] = len(by_rerun)
        rerun["machine_time_core_hours"] = round(sum(machine_time_s(r) for r in by_rerun) / 3600, 3)
        rerun["note"] = (
            f"the points of this dataset that the re-run {rerun['rerun']} (protocol version 6) has finished are its "
            "results, the others the original's; each row's sem_method names its error rule. 'states' compares the "
            "two runs of each re-run state (granmix.dem.checks.compare_reruns)"
        )
        meta["provenance"]["rerun"] = rerun
    if protocol is not None:  # a campaign of several protocols: only this one's withdrawn runs
        meta["provenance"]["withdrawn_runs"] = [w for w in withdrawn if w["key"].startswith(f"{proto}_")]
    for k, v in (extra_metadata or {}).items():
        if k == "provenance":
            meta["provenance"].update(v)
        else:
            meta[k] = v
    return write_dataset(Path(out_root) / dataset_id, meta, df)
