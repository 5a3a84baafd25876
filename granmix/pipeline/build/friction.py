"""Ship the dry friction campaign of the friction series as datasets (run from the repository root).

``python -m granmix.pipeline.build.friction [--campaign campaigns/friction] [--out granmix/data/datasets]``

Writes ``granmix-dem-dry-mu<mu>`` (kind ``simulated``) for every friction of the campaign that
has finished points, each with its provenance, its pending points and, in ``friction_series``,
the measured jamming point (``granmix.analysis.friction.friction_point``). Where that
measurement exists, the dataset's material takes ``nu_c = nu_J`` and ``tan_phi_ss`` = the
measured quasi-static stress ratio (so that a calibration of ``a0`` uses them); eq (1) and the
appendix formula stay in ``friction_series`` for comparison. ``mu = 0.5`` is
``granmix-dem-dry`` (another campaign) and is not rewritten.

It then writes ``granmix/fitting/configs/friction.yaml``: one ``a0`` per friction (each with
its own discrepancy scale) for every friction whose jamming point is measured, ``mu = 0.5``
included; ``granmix run --config friction`` calibrates it and the report draws the laws.

Re-running it replaces what it wrote before (each dataset folder atomically) and nothing else.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from granmix._atomic import write_text_atomic
from granmix._repository import ROOT
from granmix.analysis.friction import FRICTION_METHOD, friction_point
from granmix.data.dataset import read_dataset, write_dataset
from granmix.dem.collect import collect_dataset
from granmix.dem.plan import campaign_status, load_plan
from granmix.dem.protocols import PROTOCOLS
from granmix.model import nu_c_from_friction

NO_MATERIAL = (
    "no model material: the correlation length of Table 2 (its 1 / (0.64 - nu), with nu_c in place of nu "
    "above nu_c) diverges at 0.64 and is negative beyond, so the model has no material with nu_c >= 0.64 "
    "(eq (1) reaches 0.640 only at mu = 0); the data are shipped, a0 is not calibrated on them, and nu_J and "
    "tan_phi_ss are measured without the model (friction_series)"
)


def no_material_note(fp: dict | None) -> str:
    """Why a friction gets no model material, with its measured jamming point where there is one."""
    if not fp:
        return NO_MATERIAL
    return (
        f"measured nu_J = {fp['nu_J']:.4f} [{fp['nu_J_low']:.4f}, {fp['nu_J_high']:.4f}] at gammadot* = "
        f"{fp['shear_rate_star']:g}, at or above 0.64: " + NO_MATERIAL
    )


#: what a custom protocol's reference says; for this series granmix changed the friction, not a user
USER_NOTE = "micro-parameters changed by the user (base 'dry')"


def dataset_id(mu: float) -> str:
    """The id of the friction dataset at friction ``mu``."""
    return f"granmix-dem-dry-mu{mu:g}"


CONFIG = ROOT / "granmix/fitting/configs/friction.yaml"
MADE_BY = "granmix pipeline run --step friction (granmix.pipeline.build.friction)"
HEADER = """\
# Friction series: one a0 per friction from granmix's own dry DEM (kind: simulated,
# protocol of granmix-dem-dry, e_n = 0.7, 1000 spheres, diameters 1 +- 5 %), each dataset's
# nu_c at the jamming point MEASURED on its own low-rate pressure (friction_series in its
# metadata) and its tan_phi_ss the measured quasi-static stress ratio. Points above nu_c at
# gammadot* < 1e-2, as in the default config. Written by granmix.pipeline.build.friction
# (frictions whose nu_J is not measured yet, or lies at or above 0.64, are left out: listed
# below). Table 1's a0 = 0.20 (mu = 0.5, monodisperse, Chialvo et al. 2012) is like for like;
# its 0.25 at mu = 1 is for Ness & Sun's bidisperse 1 : 1.4 packing and is NOT a reference for
# a0_dry_mu1 here (see the default config's a0_mu1 for that packing).
"""


def parameter_name(mu: float) -> str:
    """``a0_dry_mu0p3`` for ``mu = 0.3``: a Python identifier, as lmfit requires."""
    return "a0_dry_mu" + f"{mu:g}".replace(".", "p")


def write_config(entries: list[dict], path: Path = CONFIG, left_out: tuple | list = ()) -> None:
    """The ``friction`` config: one ``a0`` and discrepancy scale per friction in ``entries``.

    ``left_out`` (``(dataset, why)`` pairs) are named in the file's header, so a reader of the
    config sees which frictions are not calibrated and why.
    """
    import textwrap

    import yaml

    cfg = {"name": "friction", "datasets": [], "parameters": {}}
    for mu, did in sorted(entries):
        a0, sig = parameter_name(mu), parameter_name(mu).replace("a0_", "sigma_")
        cfg["datasets"].append(
            {
                "id": did,
                "parameters": {"a0": a0},
                "discrepancy": sig,
                "nu_above_nu_c": True,
                "shear_rate_star_max": 0.0099,
            }
        )
        spec = {"value": 0.2, "min": 0.001, "max": 2.0}
        if mu == 0.5:
            spec.update(reference=0.20, reference_source="Table 1, mu = 0.5, monodisperse dry (Chialvo et al. 2012)")
        cfg["parameters"][a0] = spec
        # the discrepancy scale: half-normal, sd 1 (Gelman 2006), as in the default config
        half_normal = {"prior": "normal", "prior_mean": 0.0, "prior_sd": 1.0}
        cfg["parameters"][sig] = {"value": 0.1, "min": 0.0, "max": 3.0, **half_normal}
    cfg["sampling"] = {
        "walkers": 512,
        "ensembles": 4,
        "steps": 500,
        "target_ess": 10000,
        "until_converged": True,
        "max_steps": 100000,
        "seed": 20261213,
    }
    notes = "".join(
        "\n".join(textwrap.wrap(f"left out: {did}: {why}", 96, initial_indent="# ", subsequent_indent="#   ")) + "\n"
        for did, why in left_out
    )
    write_text_atomic(path, HEADER + notes + yaml.safe_dump(cfg, sort_keys=False, width=120))
    print(f"{path}: {len(entries)} frictions")


def main(argv: list[str] | None = None) -> int:
    """Build the friction series and config (``python -m granmix.pipeline.build.friction``)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--campaign", default=str(ROOT / "campaigns/friction"))
    ap.add_argument("--out", default=str(ROOT / "granmix/data/datasets"))
    ap.add_argument("--config-out", default=str(CONFIG), help="where the friction config is written")
    args = ap.parse_args(argv)
    folder, out = Path(args.campaign), Path(args.out)
    load_plan(folder)  # registers the campaign's custom protocols
    st = campaign_status(folder)
    entries = [(0.5, "granmix-dem-dry")]
    left_out = []
    for proto in sorted({r["point"]["protocol"] for r in st["done"]}):
        mu = PROTOCOLS[proto].mu
        did = dataset_id(mu)
        path = collect_dataset(folder, dataset_id=did, out_root=out, protocol=proto)
        ds = read_dataset(path)
        block = {"method": FRICTION_METHOD, "nu_c_eq1": nu_c_from_friction(mu)}
        block["material_before"] = ds.metadata["material"]
        meta = json.loads(
            json.dumps(ds.metadata).replace(
                USER_NOTE, f"friction mu = {mu:g} instead of 0.5 (granmix's friction series)"
            )
        )
        try:
            fp = friction_point(ds)
        except ValueError as exc:
            block["measured"] = None
            block["note"] = f"not measured yet: {exc}"
            print(f"{did}: {len(ds.table)} points; {exc}")
        else:
            block["measured"] = fp
            if fp["nu_J"] < 0.64:
                base = meta["material"] or {
                    "preset": "chialvo-2012-dry",
                    "mu": mu,
                    "e_n": PROTOCOLS[proto].e_n,
                    "eta0": 0.0,
                }
                meta["material"] = dict(base, nu_c=round(fp["nu_J"], 4), tan_phi_ss=round(fp["tan_phi_ss"], 4))
                meta["material_note"] = (
                    "micro-parameters (mu, e_n) are those of the runs; nu_c is the jamming point and tan_phi_ss the "
                    "quasi-static stress ratio MEASURED on these data (friction_series.measured); a0 and C_eta are "
                    "placeholders for a calibration"
                )
            else:
                meta["material"] = None
                meta["material_note"] = no_material_note(fp)
            print(
                f"{did}: {len(ds.table)} points; nu_J = {fp['nu_J']:.4f} [{fp['nu_J_low']:.4f}, {fp['nu_J_high']:.4f}] "
                f"(bracket {fp['bracket_low']} .. {fp['bracket_high']}; eq (1): {block['nu_c_eq1']:.4f}), "
                f"a0 = {fp['a0']:.3f} at gammadot* = {fp['shear_rate_star']:g}, "
                f"tan_phi_ss = {fp['tan_phi_ss']:.4f} +- {fp['tan_phi_ss_sem']:.4f} ({fp['n_points']} points)"
            )
        if meta["material"] is None and not block["measured"]:
            meta["material_note"] = NO_MATERIAL
        meta["friction_series"] = block
        meta["provenance"]["made_by"] = MADE_BY
        write_dataset(path, meta, ds.table)
        if block["measured"] and meta["material"] is not None:  # two points make an exact fit: still a measurement
            entries.append((mu, did))
        else:
            left_out.append((did, meta["material_note"] if block["measured"] else block["note"]))
    write_config(entries, Path(args.config_out), left_out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
