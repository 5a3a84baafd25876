"""Paired runs: the liquid's own stress as the difference of a lubricated run and its dry partner.

Above ``nu_c`` the model gives ``tau_lub - tau_dry = C_eta eta0 gammadot`` exactly (eq (36):
the quasi-static stress does not depend on the liquid, and ``tau_col = g2 gammadot`` does not
depend on ``T`` there), so the difference of a lubricated point and a dry point on the same
packing measures ``C_eta`` directly, free of the plateau that hides it in ``tau*`` itself.

A pair is a lubricated point and a point of the dry partner protocol with the same ``nu``,
``gammadot*``, seed, particle number, strains and time step: the same packing, the same
preparation, and a run that differs only by the liquid. The difference's standard error is
``hypot(sem_lub, sem_dry)`` (independent time series after the transient).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from granmix._errors import GranmixError

from ..data.dataset import write_dataset
from .collect import material_spec
from .plan import campaign_status, require_undamaged
from .protocols import PROTOCOLS
from .records import drift_flags, machine_time_s

__all__ = ["pair_results", "collect_paired_dataset", "PAIR_FIELDS"]

#: the StatePoint fields two runs must share to be partners (all but the protocol)
PAIR_FIELDS = (
    "nu",
    "shear_rate_star",
    "seed",
    "n_particles",
    "transient_strain",
    "measure_strain",
    "samples_per_strain",
    "dt_fraction",
    "protocol_version",
)


#: protocol versions whose dry deck is the same: version 7 changes only the name of the lubrication
#: style (the corrected ``lubricate/poly/sheared``), so a dry run at 6 is the partner of a lubricated
#: run at 7 on the same packing (``tests/dem/test_rerun.py`` checks that the two dry decks are identical)
SAME_DRY_DECK = {7: 6}


def _pair_key(point: dict) -> tuple:
    return tuple(SAME_DRY_DECK.get(point[f], point[f]) if f == "protocol_version" else point[f] for f in PAIR_FIELDS)


def pair_results(folder: str | Path, lubricated: str, dry: str) -> list[tuple[dict, dict]]:
    """``[(lub_result, dry_result), ...]`` of the finished pairs of the two protocols in ``folder``.

    Partners share :data:`PAIR_FIELDS`, the protocol version among them: one deck for both runs.
    In a campaign with a re-run (:mod:`granmix.dem.rerun`) a state is paired by its re-run results
    where both runs of the pair are re-run, and by its original results until then.
    """
    st = campaign_status(folder)
    require_undamaged(st)
    own = campaign_status(folder, follow_rerun=False)["done"] if st["superseded"] else st["done"]

    def partners(results):
        return {_pair_key(r["point"]): r for r in results if r["point"]["protocol"] == dry}

    newest, original = partners(st["done"]), partners(own)
    own_by_key = {r["key"]: r for r in own}
    pairs = []
    for r in st["done"]:
        if r["point"]["protocol"] != lubricated:
            continue
        if _pair_key(r["point"]) in newest:
            pairs.append((r, newest[_pair_key(r["point"])]))
        elif r["key"] in own_by_key and _pair_key(own_by_key[r["key"]]["point"]) in original:
            first = own_by_key[r["key"]]  # one of the two is re-run, its partner not yet: the original pair
            pairs.append((first, original[_pair_key(first["point"])]))
    return sorted(pairs, key=lambda p: (p[0]["point"]["nu"], p[0]["point"]["shear_rate_star"], p[0]["point"]["seed"]))


_COLUMNS = {
    "nu": ("-", "concentration of the periodic box (the same packing in both runs)"),
    "shear_rate_star": ("-", "imposed shear rate, d = rho_p = k_n = 1 (d the small diameter)"),
    "seed": ("-", "random seed of the packing (shared by the pair)"),
    "delta_tau_star": (
        "-",
        "tau*_lubricated - tau*_dry on the same packing: the liquid's stress; eq (36) "
        "gives C_eta eta0* gammadot* above nu_c",
    ),
    "delta_tau_star_sem": ("-", "hypot of the two standard errors"),
    "tau_star_lubricated": ("-", "tau* of the lubricated run"),
    "tau_star_lubricated_sem": ("-", "standard error"),
    "tau_star_dry": ("-", "tau* of the dry partner"),
    "tau_star_dry_sem": ("-", "standard error"),
    "signal_to_noise": ("-", "delta_tau_star / delta_tau_star_sem"),
    "dt_fraction": ("-", "time step / t_c of both runs (a column only where the pairs use several)"),
    "overlap_over_hmin_mean": ("-", "the lubricated run's mean delta_ij / h_min,ij (protocol version 6)"),
    "flags": (
        "text",
        "reducer warnings of either run ('tau_star non-stationary' or 'tau_star drift-biased' leaves the pair "
        "out of fits)",
    ),
}


def collect_paired_dataset(
    folder: str | Path,
    *,
    lubricated: str,
    dry: str,
    dataset_id: str,
    out_root: str | Path,
    extra_metadata: dict | None = None,
    time_step_column: bool = False,
) -> Path:
    """Write the finished pairs of ``lubricated`` and ``dry`` in ``folder`` as a dataset of kind ``simulated``.

    The ``dt_fraction`` column is written where the pairs use several time steps, or with
    ``time_step_column`` (a dataset to be merged with others where they do).
    """
    pairs = pair_results(folder, lubricated, dry)
    if not pairs:
        raise GranmixError(f"{folder}: no finished pairs of protocols {lubricated!r} and {dry!r}")
    rows = []
    for lub, d in pairs:
        delta = lub["tau_star"] - d["tau_star"]
        sem = float(np.hypot(lub["tau_star_sem"], d["tau_star_sem"]))
        flags = sorted(
            {
                f"{w.split(':')[0].split(' ')[0]} non-stationary"
                for w in lub.get("warnings", []) + d.get("warnings", [])
                if "non-stationary" in w
            }
            | set(drift_flags(lub) + drift_flags(d))
        )
        rows.append(
            {
                "nu": lub["point"]["nu"],
                "shear_rate_star": lub["point"]["shear_rate_star"],
                "seed": lub["point"]["seed"],
                "delta_tau_star": delta,
                "delta_tau_star_sem": sem,
                "tau_star_lubricated": lub["tau_star"],
                "tau_star_lubricated_sem": lub["tau_star_sem"],
                "tau_star_dry": d["tau_star"],
                "tau_star_dry_sem": d["tau_star_sem"],
                "signal_to_noise": delta / sem,
                "flags": "; ".join(flags),
                "dt_fraction": lub["point"].get("dt_fraction", 0.02),
            }
            | (
                {"overlap_over_hmin_mean": lub["overlap_over_hmin_mean"]}
                if lub.get("overlap_over_hmin_mean") is not None
                else {}
            )
        )
    df = pd.DataFrame(rows)
    if df["dt_fraction"].nunique() == 1 and not time_step_column:  # one time step: the column adds nothing
        df = df.drop(columns="dt_fraction")
    if "overlap_over_hmin_mean" in df and df["overlap_over_hmin_mean"].isna().any():
        df = df.drop(columns="overlap_over_hmin_mean")  # recorded from protocol version 6 only
    p = PROTOCOLS[lubricated]
    meta = {
        "id": dataset_id,
        "title": f"granmix paired DEM: the liquid's shear stress, protocol '{lubricated}' less its dry partner '{dry}'",
        "kind": "simulated",
        "citation": {
            "authors": "granmix contributors",
            "year": 2026,
            "title": "Paired reproduction DEM runs with LAMMPS (lubricated and dry on the same packing)",
            "journal": "this repository",
            "note": "OUR data; NOT the points of any cited paper",
        },
        "source": f"campaign {Path(folder).name}: protocols '{lubricated}' ({p.reference}) and '{dry}'",
        "material": material_spec(lubricated),
        "material_note": "the lubricated run's material; its dry partner is the same with eta0 = 0",
        "columns": {k: {"unit": u, "description": t} for k, (u, t) in _COLUMNS.items() if k in df},
        "dimensionless": {
            "tau_star": "tau d / k_n",
            "shear_rate_star": "gammadot d sqrt(rho_p d / k_n)",
            "units": "LAMMPS units lj with d (the small diameter) = rho_p = k_n = 1",
        },
        "uncertainty": {
            "delta_tau_star": {
                "column": "delta_tau_star_sem",
                "seed_scale": "delta_tau_star",
                "kind": "standard uncertainty of what a new seed gives: the column (the two runs' standard errors "
                "combined) times the seed-to-seed factor of granmix/data/dem_seed_scale.json",
                "source": "the standard errors of the two runs (by the rule of their campaign, granmix.dem.reduce), "
                "combined in quadrature; the factor is measured on every shipped condition run at two or more seeds "
                "(granmix.analysis.seeds.seed_error_scale), 1 where the seeds agree with the column",
            }
        },
        "licence": "CC-BY-4.0 (granmix reproduction data)",
        "provenance": {
            "lubricated_protocol": PROTOCOLS[lubricated].as_dict(),
            "dry_protocol": PROTOCOLS[dry].as_dict(),
            "pair_fields": list(PAIR_FIELDS),
            "points": {
                f"{a['key']} | {b['key']}": {
                    "input_sha256_16": [a["input_sha256_16"], b["input_sha256_16"]],
                    "wall_time_s": round(machine_time_s(a) + machine_time_s(b), 1),
                }
                for a, b in pairs
            },
            "machine_time_core_hours": round(sum(machine_time_s(a) + machine_time_s(b) for a, b in pairs) / 3600, 3),
        },
    }
    for k, v in (extra_metadata or {}).items():
        if k == "provenance":
            meta["provenance"].update(v)
        else:
            meta[k] = v
    return write_dataset(Path(out_root) / dataset_id, meta, df)
