"""The old dataset ids and what replaced them (``granmix/data/aliases.json``).

``python -m granmix.pipeline.build.aliases``: the one-liquid datasets of the viscous map
(``granmix-dem-viscous-<protocol>``) and of the ``eta0*`` ladder (``granmix-dem-ceta-<protocol>``
and ``granmix-dem-ceta-paired-<protocol>``), shipped before 0.1.0, are now the rows of one dataset
each at their ``eta0*``. :mod:`granmix.data.registry` resolves an old id to its rows with a
``FutureWarning``, so a user's config keeps working.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from granmix import products
from granmix._atomic import write_text_atomic
from granmix._repository import ROOT
from granmix.pipeline.build import ceta, viscous

WHY = "a campaign's one-liquid datasets became one dataset with an eta0_star column"


def aliases_document(root: Path = ROOT) -> dict:
    """Every old id with the selector of the rows that replaced it, from the campaigns' plans."""
    old = viscous.old_ids(root / "campaigns/viscous") | ceta.old_ids(root / "campaigns/ceta")
    return {
        "what": "old dataset ids and what replaced them; granmix.data.registry resolves them with a FutureWarning",
        "aliases": {k: {"id": v, "why": WHY} for k, v in sorted(old.items())},
    }


def main(argv: list[str] | None = None) -> int:
    """Write the aliases (``python -m granmix.pipeline.build.aliases``)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(products.DATASET_ALIASES.path(ROOT / "granmix/data")))
    args = ap.parse_args(argv)
    doc = aliases_document()
    write_text_atomic(Path(args.out), json.dumps(doc, indent=1) + "\n")
    print(f"{args.out}: {len(doc['aliases'])} old ids")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
