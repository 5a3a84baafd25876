"""Ship the Chialvo & Sundaresan (2013) tables as datasets of kind ``tabulated``.

``python -m granmix.pipeline.build.tabulated [--source FOLDER] [--out granmix/data/datasets]``

One dataset per file (``chialvo-sundaresan-2013-mu<mu>-e<e>``), with the file itself kept
byte for byte in the dataset's ``source/`` folder, and the access route and attribution of
``docs/third-party-provenance.md``. Without ``--source`` the tables are read from the shipped
datasets' own ``source/`` folders, so a clone rebuilds them from what it holds.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from granmix.data.dataset import write_dataset
from granmix.data.tables import block_to_dataset, read_table_blocks

CITATION = {
    "authors": "Chialvo, S. & Sundaresan, S.",
    "year": 2013,
    "title": "A modified kinetic theory for frictional granular flows in dense and dilute regimes",
    "journal": "Physics of Fluids 25, 070603",
    "note": "other authors' DEM numbers (not granmix's); attributed by file name",
}
ACCESS = {
    "repository": "GrainLearning/HydraxMPM",
    "commit": "93acda90788513650f4a464089b46363635b6d3d",
    "commit_date": "2024-08-06",
    "folder": "examples/NoInclude/mu_I_element/DATA_SS/",
    "licence_at_head": "BSD-3-Clause",
    "note": "the files were removed from the repository after that commit",
}
ATTRIBUTION = (
    "attributed by file name: the file and variable names (chialvo2013, c2013_mu*) say these are the data "
    "of Chialvo & Sundaresan (2013); nothing inside the files states it in words"
)


def main(argv: list[str] | None = None) -> int:
    """Build the tabulated datasets (``python -m granmix.pipeline.build.tabulated``)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    from granmix._repository import ROOT as root

    ap.add_argument("--source", default=None, help="folder of c_mu*_e*.txt (default: the shipped copies)")
    ap.add_argument("--out", default=str(root / "granmix/data/datasets"))
    args = ap.parse_args(argv)
    if args.source is None:
        files = sorted((root / "granmix/data/datasets").glob("chialvo-sundaresan-2013-*/source/c_mu*_e*.txt"))
        args.source = "the shipped datasets' source folders"
    else:
        files = sorted(Path(args.source).glob("c_mu*_e*.txt"))
    if not files:
        raise SystemExit(f"{args.source}: no c_mu*_e*.txt tables")
    for f in files:
        # the mu = 0 files append two unnamed values per row; PROVENANCE.md names them CN and k
        (block,) = read_table_blocks(f, extra_columns=("CN", "k") if "_mu0_" in f.name else ())
        mu, e = block.parameters["mu"], block.parameters["e"]
        did = f"chialvo-sundaresan-2013-mu{mu:g}-e{e:g}"
        meta, df = block_to_dataset(
            block,
            dataset_id=did,
            citation=CITATION,
            access_route=dict(ACCESS, path=ACCESS["folder"] + f.name),
            attribution=ATTRIBUTION,
            licence="BSD-3-Clause (the access route's licence); numbers by Chialvo & Sundaresan (2013)",
        )
        meta.setdefault("provenance", {})["made_by"] = (
            "granmix pipeline run --step tabulated (granmix.pipeline.build.tabulated)"
        )
        out = write_dataset(Path(args.out) / did, meta, df, {f"source/{f.name}": f.read_bytes()})
        print(f"wrote {out} ({len(df)} points)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
