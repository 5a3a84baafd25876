"""The Markdown tables of docs/dem.md's viscous-map section, from the shipped datasets.

``python scripts/viscous_tables.py [--docs docs/dem.md]`` (after ``scripts/build_viscous_datasets.py``):
prints them, or with ``--docs`` writes them between the ``viscous-map`` markers of that file.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import granmix.data as gd
from granmix.dem.suspension import suspension_frame
from granmix.reports.markdown import markdown_table
from granmix.reports.sections import viscous_map_table

PREFIX = "granmix-dem-viscous-ns2015"


def map_text() -> str:
    """The per-nu fits, the statements of the summary, and every point with its softness."""
    ids = sorted(r["id"] for r in gd.list_datasets() if r["id"].startswith(PREFIX))
    if not ids:
        return "No viscous-map dataset is shipped yet."
    dss = [gd.load(i) for i in ids]
    summary = dss[0].metadata["viscous_map"]
    f = suspension_frame(dss)
    pts = f.assign(
        Sigma=[f"{a * b:.2g}" for a, b in zip(f["eta0_star"], f["shear_rate_star"])],
        eta_r=[f"{a:.4g} +- {b:.2g}" for a, b in zip(f["eta_r"], f["eta_r_sem"])],
        delta_over_hmin=[f"{v:.2g}" for v in f["delta_over_hmin"]],
        steady=np.where(f["steady"], "", "flagged"),
    )[["nu", "St", "eta0_star", "shear_rate_star", "Sigma", "eta_r", "delta_over_hmin", "steady"]]
    pending = summary.get("pending_points") or 0
    from granmix.dem.viscous_map import viscous_fits
    from granmix.validation.model_findings import bagnold_findings, crossover_findings

    model = crossover_findings(viscous_fits(summary), dss[0].material) + bagnold_findings(
        summary.get("inertial") or {}, dss[0].material
    )
    return "\n".join(
        [
            f"{len(ids)} lubricated datasets (`{PREFIX}-eta*`, one per `eta0*`) and their dry partners "
            f"(`granmix-dem-viscous-bidisperse-dry`)"
            + (f"; {pending} planned points not run yet." if pending else "."),
            "",
            markdown_table(viscous_map_table(summary)),
            "",
            *[f"- {t}" for t in summary["text"]],
            "",
            f"What the map says about the model (`{dss[0].material.name}` material; stresses in units of the small "
            "diameter, as every stress of this packing):",
            "",
            *[f"- {f['text']} ({f['equation']})" for f in model],
            "",
            "Every point (`delta_over_hmin`: the mean contact overlap over the lubrication's minimum gap, measured):",
            "",
            markdown_table(pts.sort_values(["nu", "St"])),
        ]
    )


def main() -> int:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from doc_blocks import write_or_print

    return write_or_print({"viscous-map": map_text})


if __name__ == "__main__":
    raise SystemExit(main())
