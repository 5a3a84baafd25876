"""The Markdown tables of docs/dem.md's suspension section, from the shipped datasets.

``python scripts/suspension_tables.py [--docs docs/dem.md]`` (after ``scripts/build_suspension_datasets.py``):
prints them, or with ``--docs`` writes them between the ``suspension-variants`` and
``suspension-pairs`` markers of that file.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import granmix.data as gd
from granmix.dem.suspension import suspension_frame
from granmix.reports.markdown import markdown_table


def variant_tables() -> str:
    """One table per liquid variant: eta_r and agitation of each point below jamming."""
    out = []
    rows = [r["id"] for r in gd.list_datasets()]
    for variant in ("ns2015", "ns2015-drag"):
        ids = [i for i in rows if i == f"granmix-dem-{variant}" or i.startswith(f"granmix-dem-{variant}-eta")]
        f = suspension_frame([gd.load(i) for i in ids])
        f = f[f["nu"] < 0.585]
        t = f.assign(
            eta_r=[f"{a:.3g} +- {b:.2g}" for a, b in zip(f["eta_r"], f["eta_r_sem"])],
            T_scaled=[f"{a:.3g}" for a in f["T_scaled"]],
            steady=np.where(f["steady"], "", "flagged"),
        )[["nu", "St", "eta0_star", "shear_rate_star", "eta_r", "T_scaled", "steady"]]
        out.append(f"#### {variant}\n\n" + markdown_table(t.sort_values(["nu", "St"])))
    return "\n\n".join(out)


def pair_tables() -> str:
    """One table per paired dataset of the suspension campaign."""
    out = []
    rows = [r["id"] for r in gd.list_datasets()]
    for i in [i for i in rows if i.startswith("granmix-dem-paired-")]:
        ds = gd.load(i)
        clean = ds.table[ds.table["flags"].fillna("").astype(str).str.strip() == ""]["signal_to_noise"]
        resolved = (
            f"\n\nPairs with no flag: {len(clean)}, resolved by {clean.min():.0f} to {clean.max():.0f} standard errors."
            if len(clean)
            else "\n\nNo pair without a flag."
        )
        out.append(
            f"#### {i} (eta0* = {ds.material.eta0_star:.3g})\n\n"
            + markdown_table(
                ds.table[
                    [
                        "nu",
                        "seed",
                        "tau_star_lubricated",
                        "tau_star_dry",
                        "delta_tau_star",
                        "delta_tau_star_sem",
                        "signal_to_noise",
                        "flags",
                    ]
                ]
            )
            + resolved
        )
    return "\n\n".join(out)


def check_table() -> str:
    """The acceptance checks of each liquid variant (from the datasets' suspension_reference)."""
    lines = ["| variant | check | passed | numbers |", "|---|---|---|---|"]
    findings = []
    for variant in ("ns2015", "ns2015-drag"):
        block = gd.load(f"granmix-dem-{variant}-eta0.00215").metadata["suspension_reference"]
        for name, c in block["acceptance"].items():
            passed = {True: "yes", False: "NO", None: "not reached"}[c["passed"]]
            lines.append(f"| {variant} | {name.replace('_', ' ')} | {passed} | {c['text']} |")
        ag = (block.get("model_findings") or {}).get("agitation")
        if ag:
            findings.append(f"- {variant}: {ag['text']}")
    return (
        "\n".join(lines)
        + "\n\nThe agitation, a finding about the model (eq (26)), not a check of the data:\n\n"
        + "\n".join(findings)
        + "\n\n"
        + boyer_frame_text()
    )


def boyer_frame_text() -> str:
    """The reference and the model in Boyer's frame, mu(J), scored against his law."""
    import granmix
    from granmix.validation.boyer_frame import model_in_boyer_frame, reference_in_boyer_frame, score_against_boyer_law

    rows = [r["id"] for r in gd.list_datasets()]
    out = [
        "In Boyer's own frame, `mu = tau / P_p` against `J = eta0 gammadot / P_p` (RMS and bias of `log10 mu` "
        "about his law, points below jamming):",
        "",
    ]
    faithful = None
    for variant in ("ns2015", "ns2015-drag"):
        ids = [i for i in rows if i == f"granmix-dem-{variant}" or i.startswith(f"granmix-dem-{variant}-eta")]
        pts = reference_in_boyer_frame(suspension_frame([gd.load(i) for i in ids]))
        pts = pts[pts["nu"] < 0.58]
        faithful = pts if variant == "ns2015" else faithful
        s = score_against_boyer_law(pts, variant)
        out.append(
            f"- granmix DEM `{variant}`: {s['rmse_log10_mu']:.3f} RMS, bias {s['bias_log10_mu']:+.3f}, "
            f"{s['n_points']} points, J from {s['J_range'][0]:.2g} to {s['J_range'][1]:.2g}"
        )
    m = granmix.presets.get("ness-sun-2015")
    s = score_against_boyer_law(model_in_boyer_frame(m, faithful), "model")
    out.append(
        "- the model (Table 1's ness-sun-2015 material) at the faithful reference's states, its granular normal "
        f"stress as `P_p`: {s['rmse_log10_mu']:.3f} RMS, bias {s['bias_log10_mu']:+.3f}, J up to "
        f"{s['J_range'][1]:.2g}: below jamming its particle pressure is collisional only (eq (20)), which the "
        "damping of eq (26) removes, so its viscous states leave Boyer's curve"
    )
    return "\n".join(out)


def main():
    import sys

    if "--docs" in sys.argv:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from doc_blocks import write_or_print

        blocks = {"suspension-variants": variant_tables, "suspension-pairs": pair_tables}
        return write_or_print(blocks | {"suspension-checks": check_table})
    print(variant_tables())
    print(pair_tables())
    rows = [r["id"] for r in gd.list_datasets()]
    for i in [i for i in rows if i.startswith("granmix-dem-paired-")]:
        ds = gd.load(i)
        est = ds.metadata["provenance"].get("direct_C_eta", {})
        print(f"\ndirect C_eta of {i} (above nu_c = {ds.material.nu_c}): {json.dumps(est)}")
    ds = gd.load("granmix-dem-bidisperse-dry")
    print(
        "\njamming point:",
        json.dumps({k: v for k, v in ds.metadata["provenance"]["jamming_point"].items() if k != "points"}),
    )
    hours = {}
    for r in gd.list_datasets():
        if r["id"].startswith(("granmix-dem-ns2015", "granmix-dem-bidisperse")):
            hours[r["id"]] = gd.load(r["id"]).metadata["provenance"].get("machine_time_core_hours")
    print("\nmachine time (core-h):", json.dumps(hours), "total", round(sum(v or 0 for v in hours.values()), 2))
    acc = Path(__file__).resolve().parent.parent / "campaigns/suspension/acceptance.json"
    if acc.exists():
        print("\nacceptance:", acc.read_text()[:3000])


if __name__ == "__main__":
    main()
