"""Re-collect shipped DEM datasets with the drift check of protocol version 5 (maintainer script).

``python -m granmix.pipeline.build.dry``: for ``granmix-dem-dry`` and ``granmix-dem-lubricated``,
collect the campaign again (so each row gets ``drift_stress_fraction`` and the ``drift-biased`` flags
of ``granmix.dem.records.drift_flags``), and add what a collection on another machine cannot know
again, kept beside the campaign in ``kept.json``: the machine time (it counted the loop times of
withdrawn runs, whose logs are not in the repository), the withdrawn runs, and the notes added by
hand (``superseded_by``, ...). The points, their values and their other flags are the campaign's.
The step reads the campaign and its ``kept.json``, never the dataset it writes.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from granmix import products
from granmix._repository import ROOT
from granmix.data.dataset import read_dataset, write_dataset
from granmix.dem.collect import collect_dataset
from granmix.dem.records import DRIFT_LIMIT

SHIPPED = ROOT / "granmix/data/datasets"
DATASETS = {"granmix-dem-dry": ROOT / "campaigns/dry", "granmix-dem-lubricated": ROOT / "campaigns/lubricated"}
MADE_BY = "granmix pipeline run --step dry (granmix.pipeline.build.dry)"
KEEP_PROVENANCE = ("machine_time_core_hours", "withdrawn_runs")


def reflag(dataset_id: str, campaign: Path, out: Path = SHIPPED) -> None:
    """Collect ``campaign`` as ``out/dataset_id``, with what its ``kept.json`` knows that a campaign cannot."""
    kept = json.loads((campaign / products.KEPT_NOTES.name).read_text())
    with tempfile.TemporaryDirectory() as tmp:
        new = read_dataset(collect_dataset(campaign, dataset_id=dataset_id, out_root=Path(tmp)))
        meta = dict(new.metadata)
        for k, v in kept["metadata"].items():  # notes added by hand
            meta.setdefault(k, v)
        for k in KEEP_PROVENANCE:
            if k in kept["provenance"]:
                meta["provenance"][k] = kept["provenance"][k]
        frac = new.table["drift_stress_fraction"]
        flagged = new.table["flags"].str.contains("drift-biased", regex=False)
        meta["provenance"]["drift_check"] = {
            "limit_fraction_of_p_star": DRIFT_LIMIT,
            "flagged_drift_biased": [
                {
                    "nu": float(r["nu"]),
                    "shear_rate_star": float(r["shear_rate_star"]),
                    "seed": int(r["seed"]),
                    "drift_stress_fraction": float(r["drift_stress_fraction"]),
                }
                for r in new.table[flagged].to_dict("records")
            ],
            "points_without_a_recorded_drift": int((frac == "not recorded").sum()),
            "see": "docs/dem.md, 'The drift at segment boundaries'",
        }
        meta["provenance"]["made_by"] = MADE_BY
        write_dataset(out / dataset_id, meta, new.table)  # atomic; replaces only what granmix wrote
    missing = int((frac == "not recorded").sum())
    print(f"{dataset_id}: {int(flagged.sum())} drift-biased, {missing} without a recorded drift")


def main(argv: list[str] | None = None) -> int:
    """Re-collect the dry and lubricated datasets (``python -m granmix.pipeline.build.dry``)."""
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(SHIPPED))
    args = ap.parse_args(argv)
    for did, campaign in DATASETS.items():
        reflag(did, campaign, Path(args.out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
