"""The Markdown tables of docs/dem.md's suspension section, from the shipped datasets.

``granmix.reports.readings.suspension [--docs docs/dem.md]`` (after ``granmix.pipeline.build.suspension``):
prints them, or with ``--docs`` writes them between the ``suspension-variants`` and
``suspension-pairs`` markers of that file.
"""

from __future__ import annotations

import json

import numpy as np

import granmix.data as gd
from granmix._repository import ROOT
from granmix.analysis.suspension import suspension_frame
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


def _frame(variant: str):
    rows = [r["id"] for r in gd.list_datasets()]
    ids = [i for i in rows if i == f"granmix-dem-{variant}" or i.startswith(f"granmix-dem-{variant}-eta")]
    return suspension_frame([gd.load(i) for i in ids])


def _time_step_check(nu: float = 0.55) -> str | None:
    """The faithful variant at ``t_c / 25`` against ``t_c / 50`` (same state and seed), from the campaign's points."""
    pts = ROOT / "campaigns/suspension-v6/points"
    coarse, fine = (
        pts / f"ns2015_nu{nu:.3f}_g1e-03_s1_N500_e7_dt0.04.json",
        pts / f"ns2015_nu{nu:.3f}_g1e-03_s1_N500_e7.json",
    )
    if not (coarse.exists() and fine.exists()):
        return None
    a, b = json.loads(coarse.read_text()), json.loads(fine.read_text())
    z = (a["tau_star"] - b["tau_star"]) / np.hypot(a["tau_star_sem"], b["tau_star_sem"])
    return (
        f"- **Time step** (control: `dt / t_c`). At `nu = {nu:g}`, `gammadot* = 1e-3`, `eta0* = 2.15e-4`, seed 1: "
        f"`t_c / 25` gives `tau* = {a['tau_star']:.4g} +- {a['tau_star_sem']:.2g}` against "
        f"`{b['tau_star']:.4g} +- {b['tau_star_sem']:.2g}` at `t_c / 50` (`z` = {z:.1f}"
        + (", no shift resolved" if abs(z) < 2 else ", a shift")
        + f"), in {a['wall_time_s']:.0f} s of machine time against {b['wall_time_s']:.0f} s "
        f"(`campaigns/suspension-v6`). One state only; the shipped points keep `t_c / 50` where the lubrication "
        "allows it."
    )


def jamming_text() -> str:
    """The measured jamming point of the suspension packing (its dry partners) beside Table 1's ``nu_c``."""
    from granmix.model import presets

    jp = gd.load("granmix-dem-ns2015-eta0.00215").metadata["suspension_reference"]["jamming_point"]
    table1 = presets.get("ness-sun-2015")
    return (
        "The measured jamming point of this packing (its dry partners; `p* = a (nu - nu_J)^(2/3)`, "
        "`granmix.analysis.jamming.jamming_point`): "
        f"`nu_J = {jp['nu_J']:.4f}` (interval {jp['nu_J_low']:.4f} to {jp['nu_J_high']:.4f}), `a = {jp['a']:.3g}`, "
        f"from {jp['n']} points (chi2 {jp['chi2']:.1f} on {jp['dof']} dof). Table 1 gives `nu_c = {table1.nu_c:g}` "
        f"for `mu = {table1.mu:g}`."
    )


def machine_hours() -> dict[str, float | None]:
    """Each shipped suspension dataset's machine time in core-hours (None where not recorded)."""
    return {
        r["id"]: gd.load(r["id"]).metadata["provenance"].get("machine_time_core_hours")
        for r in gd.list_datasets()
        if r["id"].startswith(("granmix-dem-ns2015", "granmix-dem-bidisperse"))
    }


def machine_time_text() -> str:
    """The machine time of the shipped suspension points, from each dataset's provenance."""
    hours = machine_hours()
    known = [h for h in hours.values() if h is not None]
    missing = [k for k, h in hours.items() if h is None]
    return (
        f"Machine time of the shipped points: {sum(known):.2f} core-hours over {len(known)} datasets "
        "(one core each, two at a time)" + (f"; not recorded for {', '.join(missing)}" if missing else "") + "."
    )


