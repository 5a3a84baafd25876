"""Re-collect shipped DEM datasets with the drift check of protocol version 5 (maintainer script).

``python scripts/reflag_drift.py``: for ``granmix-dem-dry`` and ``granmix-dem-lubricated``, collect
the campaign again (so each row gets ``drift_stress_fraction`` and the ``drift-biased`` flags of
``granmix.dem.records.drift_flags``), and keep from the shipped metadata what a collection on
another machine cannot know again: the machine time (it counted the loop times of withdrawn runs,
whose logs are not in the repository) and the notes added by hand (``superseded_by``, ...). The
points, their values and their other flags are the campaign's, unchanged.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from granmix.data.dataset import read_dataset, write_dataset
from granmix.dem.collect import collect_dataset
from granmix.dem.records import DRIFT_LIMIT

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = ROOT / "granmix/data/datasets"
DATASETS = {"granmix-dem-dry": ROOT / "campaigns/dry", "granmix-dem-lubricated": ROOT / "campaigns/lubricated"}
MADE_BY = "python scripts/pipeline.py --step dry (scripts/reflag_drift.py)"
KEEP_PROVENANCE = ("machine_time_core_hours", "withdrawn_runs")


def reflag(dataset_id: str, campaign: Path, out: Path = SHIPPED, shipped: Path = SHIPPED) -> None:
    """Collect ``campaign`` as ``out/dataset_id``, keeping what ``shipped/dataset_id`` knows that a campaign cannot."""
    old_meta = json.loads((shipped / dataset_id / "metadata.json").read_text())
    with tempfile.TemporaryDirectory() as tmp:
        new = read_dataset(collect_dataset(campaign, dataset_id=dataset_id, out_root=tmp))
        meta = dict(new.metadata)
        for k, v in old_meta.items():  # notes added by hand stay
            meta.setdefault(k, v)
        for k in KEEP_PROVENANCE:
            if k in old_meta.get("provenance", {}):
                meta["provenance"][k] = old_meta["provenance"][k]
        frac = new.table["drift_stress_fraction"]
        flagged = new.table["flags"].str.contains("drift-biased", regex=False)
        meta["provenance"]["drift_check"] = {
            "limit_fraction_of_p_star": DRIFT_LIMIT,
            "flagged_drift_biased": [
                {
                    "nu": float(r.nu),
                    "shear_rate_star": float(r.shear_rate_star),
                    "seed": int(r.seed),
                    "drift_stress_fraction": float(r.drift_stress_fraction),
                }
                for r in new.table[flagged].itertuples()
            ],
            "points_without_a_recorded_drift": int((frac == "not recorded").sum()),
            "see": "docs/dem.md, 'The drift at segment boundaries'",
        }
        meta["provenance"]["made_by"] = MADE_BY
        write_dataset(out / dataset_id, meta, new.table)  # atomic; replaces only what granmix wrote
    missing = int((frac == "not recorded").sum())
    print(f"{dataset_id}: {int(flagged.sum())} drift-biased, {missing} without a recorded drift")


def main(argv: list[str] | None = None) -> int:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(SHIPPED))
    ap.add_argument("--shipped", default=str(SHIPPED), help="where the kept machine times and notes are read")
    args = ap.parse_args(argv)
    for did, campaign in DATASETS.items():
        reflag(did, campaign, Path(args.out), Path(args.shipped))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
