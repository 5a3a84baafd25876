"""One way to make a dataset folder in a test: :func:`make_dataset`."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from granmix.data.dataset import write_dataset


def make_dataset(
    root: Path,
    dataset_id: str,
    table: pd.DataFrame,
    *,
    material: dict,
    uncertainty: dict | None = None,
    kind: str = "simulated",
    source: str = "made in the test",
    **metadata,
) -> Path:
    """Write ``table`` as dataset ``root/dataset_id`` of ``kind``, with ``uncertainty`` mapping a column
    to the column of its standard errors; any other metadata key may be given."""
    meta = {
        "id": dataset_id,
        "title": f"test data: {dataset_id}",
        "kind": kind,
        "citation": {"authors": "test", "year": 2026, "title": "made in the test"},
        "source": source,
        "material": material,
        "columns": {c: {"unit": "text" if c == "flags" else "-"} for c in table.columns},
        "dimensionless": {"tau_star": "tau d / k_n"},
        "uncertainty": {
            q: {"column": col, "kind": "standard error", "source": "set by the test"}
            for q, col in (uncertainty or {}).items()
        },
        "licence": "CC0",
        "provenance": {"made_by": "the test"},
    }
    meta.update(metadata)
    return write_dataset(Path(root) / dataset_id, meta, table)
