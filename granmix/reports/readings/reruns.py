"""The campaigns re-run at protocol version 6 against their originals, for docs/dem.md.

``granmix.reports.readings.reruns [--docs docs/dem.md]``: prints the block, or with ``--docs`` writes
it between the ``dry-rerun`` markers of that file. For each campaign whose plan names a re-run
(``superseded_by``), from the comparisons the shipped datasets carry (``provenance.rerun``, written
by :func:`granmix.dem.rerun.rerun_comparison` when the dataset was collected).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import granmix.data as gd
from granmix._repository import ROOT
from granmix.dem.plan import load_plan

CAMPAIGNS = ROOT / "campaigns"


def expected_rms(states: list[dict], q: str) -> float | None:
    """The RMS of the shifts if the new errors are honest: each old run, as long as its re-run, has the same true error.

    A state's shift ``(new - old) / hypot(se_new, se_old)`` then has variance
    ``2 se_new^2 / (se_new^2 + se_old^2) = 2 / (1 + 1 / k^2)`` with ``k = se_new / se_old`` (its
    ``sem_ratio``): above 1 where the old error is too small.
    """
    if not states:
        return None
    k = np.array([s[f"{q}_sem_ratio"] for s in states])
    return float(np.sqrt(np.mean(2.0 / (1.0 + 1.0 / k**2))))


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.2f}"


def shipped_rerun_states(counts: dict[str, int] | None = None) -> dict[str, dict[str, dict]]:
    """``{re-run name: {point key: state}}`` from the ``provenance.rerun`` of every shipped dataset.

    Read from the datasets, not the campaigns: the table then describes the points shipped, even
    while a re-run writes new ones. A state is a re-run point with an original to compare; a
    point new in the re-run has none. ``counts``, if given, receives the number of re-run points
    shipped per re-run (``n_rerun``), states or not.
    """
    out: dict[str, dict[str, dict]] = {}
    for info in gd.list_datasets():
        did = info["id"] if isinstance(info, dict) else info
        rerun = (gd.load(did).metadata.get("provenance") or {}).get("rerun")
        if rerun:
            out.setdefault(rerun["rerun"], {}).update({s["key"]: s for s in rerun.get("states", [])})
            if counts is not None:
                counts[rerun["rerun"]] = counts.get(rerun["rerun"], 0) + int(rerun.get("n_rerun", 0))
    return out


def rerun_text(campaigns: Path = CAMPAIGNS) -> str:
    """A table: per re-run campaign, points re-run, the median new/old standard error, the RMS shift."""
    n_shipped: dict[str, int] = {}
    shipped = shipped_rerun_states(n_shipped)
    rows = []
    for plan_file in sorted(campaigns.glob("*/campaign.json")):
        plan = load_plan(plan_file.parent)
        if not plan.get("superseded_by"):
            continue
        states = list(shipped.get(plan["superseded_by"], {}).values())
        steady = [s for s in states if s["steady_in_both"]]
        independent = [s for s in steady if not s.get("same_trajectory")]

        def med(q: str) -> float | None:
            return float(np.median([s[f"{q}_sem_ratio"] for s in steady])) if steady else None

        def rms(q: str) -> float | None:
            return float(np.sqrt(np.mean([s[f"{q}_shift_z"] ** 2 for s in independent]))) if independent else None

        def mean(q: str) -> str:
            z = np.array([s[f"{q}_shift_z"] for s in independent])
            if z.size < 2:
                return "-"
            return f"{z.mean():+.2f} +- {z.std(ddof=1) / np.sqrt(z.size):.2f}"

        rows.append(
            f"| `{plan_file.parent.name}` | `{plan['superseded_by']}` | "
            f"{n_shipped.get(plan['superseded_by'], 0)} of {len(plan['points'])} | {len(states)} | {len(steady)} | "
            f"{len(independent)} | {_num(med('tau_star'))} | {_num(med('p_star'))} | "
            f"{_num(rms('tau_star'))} | {_num(rms('p_star'))} | "
            f"{_num(expected_rms(independent, 'tau_star'))}, {_num(expected_rms(independent, 'p_star'))} | "
            f"{mean('tau_star')} | {mean('p_star')} |"
        )
    if not rows:
        return "No campaign has a re-run yet."
    head = (
        "| campaign | re-run | points re-run and shipped | of them with an original to compare | steady in both runs | "
        "of them independent trajectories | "
        "new / old sem, `tau*` (median) | new / old sem, `p*` | RMS shift, `tau*` (combined se) | RMS shift, `p*` | "
        "RMS to expect, `tau*`, `p*` | mean shift, `tau*` (+- its se) | mean shift, `p*` |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    return (
        head
        + "\n".join(rows)
        + "\n\nThe shipped datasets carry each finished re-run point in place of the original (`sem_method` "
        "`acf`), and the original elsewhere (`blocks-1tau`). The two runs of a state are independent "
        "trajectories where the deck's dynamics changed between the versions (1, 2 and 4 to 6): with honest "
        "errors the RMS of their shift in combined standard errors is about 1, and the old half of each "
        "combination is too small. A version 5 point re-run at version 6 (which adds outputs only) repeats "
        "its trajectory bit for bit: the ratio of its errors is the two rules on one series, and its shift "
        "(zero) is left out of the RMS. The RMS to expect is what the shifts would give if the new errors "
        "were honest (each old run has the same true error as its re-run; its stated one is smaller by the "
        "state's own ratio). The mean shift tells the two causes of a larger RMS apart: errors that are "
        "still too small scatter both ways, a difference between the versions' dynamics moves the mean. "
        "Version 5 removed a drift that inflated the stresses of segmented runs, `p*` most "
        "(`rho nu U_x^2` in `P_xx`, see the protocol notes), so an old `p*` can be high: a negative mean shift."
    )


def seed_scatter_text() -> str:
    """A table: per shipped dataset with conditions run at two or more seeds, the seed-to-seed chi2 test."""
    from granmix.analysis.seeds import seed_scatter

    rows = []
    totals = {q: [0.0, 0] for q in ("tau_star", "p_star")}
    for info in gd.list_datasets():
        did = info["id"] if isinstance(info, dict) else info
        ds = gd.load(did)
        if ds.kind != "simulated" or "seed" not in ds.table:
            continue
        res = seed_scatter(ds.table)
        if not res.get("tau_star", {}).get("conditions"):
            continue
        cells = []
        for q in ("tau_star", "p_star"):
            r = res.get(q) or {}
            if not r.get("dof"):
                cells.append("-")
                continue
            totals[q][0] += r["chi2"]
            totals[q][1] += r["dof"]
            cells.append(f"{r['chi2']:.1f} on {r['dof']} ({r['scale']:.2f}, p = {r['p']:.2g})")
        rows.append(f"| `{did}` | {res['tau_star']['conditions']} | " + " | ".join(cells) + " |")
    if not rows:
        return "No shipped dataset has a condition run at two or more seeds with the current error rule."
    from scipy.stats import chi2 as chi2_law

    tot = []
    for q in ("tau_star", "p_star"):
        c, d = totals[q]
        tot.append(f"{c:.1f} on {d} ({np.sqrt(c / d):.2f}, p = {chi2_law.sf(c, d):.2g})" if d else "-")
    return (
        "| dataset | conditions with 2 or more seeds | `tau*`: chi2 on dof (scale, p) | "
        "`p*`: chi2 on dof (scale, p) |\n"
        "|---|---|---|---|\n"
        + "\n".join(rows)
        + f"\n| all | | {tot[0]} | {tot[1]} |"
        + "\n\nEach condition's seeds are independent packings and trajectories; their scatter about the "
        "weighted mean, in their stated errors (`sem_method` `acf` only, flagged rows left out), gives chi2 on "
        "seeds - 1 degrees of freedom (`granmix.analysis.seeds.seed_scatter`). With honest errors the scale "
        "`sqrt(chi2 / dof)` is 1 within `sqrt(1 / (2 dof))`. A scale above 1 says the data's errors are too "
        "small for what a new seed does, not that the model fails: the error of a time average measures one "
        "trajectory, and near jamming a packing can keep its own structure for longer than the run."
        "\n\n" + seed_factor_text()
    )


def seed_factor_text() -> str:
    """The pooled factors per quantity, from the shipped ``granmix/data/dem_seed_scale.json``."""
    import json

    from granmix.data.dataset import SEED_SCALE_FILE

    names = {
        "tau_star": "`tau*`",
        "p_star": "`p*`",
        "stress_ratio": "`tau*/p*`",
        "T_star": "`T*`",
        "T_scaled": "`T` scaled",
        "delta_tau_star": "`tau*_lub - tau*_dry` (paired)",
    }
    doc = json.loads(SEED_SCALE_FILE.read_text())
    rows = []
    for q, r in doc["quantities"].items():
        het = r["heterogeneity"]
        lo, hi = r["interval"]
        rows.append(
            f"| {names.get(q, q)} | {r['conditions']} | {r['datasets']} | {r['chi2']:.1f} on {r['dof']} | "
            f"{r['scale']:.2f} [{lo:.2f}, {hi:.2f}] | "
            + (f"{het['statistic']:.1f} on {het['dof']}, p = {het['p']:.2g}" if het else "-")
            + f" | {'-' if r['applied'] is None else format(r['applied'], '.3g')}"
            + (f" (from `{r['from_dataset']}`)" if r.get("from_dataset") else "")
            + " |"
        )
    return (
        "Pooled over the datasets (`granmix/data/dem_seed_scale.json`, written by "
        "`granmix.pipeline.build.seed_scale`):\n\n"
        "| quantity | conditions | datasets | chi2 on dof | scale k [95 %] | Bartlett: one k for all datasets | "
        "factor applied |\n|---|---|---|---|---|---|---|\n"
        + "\n".join(rows)
        + "\n\n"
        + (
            "The datasets share one scale for every quantity (Bartlett's test, p above 0.05), so one pooled factor "
            "per quantity is measured. "
            if not any(_disagree(r) for r in doc["quantities"].values())
            else "The datasets disagree on the scale of "
            + ", ".join(f"`{q}`" for q, r in doc["quantities"].items() if _disagree(r))
            + " (Bartlett's test, p below 0.05): the pooled k fits none of them, and the largest factor one "
            "dataset's own seeds need is applied to all, so that none is understated (see each dataset's row). "
        )
        + "Where its 95 % interval lies above 1, `Dataset.uncertainty` (what the calibrations, the regime scores "
        "and the flow-curve figures use) multiplies the column's standard error by it; where it holds 1, by 1. "
        "The columns `*_sem` stay what the reduction computed: the error of one trajectory's time average."
        + _reading(doc["quantities"])
        + "\n\nWhat does not take the factor: the fits that build the datasets from the campaigns (`nu_J` and "
        "`tan_phi_ss` of each friction, the viscous map's `eta_v` and `alpha`, the acceptance checks) read the "
        "campaigns' own columns. The factor is measured on the datasets those fits write, so applying it there "
        "would make each depend on the other; their reduced chi-square carries what the factor would add. Rows "
        "whose `sem_method` is not `acf` (the points the version 6 re-runs have not reached yet) are multiplied "
        "by the same factor, which was measured on `acf` rows only: their errors stay smaller than the rest "
        "by what the old rule missed, until the re-run replaces them."
    )


def _disagree(r: dict) -> bool:
    """Whether Bartlett's test says the datasets do not share this quantity's scale."""
    het = r.get("heterogeneity") or {}
    return het.get("p") is not None and het["p"] < 0.05


def _reading(q: dict) -> str:
    """What the pattern of factors says, where the data show it (and nothing where they do not)."""

    def applied(name: str) -> float | None:
        return (q.get(name) or {}).get("applied")

    stresses_fail = all((applied(n) or 0) > 1 for n in ("tau_star", "p_star"))
    ratio_passes = applied("stress_ratio") == 1.0
    pair_passes = applied("delta_tau_star") == 1.0
    if not (stresses_fail and ratio_passes):
        return ""
    return (
        " The stresses fail and their ratio passes: a new seed moves `tau*` and `p*` together, by a factor that "
        "the time average of one run does not see, and leaves the friction coefficient `tau*/p*` where its error "
        "says. That is what a difference between packings would do (each packing of 1000 grains sits at its own "
        "distance from jamming), rather than an error rule that fails on the series it sees (the AR(1) check "
        "passes)."
        + (
            " The paired differences, lubricated less dry on the same packing, pass: the pairing cancels it."
            if pair_passes
            else ""
        )
    )


#: the blocks of ``docs/dem.md`` this module writes: marker name -> the function making its Markdown
DOCS_BLOCKS = {"dry-rerun": rerun_text, "seed-scatter": seed_scatter_text}
