"""Ship the suspension-reference campaign of the saturated reference as datasets (run from the repository root).

``python -m granmix.pipeline.build.suspension [--campaign campaigns/suspension] [--out granmix/data/datasets]``

Writes, each of kind ``simulated`` with its provenance:

* ``granmix-dem-<protocol>`` for every lubricated protocol of the campaign (one per liquid
  variant and ``eta0*``) and for the dry partners (``granmix-dem-bidisperse-dry``);
* ``granmix-dem-paired-<protocol>``: the lubricated-minus-dry differences of the paired runs;
* in each lubricated dataset's metadata, ``suspension_reference``: the variant, its role, the
  measured jamming point of the packing and the four acceptance checks of
  :mod:`granmix.analysis.suspension` over all ``eta0*`` of the variant;
* ``superseded_by`` in the old squeeze-only ``granmix-dem-lubricated``, with why.

Re-running it replaces what it wrote before (each dataset folder atomically) and nothing else.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from granmix import products
from granmix.analysis.jamming import jamming_point
from granmix.analysis.paired import direct_C_eta
from granmix.analysis.suspension import (
    acceptance_checks,
    agitation_finding,
    equal_stokes_pairs,
    passed_count,
    suspension_frame,
)
from granmix.data.dataset import read_dataset, write_dataset
from granmix.dem.collect import collect_dataset
from granmix.dem.paired import collect_paired_dataset, pair_results
from granmix.dem.plan import campaign_status, load_plan
from granmix.dem.protocols import BASES, PROTOCOLS

ROLES = {
    "ns2015": "faithful to Ness & Sun (2015): squeeze, shear and pump lubrication, cutoffs in units of the radius; "
    "the reference for the paper's C_eta = 247",
    "ns2015-drag": "the model's own physics: ns2015 plus a one-body Stokes drag relative to the imposed flow (the "
    "damping of eq (26)); it tests what the model assumes",
}
DRY = "bidisperse-dry"
MADE_BY = "granmix pipeline run --step suspension (granmix.pipeline.build.suspension)"


def dataset_id(protocol: str) -> str:
    """The id of the suspension dataset of ``protocol``."""
    return f"granmix-dem-{protocol}"


def measured_jamming(folder: Path) -> dict:
    """nu_J and a0 of the dry partners (mu = 1, bidisperse) from p* above jamming at gammadot* = 1e-3."""
    st = campaign_status(folder)
    rows = [
        r
        for r in st["done"]
        if r["point"]["protocol"] == DRY
        and r["point"]["nu"] > 0.585
        and not any("p_star non-stationary" in w for w in r.get("warnings", []))
    ]
    if len(rows) < 2:
        return {"nu_J": None, "note": f"{len(rows)} steady dry partner(s) above 0.585: not enough to fit nu_J"}
    # several time steps at one nu are independent runs of the same state: all enter the fit
    nu = np.array([r["point"]["nu"] for r in rows])
    p = np.array([r["p_star"] for r in rows])
    s = np.array([r["p_star_sem"] for r in rows])
    fit = jamming_point(nu, p, s)
    fit.update(
        method="p* = a (nu - nu_J)^(2/3), weighted least squares over the dry partners above 0.585 at "
        "gammadot* = 1e-3 (granmix.analysis.jamming.jamming_point); a is the model's a0 of eq (19) "
        "for this packing (mu = 1, diameters 1 and 1.4, stresses in units of the small diameter)",
        points=[{"nu": float(a), "p_star": float(b), "p_star_sem": float(c)} for a, b, c in zip(nu, p, s)],
    )
    return fit


def main(argv: list[str] | None = None) -> int:
    """Build the suspension datasets and checks (``python -m granmix.pipeline.build.suspension``)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    from granmix._repository import ROOT as root

    ap.add_argument("--campaign", default=str(root / "campaigns/suspension"))
    ap.add_argument("--out", default=str(root / "granmix/data/datasets"))
    ap.add_argument("--acceptance-out", default=None, help="default: CAMPAIGN/acceptance.json")
    args = ap.parse_args(argv)
    folder, out = Path(args.campaign), Path(args.out)
    load_plan(folder)  # registers the campaign's custom protocols
    st = campaign_status(folder)
    done_protocols = sorted({r["point"]["protocol"] for r in st["done"]})
    jam = measured_jamming(folder)
    print(f"nu_J = {jam.get('nu_J')} ({jam.get('nu_J_low')} .. {jam.get('nu_J_high')}), a = {jam.get('a')}")
    written = []
    for proto in done_protocols:
        if PROTOCOLS[proto].eta0_star == 0:
            written.append(
                collect_dataset(
                    folder,
                    dataset_id=dataset_id(proto),
                    out_root=out,
                    protocol=proto,
                    extra_metadata={"provenance": {"jamming_point": jam}},
                )
            )
    # lubricated datasets: first without the checks, then each variant's checks over all its eta0*
    lub = [p for p in done_protocols if PROTOCOLS[p].eta0_star > 0]
    for proto in lub:
        written.append(collect_dataset(folder, dataset_id=dataset_id(proto), out_root=out, protocol=proto))
    variants = sorted({BASES[p] for p in lub})
    summary = {}
    for variant in variants:
        members = [p for p in lub if BASES[p] == variant]
        frame = suspension_frame([read_dataset(out / dataset_id(p)) for p in members])
        checks = acceptance_checks(frame, jam.get("nu_J"))
        pairs = equal_stokes_pairs(frame)
        for _, r in pairs.iterrows():
            print(
                f"  equal St = {r['St']:.3g} at nu = {r['nu']:g}: eta_r {r['eta_r_a']:.3g} +- {r['eta_r_sem_a']:.2g} "
                f"(eta0* {r['eta0_star_a']:.3g}, gammadot* {r['gammadot_a']:.0e}) vs {r['eta_r_b']:.3g} +- "
                f"{r['eta_r_sem_b']:.2g} (eta0* {r['eta0_star_b']:.3g}, gammadot* {r['gammadot_b']:.0e}): "
                f"z = {r['z']:.1f}"
            )
        summary[variant] = checks
        block = {
            "variant": variant,
            "role": ROLES.get(variant, ""),
            "datasets": [dataset_id(p) for p in members],
            "eta0_star": {dataset_id(p): PROTOCOLS[p].eta0_star for p in members},
            "jamming_point": jam,
            "acceptance": checks,
            "acceptance_summary": passed_count(checks),
            "model_findings": {
                "agitation": agitation_finding(frame, read_dataset(out / dataset_id(members[0])).material)
            },
            "hard_particle_scaling": {
                "claim": "for rigid grains eta_r depends on nu and St = gammadot*/eta0* only; the St range is "
                "spanned with eta0* (ten, one and a tenth of the paper's 2.15e-4)",
                "equal_St_pairs": pairs.to_dict("records"),
                "holds": bool(len(pairs) and (pairs["z"].abs() <= 3).all()) if len(pairs) else None,
            },
        }
        for p in members:
            ds = read_dataset(out / dataset_id(p))
            meta = dict(ds.metadata, suspension_reference=block)
            write_dataset(out / dataset_id(p), meta, ds.table)
        print(f"{variant}: {passed_count(checks)}")
        for name, c in checks.items():
            print(f"  {name}: {c['passed']}: {c['text']}")
    direct = {}
    for proto in lub:
        # the paired design is the faithful variant's (a drag run may share a dry partner by accident)
        if BASES[proto] == "ns2015" and pair_results(folder, proto, DRY):
            did = f"granmix-dem-paired-{proto}"
            path = collect_paired_dataset(folder, lubricated=proto, dry=DRY, dataset_id=did, out_root=out)
            ds = read_dataset(path)
            est = direct_C_eta(ds.table, PROTOCOLS[proto].eta0_star, ds.material.nu_c)
            direct[did] = est
            prov = dict(ds.metadata["provenance"], direct_C_eta=est)
            write_dataset(path, dict(ds.metadata, provenance=prov), ds.table)
            written.append(path)
            print(
                f"{did}: C_eta from the pairs above nu_c = {est.get('C_eta', float('nan')):.4g} +- "
                f"{est.get('C_eta_sem', float('nan')):.2g} (n = {est['n']}, reduced chi2 "
                f"{est.get('reduced_chi2', float('nan')):.2g})"
            )
    old = out / "granmix-dem-lubricated"
    if old.exists() and lub:
        ds = read_dataset(old)
        meta = dict(ds.metadata)
        meta["superseded_by"] = [dataset_id(p) for p in lub]
        meta["superseded_because"] = (
            "squeeze-only lubrication with cutoffs of 0.001 and 0.05 d_ij is not a suspension: its relative viscosity "
            "at St = 0.047 is 1.7, 4.1 and 9.5 at nu = 0.50, 0.55, 0.58 (Boyer et al. 2011: 32, 145, 4550), it "
            "never reaches a Newtonian plateau, and its agitation grows as St falls. Kept as shipped for "
            "reproducibility; the default calibration no longer uses it"
        )
        write_dataset(old, meta, ds.table)
    print("wrote " + ", ".join(str(w) for w in written))
    # every dataset this script wrote says so (the command that made it)
    for path in written + [out / dataset_id(p) for p in lub]:
        ds = read_dataset(path)
        if ds.metadata.get("provenance", {}).get("made_by") != MADE_BY:
            write_dataset(
                path, dict(ds.metadata, provenance=dict(ds.metadata["provenance"], made_by=MADE_BY)), ds.table
            )
    acceptance = Path(args.acceptance_out) if args.acceptance_out else folder / products.SUSPENSION_ACCEPTANCE.name
    acceptance.write_text(
        json.dumps({"jamming_point": jam, "checks": summary, "direct_C_eta": direct}, indent=1, default=float) + "\n"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
