"""The tables of docs/dem.md's ``C_eta`` section, from the shipped datasets and the campaign's checks.

``python scripts/ceta_tables.py [--docs docs/dem.md]``: prints them, or writes them between the
``ceta-results`` markers of that file (the pipeline's ``docs`` step).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import granmix.data as gd
from granmix.fitting.c_eta import eq40_estimators, secant_groups
from granmix.reports.markdown import markdown_table

ROOT = Path(__file__).resolve().parent.parent


def tables() -> str:
    out = []
    checks = ROOT / "campaigns/ceta/checks.json"
    if checks.exists():
        doc = json.loads(checks.read_text())
        out.append("Numerical checks at `nu = 0.60`, `gammadot* = 1e-3` (`campaigns/ceta/checks.json`):\n")
        for kind in ("time_step", "h_min"):
            out += [f"- {c.get('text') or c.get('note')}" for c in doc.get(kind, [])]
        for o in doc.get("overlaps", []):
            vals = ", ".join(f"{v:.3g}" for v in o["overlap_over_hmin_mean"])
            out.append(f"- mean `delta / h_min` at `eta0* = {o['eta0_star']:g}`, {o['time_step']} time step: {vals}")
        out.append("")
    ids = {r["id"] for r in gd.list_datasets()}
    if "granmix-dem-eq40-ns2015" in ids:
        lub = gd.load("granmix-dem-eq40-ns2015")
        pairs = gd.load("granmix-dem-eq40-paired-ns2015") if "granmix-dem-eq40-paired-ns2015" in ids else None
        table, s = eq40_estimators(lub, pairs)
        if len(table):
            cols = [
                c
                for c in (
                    "nu",
                    "n_points",
                    "n_seeds",
                    "rates",
                    "slope_lubricated",
                    "slope_lubricated_err",
                    "granular_slope_model",
                    "C_eta_paper",
                    "C_eta_paper_err",
                    "C_eta_measured",
                    "C_eta_measured_err",
                )
                if c in table
            ]
            out.append("The paper's estimator, eq (40), at `eta0* = 2.15e-4` (`granmix-dem-eq40-ns2015`):\n")
            out.append(markdown_table(table[cols]))
            p = s["paper"]
            out.append(
                f"\nPooled over `nu`: `C_eta` = {p['median']:.4g}, 95 % HDI [{p['hdi95'][0]:.4g}, {p['hdi95'][1]:.4g}]"
                f" (Cochran's p = {p['p_agree']:.2g}); the paper's average over `nu` on these data: "
                f"{s['C_eta_paper_average']:.4g}.\n"
            )
        else:
            out.append(f"The paper's estimator: {s.get('note', 'no line yet')}.\n")
        pending = lub.metadata.get("provenance", {}).get("pending_points") or []
        out.append(f"Points of the `C_eta` campaign still pending: {len(pending)}.\n")
    else:
        out.append("The paper's estimator: its runs at `eta0* = 2.15e-4` have not finished yet.\n")
    from granmix.fitting.config import load_config

    sec = [gd.load(i) for i in load_config()["c_eta"]["secant"] if i in ids]
    table, s = secant_groups(sec)
    out.append(
        "The secant per `eta0*` (paired runs at `gammadot* = 1e-3`, seeds averaged per condition, above `nu_c`):\n"
    )
    out.append(markdown_table(table.drop(columns=["datasets"])))
    for k, g in s["groups"].items():
        out.append(
            f"- `eta0* = {k}`: {g['median']:.4g}, 95 % HDI [{g['hdi95'][0]:.4g}, {g['hdi95'][1]:.4g}] over {g['n']} "
            f"conditions; the conditions agree: {'yes' if g['p_agree'] >= 0.05 else 'no'} (p = {g['p_agree']:.2g})"
        )
    if s.get("across"):
        a = s["across"]
        out.append(
            f"- pooled over the two liquids: {a['median']:.4g}, 95 % HDI [{a['hdi95'][0]:.4g}, {a['hdi95'][1]:.4g}], "
            f"predictive 95 % for a new `eta0*` [{a['predictive95'][0]:.4g}, {a['predictive95'][1]:.4g}]; "
            f"P(first > second) = {s['p_first_above_second']:.3f}"
        )
    out.append("")
    out.append(channel_text(ids))
    out.append("")
    out.append(ladder_text(ids))
    return "\n".join(out)


def channel_text(ids: set) -> str:
    """Where the liquid's excess stress sits: the lubrication forces themselves, or the contacts."""
    import numpy as np

    lines = [
        "Where the liquid's stress sits (stress by channel, protocol version 6; `nu = 0.60`, `gammadot* = 1e-3`):\n",
        "| liquid | runs | tau* | contacts | lubrication | lubrication / (eta0* gammadot*) | contacts per grain | "
        "mean overlap / d |",
        "|---|---|---|---|---|---|---|---|",
    ]
    rows = [("dry partners", "granmix-dem-eq40-bidisperse-dry", None)]
    rows += [(f"eta0* = {i.split('eta')[-1]}", i, None) for i in sorted(ids) if i.startswith("granmix-dem-ceta-ns2015")]
    import json
    from pathlib import Path as _P

    pts = sorted(_P(ROOT / "campaigns/ceta/points").glob("bidisperse-dry_nu0.600_g1e-03_*.json"))
    dry = [json.loads(p.read_text()) for p in pts]
    if dry:
        lines.append(
            f"| dry partners | {len(dry)} | {np.mean([d['tau_star'] for d in dry]):.4g} | "
            f"{np.mean([d.get('tau_star_contacts', d['tau_star']) for d in dry]):.4g} | 0 | - | "
            f"{np.mean([d['contacts_per_particle'] for d in dry if 'contacts_per_particle' in d]):.3g} | "
            f"{np.mean([d['overlap_mean'] for d in dry if 'overlap_mean' in d]):.3g} |"
        )
    for label, i, _ in rows[1:]:
        ds = gd.load(i)
        t = ds.table[(ds.table["nu"] == 0.60) & (ds.table["shear_rate_star"] == 1e-3)]
        if t.empty or "tau_star_lubrication" not in t:
            continue
        x = ds.material.eta0_star * 1e-3
        lines.append(
            f"| {label} | {len(t)} | {t['tau_star'].mean():.4g} | {t['tau_star_contacts'].mean():.4g} | "
            f"{t['tau_star_lubrication'].mean():.3g} | {t['tau_star_lubrication'].mean() / x:.3g} | "
            f"{t['contacts_per_particle'].mean():.3g} | {t['overlap_mean'].mean():.3g} |"
        )
    return "\n".join(lines)


def ladder_text(ids: set) -> str:
    """``tau*_lub - tau*_dry = Y + A Sigma^n`` per ``nu``, over the default config's ladder datasets."""
    from granmix.fitting.c_eta import ladder_analysis, ladder_statement
    from granmix.fitting.config import load_config

    wanted = load_config(None)["c_eta"].get("ladder") or []
    paired = [gd.load(i) for i in wanted if i in ids]
    cond, fits = ladder_analysis(paired) if paired else (None, [])
    if not fits:
        return "The eta0* ladder: no paired runs yet."
    lines = [
        "The `eta0*` ladder, `tau*_lub - tau*_dry = Y + A Sigma^n` with `Sigma = eta0* gammadot*` (eq (36): "
        f"`Y = 0`, `n = 1`), over {len(paired)} paired datasets of the liquid "
        f"({len(wanted) - len(paired)} more pending):\n"
    ]
    lines += [f"- {ladder_statement(f)}" for f in fits]
    return "\n".join(lines)


def main() -> int:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from doc_blocks import write_or_print

    return write_or_print({"ceta-results": tables})


if __name__ == "__main__":
    raise SystemExit(main())
