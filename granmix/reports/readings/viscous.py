"""The Markdown tables of docs/dem.md's viscous-map section, from the shipped datasets.

``granmix.reports.readings.viscous [--docs docs/dem.md]`` (after ``granmix.pipeline.build.viscous``):
prints them, or with ``--docs`` writes them between the ``viscous-map`` markers of that file.
"""

from __future__ import annotations

import numpy as np

import granmix.data as gd
from granmix.analysis.suspension import suspension_frame
from granmix.reports.markdown import markdown_table
from granmix.reports.sections import viscous_map_table

#: the viscous map's lubricated runs, every eta0* in one dataset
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
    from granmix.analysis.viscous_map import viscous_fits
    from granmix.validation.model_findings import bagnold_findings, crossover_findings

    model = crossover_findings(viscous_fits(summary), dss[0].material) + bagnold_findings(
        summary.get("inertial") or {}, dss[0].material
    )
    return "\n".join(
        [
            f"The lubricated runs (`{PREFIX}`, {f['eta0_star'].nunique()} values of `eta0*`, one per row in its "
            "column `eta0_star`) and their dry partners (`granmix-dem-viscous-bidisperse-dry`)"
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


def _list(items: list[str]) -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def reading_text() -> str:
    """What the map says, each number taken from the shipped map (and the suspension campaign's limit).

    The bullets name their control (``delta / h_min``, ``St``, the distance from jamming) and say
    whether a miss is the data's or the check's; a rebuild rewrites them with the tables.
    """
    from granmix.analysis.suspension import HARD_LIMIT, VISCOUS_ST_MAX
    from granmix.data.laws import BOYER_2011

    ids = sorted(r["id"] for r in gd.list_datasets() if r["id"].startswith(PREFIX))
    if not ids:
        return "No viscous-map dataset is shipped yet."
    summary = gd.load(ids[0]).metadata["viscous_map"]
    by_nu = summary["by_nu"]
    out = []
    # 1. softness: what the overlaps were, and what a tenfold Sigma did to eta_r
    pts = [(float(k), q) for k, e in by_nu.items() for q in e["points"] if q["at_map_sigma"] and q["steady"]]
    low = [q["delta_over_hmin"] for _, q in pts if q["St"] <= VISCOUS_ST_MAX * 1.02]
    top = max(pts, key=lambda t: t[1]["delta_over_hmin"])
    tests = [t for t in summary["softness"] if t.get("z") is not None]
    calm = [t for t in tests if abs(t["z"]) < 2]
    moved = [t for t in tests if abs(t["z"]) >= 2]
    unsteady = [t for t in summary["softness"] if t.get("z") is None]

    def moves(t):
        return (
            f"{t['nu']:g} ({t['delta_over_hmin_map']:.2g} -> {t['delta_over_hmin_repeat']:.2g}: x{t['ratio']:.3g}, "
            f"`z` = {t['z']:.1f})"
        )

    hard_ok = max(low) <= HARD_LIMIT
    text = "- **Softness** (control: `delta / h_min`, the mean overlap over the lubrication's minimum gap). " + (
        f"The plan's target `delta / h_min <= {HARD_LIMIT:g}` was "
        + ("reached" if hard_ok else "not reached")
        + f": the measured overlaps are {min(low):.2g} to {max(low):.2g} at `St <= {VISCOUS_ST_MAX:g}` and up to "
        f"{top[1]['delta_over_hmin']:.2g} at `St = {top[1]['St']:.3g}` (`nu = {top[0]:g}`), where the inertial "
        "stress, not `Sigma`, sets `p*`. "
    )
    if calm:
        text += (
            "A tenfold `Sigma` moves `eta_r` by less than two errors at `nu` = "
            + _list([moves(t) for t in calm])
            + ": there the softness does not matter. "
        )
    if moved:
        text += "It moves it beyond two errors at " + _list([moves(t) for t in moved]) + ". "
    if unsteady:
        text += (
            "At "
            + _list([f"`nu = {t['nu']:g}`" for t in unsteady])
            + " the repeat did not reach a steady state (no test). "
        )
    if moved:
        text += "Near jamming softness is a control of its own: these points are softer than their `St` says."
    out.append(text.rstrip())
    # 2. the viscous limit, against the suspension campaign's independent one, and alpha against zero
    fits = {float(k): e for k, e in by_nu.items() if e.get("viscous_limit")}
    sus = None
    if "granmix-dem-ns2015" in {r["id"] for r in gd.list_datasets()}:
        acc = gd.load("granmix-dem-ns2015").metadata["suspension_reference"]["acceptance"]["viscous_limit"]
        sus = {float(k): v for k, v in (acc.get("by_nu") or {}).items()}
    text = "- **The viscous limit** `eta_r = eta_v (1 + alpha St)` over `St <= " + f"{VISCOUS_ST_MAX:g}`"
    both = sorted(set(fits) & set(sus or {}))
    if both:
        parts = []
        for nu in both:
            a, b = fits[nu], sus[nu]
            z = (a["eta_v"] - b["eta_v"]) / np.hypot(a["eta_v_err"], b["eta_v_err"])
            parts.append(
                f"at {nu:g}, `eta_v = {a['eta_v']:.3g} +- {a['eta_v_err']:.2g}` against the suspension campaign's "
                f"independent `{b['eta_v']:.3g} +- {b['eta_v_err']:.2g}` (other packings, other `Sigma`; "
                f"`z` = {z:.1f}, "
                + ("within 2 standard errors" if abs(z) < 2 else "more than 2 standard errors apart")
                + ")"
            )
        text += ": " + "; ".join(parts) + "."
    else:
        text += "."
    flat = [nu for nu, e in fits.items() if abs(e["alpha"]) < 2 * e["alpha_err"]]
    if flat:
        text += (
            f" At {_list([f'{nu:g}' for nu in flat])} `alpha` is not resolved from zero up to `St = {VISCOUS_ST_MAX:g}`"
            ", so the crossover from the fit alone is only bounded (below); whether the plateau reaches further "
            "is not measured."
        )
    widened = [f"{nu:g} (x{e['error_scale']:.2g})" for nu, e in sorted(fits.items()) if e.get("error_scale", 1) > 1]
    if widened:
        out.append(text)
        text = (
            f"- **Errors widened for the scatter** (reduced chi-square above 1; both `eta_v` and `alpha`, by "
            f"`sqrt(reduced chi2)`, the one rule of every fit of this law): {_list(widened)}."
        )
    out.append(text)
    # 2b. the crossover three ways: the fit, the DEM's own levels, Boyer's viscous level
    cross = summary.get("crossover") or {}
    if cross:
        rows = []
        for k in sorted(cross, key=float):
            c = cross[k]
            fit = f"{c['St_fit']:.3g} +- {c['St_fit_err']:.2g}" if c.get("St_fit") is not None else "-"
            boy = f"{c['St_boyer_level']:.3g} (x{c['reference_factor']:.2g})" if "St_boyer_level" in c else "-"
            rows.append(
                f"`nu` = {c['nu']:g}: {fit} from the fit, {c['St_own_levels']:.3g} +- "
                f"{c['St_own_levels_err']:.2g} from the DEM's own levels, {boy} with Boyer's `eta_s`"
            )
        factors = [cross[k]["reference_factor"] for k in cross if "reference_factor" in cross[k]]
        out.append(
            "- **The viscous-to-inertial crossover** `St_c = eta_v / B` (`eta_r = eta_v + B St`, `B` the Bagnold "
            "coefficient), three ways: "
            + "; ".join(rows)
            + ". The last two share the dry partners' measured `B`; their ratio `eta_s / eta_v` is the part of a "
            "crossover gap that is the reference viscosity's, not the inertial branch's"
            + (f": x{min(factors):.2g} to x{max(factors):.2g} here." if factors else ".")
        )
    # 3. points at the map's Sigma that did not reach a steady state
    bad = [(float(k), q["St"]) for k, e in by_nu.items() for q in e["points"] if q["at_map_sigma"] and not q["steady"]]
    if bad:
        groups: dict = {}
        for nu, st in bad:
            groups.setdefault(nu, []).append(f"{st:.2g}")
        out.append(
            "- **Not steady at the map's `Sigma`**: "
            + "; ".join(f"`nu = {nu:g}` at `St` {_list(v)}" for nu, v in groups.items())
            + " (flagged, left out of every fit); they need longer runs."
        )
    # 4. Boyer's law at the same distance from jamming, and its far-field part
    comp = {nu: e["boyer"] for nu, e in fits.items() if (e.get("boyer") or {}).get("compared")}
    if comp:
        within = [nu for nu, b in comp.items() if 0.5 <= b["ratio"] <= 2]
        below = [nu for nu, b in comp.items() if b["ratio"] < 0.5]
        text = (
            "- **Boyer's `eta_s`** at the same distance from the measured jamming point (`nu_J` = "
            f"{summary['nu_J']:.4f}, Boyer's `phi_m` = {BOYER_2011['phi_m']:g}): the map's `eta_v` is "
            + "; ".join(f"x{comp[nu]['ratio']:.2g} of it at {nu:g}" for nu in sorted(comp))
            + "."
        )
        if within:
            text += f" Within a factor 2 at {_list([f'{nu:g}' for nu in within])}."
        if below:
            far = []
            for nu in below:
                phi = comp[nu]["phi_boyer"]
                ff = 1.0 + 2.5 * phi / (1.0 - phi / BOYER_2011["phi_m"])
                far.append((nu, ff, fits[nu]["eta_v"]))
            above = [t for t in far if t[1] > t[2]]
            text += (
                f" More than a factor 2 below it at {_list([f'{nu:g}' for nu in below])}. Boyer's law holds for "
                "experiments; this reference has only near-neighbour lubrication. Its far-field part alone, "
                "`1 + 2.5 phi / (1 - phi / phi_m)`, is "
                + "; ".join(f"{ff:.2g} at {nu:g} (map: {ev:.3g})" for nu, ff, ev in far)
                + (
                    ": larger than the map's whole `eta_v`, so the miss far from jamming is in the data's physics "
                    "(no long-range hydrodynamics), not in the check."
                    if len(above) == len(far)
                    else "."
                )
            )
        out.append(text)
    # 5. does the additive law carry through the crossover?
    every = {float(k): e["all_St"] for k, e in by_nu.items() if e.get("all_St")}
    if every:
        ok = sorted(nu for nu, a in every.items() if a["reduced_chi2"] <= 2)
        no = sorted(nu for nu, a in every.items() if a["reduced_chi2"] > 2)
        text = "- **The additive law `eta_v (1 + alpha St)` over every `St`** (control: `St`, through the crossover)"
        if ok:
            chis = [every[nu]["reduced_chi2"] for nu in ok]
            text += (
                f" carries through at {_list([f'{nu:g}' for nu in ok])} (reduced chi-square {min(chis):.2f} to "
                f"{max(chis):.2f})"
            )
        if no:
            misses = [f"{nu:g} ({every[nu]['reduced_chi2']:.2g})" for nu in no]
            text += (" and" if ok else "") + f" not at {_list(misses)}"
        out.append(text + ".")
    return "\n".join(out)


#: the blocks of ``docs/dem.md`` this module writes: marker name -> the function making its Markdown
DOCS_BLOCKS = {"viscous-map": map_text, "viscous-reading": reading_text}