def reading_text() -> str:
    """What the suspension campaign says, each number taken from the shipped datasets and the campaign.

    Each bullet names the control it varies (distance from jamming, ``St``, the stress scale at
    one ``St``, the time step) and whether a miss is the data's or the check's.
    """
    from granmix.analysis.suspension import BOYER_MIN_DISTANCE, HARD_LIMIT, VISCOUS_ST_MAX
    from granmix.data.laws import BOYER_2011, boyer_relative_viscosity

    out = []
    names = {"ns2015": "faithful (`ns2015`)", "ns2015-drag": "drag (`ns2015-drag`)"}
    blocks = {v: gd.load(f"granmix-dem-{v}-eta0.00215").metadata["suspension_reference"] for v in names}
    nu_J = blocks["ns2015"]["jamming_point"]["nu_J"]

    def boyer(nu):
        return float(boyer_relative_viscosity(BOYER_2011["phi_m"] - (nu_J - nu)))

    # 1. the viscous limit against Boyer's law, and the states nearest jamming
    parts = []
    for v, name in names.items():
        acc = blocks[v]["acceptance"]
        vl, bf = acc["viscous_limit"], acc["boyer_factor_2"]
        fits = vl.get("by_nu") or {}
        if fits:
            parts.append(
                f"the {name} variant has a viscous limit at `nu` = "
                + ", ".join(
                    f"{k} (`eta_v = {e['eta_v']:.3g} +- {e['eta_v_err']:.2g}` from {e['n']} points with "
                    f"`delta / h_min <= {HARD_LIMIT:g}`)"
                    for k, e in fits.items()
                )
                + (
                    ", "
                    + ", ".join(f"x{r:.2g}" for r in bf.get("ratio", []))
                    + " of Boyer's `eta_s` at the same distance from jamming: "
                    + ("within" if bf["passed"] else "outside")
                    + " the factor 2"
                    if bf.get("ratio")
                    else ""
                )
            )
        else:
            parts.append(
                f"the {name} variant has no viscous limit: fewer than two steady points with "
                f"`delta / h_min <= {HARD_LIMIT:g}` at `St <= {VISCOUS_ST_MAX:g}` (so no Boyer comparison)"
            )
    text = (
        "- **Against Boyer's law** (control: the distance from jamming, `nu_J` = "
        f"{nu_J:.4f}): " + "; ".join(parts) + ". "
    )
    near = []
    for v, name in names.items():
        f = _frame(v)
        f = f[f["steady"] & (f["St"] <= VISCOUS_ST_MAX * 1.02) & (f["nu"] < nu_J - BOYER_MIN_DISTANCE)]
        if f.empty:
            continue
        nu = float(f["nu"].max())
        g = f[np.isclose(f["nu"], nu)]
        eb = boyer(nu)
        near.append(
            f"{name}: `eta_r` {g['eta_r'].min():.3g} to {g['eta_r'].max():.3g} (x{g['eta_r'].min() / eb:.2g} to "
            f"x{g['eta_r'].max() / eb:.2g}) with `delta / h_min` {g['delta_over_hmin'].min():.2g} to "
            f"{g['delta_over_hmin'].max():.2g}"
        )
    if near:
        text += (
            f"At `nu = {nu:g}`, {nu_J - nu:.3f} below jamming, against Boyer's {boyer(nu):.3g} at `St <= "
            f"{VISCOUS_ST_MAX:g}`: " + "; ".join(near) + ". There the contact network carries the stress, and its "
            "level moves with the grains' softness (next bullets): a miss of the data's physics, not of the check."
        )
    out.append(text)
    # 2. the agitation against eq (26)'s damping: the lowest St against the highest, with their errors
    ag, trend = [], {}
    for v, name in names.items():
        a = (blocks[v].get("model_findings") or {}).get("agitation")
        if not a:
            continue
        f = _frame(v)
        g = f[f["steady"] & np.isclose(f["nu"], a["nu"])].sort_values("St")
        lo, hi = g.iloc[0], g.iloc[-1]
        z = (lo["T_scaled"] - hi["T_scaled"]) / np.hypot(lo["T_scaled_sem"], hi["T_scaled_sem"])
        trend[v] = "grows" if z >= 2 else ("falls" if z <= -2 else "flat")
        model = sorted(a["points"], key=lambda q: q["St"])
        ag.append(
            f"{name}: `T / (d gammadot)^2` = {lo['T_scaled']:.3g} +- {lo['T_scaled_sem']:.2g} at `St = {lo['St']:.2g}` "
            f"and {hi['T_scaled']:.3g} +- {hi['T_scaled_sem']:.2g} at `St = {hi['St']:.2g}` (`z` = {z:.1f}: "
            + {"grows": "it grows as `St` falls", "falls": "it falls with `St`", "flat": "flat within the errors"}[
                trend[v]
            ]
            + f"; the model: {model[0]['model']:.2g} and {model[-1]['model']:.2g})"
        )
    if ag:
        out.append(
            f"- **The agitation** (control: `St`, at `nu = {a['nu']:g}`). The model's eq (26) damping makes it fall "
            "by orders of magnitude as `St` falls; the DEM's does not fall: "
            + "; ".join(ag)
            + ". A one-body Stokes drag of the size the model assumes does not calm the grains at these "
            "concentrations: the contacts keep them agitated. A finding about the model, not a check of the data."
            if all(t != "falls" for t in trend.values())
            else "- **The agitation** (control: `St`): " + "; ".join(ag) + "."
        )
    # 3. hard-particle scaling: one St, two stress scales
    hp = []
    for v, name in names.items():
        h = blocks[v].get("hard_particle_scaling") or {}
        f = _frame(v)
        for q in h.get("equal_St_pairs", []):

            def dh(eta0, rate, nu=q["nu"]):
                m = f[
                    np.isclose(f["nu"], nu) & np.isclose(f["eta0_star"], eta0) & np.isclose(f["shear_rate_star"], rate)
                ]
                return f"{m['delta_over_hmin'].iloc[0]:.2g}" if len(m) else "?"

            stress = (q["eta_r_b"] * q["eta0_star_b"] * q["gammadot_b"]) / (
                q["eta_r_a"] * q["eta0_star_a"] * q["gammadot_a"]
            )
            hp.append(
                f"{name} at `nu = {q['nu']:g}`, `St = {q['St']:.2g}`: `eta_r = {q['eta_r_a']:.3g} +- "
                f"{q['eta_r_sem_a']:.2g}` at `(eta0*, gammadot*) = ({q['eta0_star_a']:g}, {q['gammadot_a']:g})` "
                f"(`delta / h_min` {dh(q['eta0_star_a'], q['gammadot_a'])}) against `{q['eta_r_b']:.3g} +- "
                f"{q['eta_r_sem_b']:.2g}` at `({q['eta0_star_b']:g}, {q['gammadot_b']:g})` (`delta / h_min` "
                f"{dh(q['eta0_star_b'], q['gammadot_b'])}, a stress {stress:.3g} times larger): `z` = {q['z']:.1f}, "
                + ("it holds" if abs(q["z"]) < 2 else "it fails")
            )
        # the equal-St states with no test: one of the two points is not steady
        for (nu, st), g in f.groupby([f["nu"].round(6), f["St"].round(4)]):
            if g["eta0_star"].nunique() > 1 and not g["steady"].all():
                if any(
                    np.isclose(q["nu"], nu) and np.isclose(q["St"], st, rtol=1e-3) for q in h.get("equal_St_pairs", [])
                ):
                    continue
                bad = g[~g["steady"]].iloc[0]
                hp.append(
                    f"{name} at `nu = {nu:g}`, `St = {st:.2g}`: no test, its point at `({bad['eta0_star']:g}, "
                    f"{bad['shear_rate_star']:g})` is not steady"
                )
    if hp:
        out.append(
            "- **Hard-particle scaling** (control: the stress scale `eta0* gammadot*` at one `St`; for rigid grains "
            "`eta_r` depends on `nu` and `St` only): " + "; ".join(hp) + ". Where it fails the grains are soft on "
            "the scale of the overlaps the liquid pushes them into, and `eta_r` depends on the stress level, not on "
            "`St` alone; every table row gives its `(eta0*, gammadot*)`."
        )
    ts = _time_step_check()
    if ts:
        out.append(ts)
    return "\n".join(out)


#: the blocks of ``docs/dem.md`` this module writes: marker name -> the function making its Markdown
DOCS_BLOCKS = {
    "suspension-variants": variant_tables,
    "suspension-pairs": pair_tables,
    "suspension-reading": reading_text,
    "suspension-jamming": jamming_text,
    "suspension-machine-time": machine_time_text,
    "suspension-checks": check_table,
}
