"""One dataset from one-liquid datasets of the same grains: each row's ``eta0*`` in an ``eta0_star`` column.

A campaign that changes only the liquid from run to run (the viscous map, the ``eta0*`` ladder)
was collected as one dataset per ``eta0*``, each repeating the same metadata. :func:`merge_liquids`
puts the rows together and states the metadata once; ``ID[eta0_star=V]``
(:meth:`granmix.data.dataset.Dataset.rows_at_eta0`) gives one liquid's rows back.
"""

from __future__ import annotations

import json

import pandas as pd

__all__ = ["merge_liquids", "ETA0_COLUMN"]

#: what the column says
ETA0_COLUMN = {"unit": "-", "description": "the liquid's viscosity eta0 / sqrt(rho_p d k_n) the row was run at"}
#: provenance numbers that add up over the liquids' runs
_SUMS = ("machine_time_core_hours", "machine_time_withdrawn_core_hours")
#: provenance entries that name a protocol (one per liquid: kept as a mapping eta0* -> name)
_PROTOCOLS = ("protocol", "lubricated_protocol")


def merge_liquids(
    parts: list[tuple[float, dict, pd.DataFrame]], dataset_id: str, base: str, note: str = ""
) -> tuple[dict, pd.DataFrame]:
    """The metadata and table of one dataset from ``parts``, one ``(eta0*, metadata, table)`` per liquid.

    The first part's metadata is the template. Its material loses ``eta0`` (the column states it per
    row); each protocol entry keeps the first part's settings with ``eta0_star`` per row, and the
    protocol of each liquid is named under ``<entry>_of_eta0_star``. Per provenance key: mappings
    (the points) are merged, lists joined, the machine times summed, and anything else kept when
    every part says the same, else listed per ``eta0*``.
    """
    parts = sorted(parts, key=lambda x: x[0])
    meta = json.loads(json.dumps(parts[0][1]))  # a deep copy of the first as the template
    first_proto = meta["provenance"].get("protocol") or meta["provenance"].get("lubricated_protocol") or {}
    meta["id"] = dataset_id
    meta["title"] = meta["title"].replace(
        f"protocol '{first_proto.get('name')}'", f"protocol '{base}' at {len(parts)} values of eta0* (column eta0_star)"
    )
    names = [
        (m["provenance"].get("protocol") or m["provenance"].get("lubricated_protocol") or {}).get("name")
        for _, m, _ in parts
    ]
    if isinstance(meta.get("source"), str) and first_proto.get("name"):
        meta["source"] = meta["source"].replace(
            f"'{first_proto['name']}'", f"'{base}' at each row's eta0* ('{names[0]}' to '{names[-1]}')"
        )
    meta["material"] = {k: v for k, v in meta["material"].items() if k != "eta0"}
    description = ETA0_COLUMN["description"] + (f" ({note})" if note else "")
    meta["columns"] = dict(meta["columns"], eta0_star=dict(ETA0_COLUMN, description=description))
    prov: dict = {}
    for key in parts[0][1]["provenance"]:
        values = [m["provenance"].get(key) for _, m, _ in parts]
        if key in _PROTOCOLS:
            prov[key] = dict(values[0], name=f"{base} at the row's eta0*", eta0_star=None)
            prov[f"{key}_of_eta0_star"] = {f"{e:g}": v["name"] for (e, _, _), v in zip(parts, values)}
        elif key in _SUMS:
            prov[key] = round(sum(float(v or 0.0) for v in values), 6)
        elif all(v == values[0] for v in values):
            prov[key] = values[0]
        elif all(isinstance(v, dict) for v in values):
            prov[key] = {k: x for v in values for k, x in v.items()}
        elif all(isinstance(v, list) for v in values):
            prov[key] = [x for v in values for x in v]
        else:
            prov[key] = {f"{e:g}": v for (e, _, _), v in zip(parts, values)}
    meta["provenance"] = prov
    tables = [t.assign(eta0_star=e) for e, _, t in parts]
    return meta, pd.concat(tables, ignore_index=True)
