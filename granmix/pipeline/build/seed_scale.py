"""Measure and ship the seed-to-seed factors of the granmix DEM errors: ``granmix/data/dem_seed_scale.json``.

``python -m granmix.pipeline.build.seed_scale [--out FILE]``: reads every shipped dataset of kind ``simulated``
whose table names its seeds (``seed``), and writes, per quantity, the pooled seed test of
:func:`granmix.analysis.seeds.seed_error_scale`: the scale ``k`` by which the stated standard errors
must grow to cover what a new seed does, its 95 % interval, Bartlett's test that the datasets share
it, and the factor applied (``k`` where the interval lies above 1, else 1; where the datasets
disagree, the largest factor a dataset's own seeds need, named). :meth:`granmix.data.Dataset.uncertainty`
multiplies the DEM datasets' standard errors by it. A quantity the datasets disagree on is printed
with the dataset whose factor is applied.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import granmix.data as gd
from granmix._atomic import write_text_atomic
from granmix.analysis.seeds import seed_error_scale
from granmix.data.dataset import SEED_SCALE_FILE


def seed_tables() -> dict:
    """Dataset id -> table, for the shipped simulated datasets that name their seeds."""
    out = {}
    for info in gd.list_datasets():
        did = info["id"] if isinstance(info, dict) else info
        ds = gd.load(did)
        if ds.kind == "simulated" and "seed" in ds.table:
            out[did] = ds.table
    return out


def seed_scale_document() -> dict:
    """The JSON document: the pooled test per quantity, each dataset's own, and what it was made from."""
    res = seed_error_scale(seed_tables())
    return {
        "what": "the factor by which each quantity's stated DEM standard errors are multiplied so that they "
        "cover the scatter of independent seeds (packings and trajectories) of one condition",
        "made_by": "granmix.pipeline.build.seed_scale (granmix.analysis.seeds.seed_error_scale), "
        "from the shipped datasets",
        "rule": "k = sqrt(chi2 / dof) of the seeds about each condition's weighted mean, pooled over datasets; "
        "applied = k where its 95 % interval lies above 1, 1 where it holds 1; where Bartlett's test says the "
        "datasets disagree (p < 0.05), the largest factor one dataset's own seeds need (from_dataset), "
        "by the same rule",
        "sem_method": res["sem_method"],
        "quantities": res["quantities"],
        "datasets": res["datasets"],
    }


def main(argv: list[str] | None = None) -> int:
    """Write the seed factors (``python -m granmix.pipeline.build.seed_scale``)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(SEED_SCALE_FILE))
    args = ap.parse_args(argv)
    doc = seed_scale_document()
    out = Path(args.out)
    write_text_atomic(out, json.dumps(doc, indent=1) + "\n")
    for q, r in doc["quantities"].items():
        lo, hi = r["interval"]
        print(
            f"{q}: k = {r['scale']:.3f} [{lo:.3f}, {hi:.3f}] from chi2 {r['chi2']:.1f} on {r['dof']} dof "
            f"({r['conditions']} conditions, {r['datasets']} datasets); applied {r['applied']}: {r['verdict']}"
        )
    print(f"{out}: written")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
