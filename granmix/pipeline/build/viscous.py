"""Ship the viscous map (``campaigns/viscous``) as datasets, with ``eta_v`` and ``alpha`` per ``nu`` (from the root).

``python -m granmix.pipeline.build.viscous [--campaign campaigns/viscous] [--out granmix/data/datasets]
[--map-out CAMPAIGN/map.json]``

Writes, each of kind ``simulated`` with its provenance and the overlap columns of protocol
version 6 (``overlap_over_hmin_mean``: the control ``delta / h_min``):

* ``granmix-dem-viscous-<protocol>``: one dataset per liquid ``eta0*`` of the map (the model's
  material has one ``eta0*``, so a dataset holds one liquid; the map spans ``St`` through ``eta0*``);
* ``granmix-dem-viscous-bidisperse-dry``: the dry partners (the same packing, no liquid);
* in each lubricated dataset's metadata, ``viscous_map``: the summary of
  :func:`granmix.analysis.viscous_map.viscous_map_summary` (``eta_v``, ``alpha`` per ``nu`` with errors,
  the softness test, the inertial branch, Boyer at the same distance from jamming) and the ids
  of the map's datasets. The jamming point is the one measured on this packing by the
  suspension campaign (``granmix-dem-bidisperse-dry``; the ``suspension`` step ships it).

Re-running it replaces what it wrote before (each dataset folder atomically) and nothing else.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from granmix import products
from granmix._atomic import write_text_atomic
from granmix.analysis.suspension import suspension_frame
from granmix.analysis.viscous_map import viscous_map_summary
from granmix.data.dataset import ETA0_SELECTOR, Dataset, flagged, read_dataset, write_dataset
from granmix.dem.collect import collect_dataset
from granmix.dem.plan import campaign_status, load_plan
from granmix.dem.protocols import PROTOCOLS
from granmix.pipeline.build.liquids import merge_liquids

PREFIX = "granmix-dem-viscous-"
DRY = "bidisperse-dry"
MADE_BY = "granmix pipeline run --step viscous (granmix.pipeline.build.viscous)"
PURPOSE = (
    "the viscous map of the saturated reference at controlled softness: Ness & Sun's (2015) lubrication (variant "
    "ns2015), eta0* chosen per point so that Sigma = eta0* gammadot* is fixed per nu and St = gammadot* / eta0* is "
    "spanned from 0.05 to 50, plus one repeat per nu at ten times Sigma (the softness test)"
)


#: the one dataset of the lubricated runs, every eta0* in its rows (column ``eta0_star``)
LUBRICATED_ID = PREFIX + "ns2015"
#: the base protocol of the lubricated runs (each run's protocol is it at one eta0*)
LUBRICATED_BASE = "ns2015"
#: how the campaign chose each row's liquid
ETA0_NOTE = "the campaign chose it per point so that Sigma = eta0* gammadot* is fixed per nu"


def dataset_id(protocol: str) -> str:
    """The id of the dataset that holds ``protocol``'s runs."""
    return LUBRICATED_ID if PROTOCOLS[protocol].eta0_star > 0 else PREFIX + protocol


def old_ids(campaign: Path) -> dict[str, str]:
    """The one-liquid ids this step shipped before 0.1.0 (``granmix-dem-viscous-<protocol>``), each with
    the rows of :data:`LUBRICATED_ID` that replaced it, for every lubricated protocol of ``campaign``.
    """
    plan = load_plan(campaign)
    protocols = sorted({p["protocol"] for p in plan["points"]})
    return {
        PREFIX + p: ETA0_SELECTOR.format(id=LUBRICATED_ID, value=PROTOCOLS[p].eta0_star)
        for p in protocols
        if PROTOCOLS[p].eta0_star > 0
    }


def jamming_of_packing(out: Path) -> dict | None:
    """The jamming point the suspension campaign measured on this packing (``None`` if not shipped)."""
    path = out / "granmix-dem-bidisperse-dry"
    if not path.exists():
        return None
    return (read_dataset(path).metadata.get("provenance") or {}).get("jamming_point")


def main(argv: list[str] | None = None) -> int:
    """Build the viscous-map datasets and ``map.json`` (``python -m granmix.pipeline.build.viscous``)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    from granmix._repository import ROOT as root

    ap.add_argument("--campaign", default=str(root / "campaigns/viscous"))
    ap.add_argument("--out", default=str(root / "granmix/data/datasets"))
    ap.add_argument("--jamming-from", default=None, help="dataset folder root holding granmix-dem-bidisperse-dry")
    ap.add_argument("--map-out", default=None, help="default: CAMPAIGN/map.json")
    args = ap.parse_args(argv)
    folder, out = Path(args.campaign), Path(args.out)
    load_plan(folder)  # registers the campaign's custom protocols
    st = campaign_status(folder)
    protocols = sorted({r["point"]["protocol"] for r in st["done"]})
    jam = jamming_of_packing(Path(args.jamming_from) if args.jamming_from else out)
    nu_J = jam.get("nu_J") if jam else None
    extra = {"provenance": {"purpose": PURPOSE, "made_by": MADE_BY}}
    lub = [p for p in protocols if PROTOCOLS[p].eta0_star > 0]
    written = []
    if DRY in protocols:
        written.append(
            collect_dataset(folder, dataset_id=dataset_id(DRY), out_root=out, protocol=DRY, extra_metadata=extra)
        )
    with tempfile.TemporaryDirectory() as tmp:
        parts = []
        for p in lub:
            ds = read_dataset(
                collect_dataset(folder, dataset_id=PREFIX + p, out_root=tmp, protocol=p, extra_metadata=extra)
            )
            parts.append((PROTOCOLS[p].eta0_star, ds.metadata, ds.table))
    meta, table = merge_liquids(parts, LUBRICATED_ID, LUBRICATED_BASE, ETA0_NOTE)
    frame = suspension_frame([Dataset(LUBRICATED_ID, meta, table, out / LUBRICATED_ID)])
    dry = None
    if DRY in protocols:
        t = read_dataset(out / dataset_id(DRY)).table
        dry = t[~flagged(t, "tau_star")][["nu", "shear_rate_star", "tau_star", "tau_star_sem"]]
    summary = viscous_map_summary(frame, dry, nu_J)
    summary["jamming_point"] = {k: v for k, v in (jam or {}).items() if k != "points"} or None
    summary["datasets"] = [dataset_id(DRY)] * (DRY in protocols) + [LUBRICATED_ID]
    summary["pending_points"] = len(st["pending"])
    for line in summary["text"]:
        print("  " + line)
    written.append(write_dataset(out / LUBRICATED_ID, dict(meta, viscous_map=summary), table))
    map_out = Path(args.map_out) if args.map_out else folder / products.VISCOUS_MAP.name
    write_text_atomic(map_out, json.dumps(summary, indent=1, default=float) + "\n")  # never half-written
    print(f"wrote {len(written)} datasets ({len(st['pending'])} points pending) and {map_out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
