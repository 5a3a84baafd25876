"""Ship the dry campaign's re-run at protocol version 6 as ``granmix-dem-dry-v6``, beside the original (from the root).

``python scripts/build_dry_rerun.py [--campaign campaigns/dry-v6] [--out granmix/data/datasets]``

``granmix-dem-dry`` (``campaigns/dry``, versions 1, 2 and 5) has standard errors by the old rule
(autocorrelation time with half emcee's convention, blocks of one autocorrelation time) and kept
no series. ``campaigns/dry-v6`` runs the same states again at version 6 (errors by
``emcee.autocorr.integrated_time``, checked by batch means over blocks of at least five
autocorrelation times). This writes the finished re-runs as ``granmix-dem-dry-v6`` (kind
``simulated``; its pending points listed), and in its provenance ``rerun_comparison``: for each
state both runs have, the ratio of the new to the old standard error of ``tau*`` and ``p*`` and the
shift of the mean in units of the combined error (the runs are independent trajectories: the
deck changed between versions). The default calibration keeps fitting ``granmix-dem-dry`` until
the re-run is complete; nothing of it is changed here.

Re-running it replaces what it wrote before (the dataset folder atomically) and nothing else.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from granmix.data.dataset import read_dataset, write_dataset
from granmix.dem.checks import compare_reruns
from granmix.dem.collect import collect_dataset
from granmix.dem.plan import campaign_status, load_plan

ROOT = Path(__file__).resolve().parent.parent
DATASET = "granmix-dem-dry-v6"
ORIGINAL = "granmix-dem-dry"
MADE_BY = "python scripts/pipeline.py --step dry-v6 (scripts/build_dry_rerun.py)"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--campaign", default=str(ROOT / "campaigns/dry-v6"))
    ap.add_argument("--out", default=str(ROOT / "granmix/data/datasets"))
    ap.add_argument("--original-from", default=None, help="dataset root holding granmix-dem-dry (default: --out)")
    args = ap.parse_args(argv)
    folder, out = Path(args.campaign), Path(args.out)
    load_plan(folder)
    if not campaign_status(folder)["done"]:
        print(f"{folder}: no finished point yet; {DATASET} not written")
        return 0
    path = collect_dataset(
        folder, dataset_id=DATASET, out_root=out, extra_metadata={"provenance": {"made_by": MADE_BY}}
    )
    ds = read_dataset(path)
    old = read_dataset(Path(args.original_from or out) / ORIGINAL).table
    comp = compare_reruns(ds.table, old)
    meta = dict(ds.metadata)
    meta["provenance"] = dict(meta["provenance"], rerun_of=ORIGINAL, rerun_comparison=comp)
    meta["title"] = meta.get("title", DATASET) + " (re-run of granmix-dem-dry at protocol version 6)"
    write_dataset(path, meta, ds.table)
    med = comp["median_sem_ratio"]
    print(
        f"{DATASET}: {len(ds.table)} points; {comp['n_steady_in_both']} of {comp['n']} shared states steady in both; "
        f"median new/old standard error: tau* {med['tau_star']}, p* {med['p_star']}; RMS shift z: {comp['rms_shift_z']}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
