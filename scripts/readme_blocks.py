"""Write the README's result blocks and the figures in ``docs/`` from one ``granmix run`` on the shipped data.

``python scripts/readme_blocks.py`` (the pipeline's ``readme`` step): runs the main job into a
temporary folder, then replaces, between their markers in ``README.md``, ``run-summary`` (what the
run printed, verbatim), ``run-scores`` (the regime scores of granmix's own datasets) and
``run-reading`` (the bullets that read the run's numbers, each taken from its files), ``run-time``
(how long that run took, stage by stage, and at what load), and copies
the figures the README shows into ``docs/``. ``tests/reports/test_report.py`` runs the same job
and checks that the README's blocks are what it prints and wrote.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from doc_blocks import replace_block  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
FIGURES = {
    "flow_curves_granmix-dem-dry.png": "flow_curves_dry.png",
    "suspension_acceptance.png": "suspension_acceptance.png",
    "paired_differences.png": "paired_differences.png",
    "c_eta_estimators.png": "c_eta_estimators.png",
}


def scores_table(scores: list[dict]) -> str:
    import pandas as pd

    from granmix.reports.markdown import markdown_table

    t = pd.DataFrame(scores)
    t = t[t["kind"] == "simulated"]
    cols = ["dataset", "kind", "quantity", "regime", "n_points", "rmse_log10", "bias_log10", "rmse_normalised"]
    return markdown_table(t[[c for c in cols if c in t]])


def reading_block(doc: dict, report_dir: Path) -> str:
    """The run-dependent bullets of "How to read them", each number taken from the run's own files.

    ``doc`` is what ``granmix run --json`` printed; ``report_dir`` the folder it wrote.
    """
    import pandas as pd

    from granmix.data.friction_laws import load_friction_laws
    from granmix.fitting.c_eta import reference_and_zero
    from granmix.fitting.config import load_config

    results = Path(doc["results"])
    summary = json.loads((results / "summary.json").read_text())
    ident = pd.read_csv(results / "identifiability.csv").set_index("parameter")
    cred = {c["parameter"]: c for c in doc.get("credibility") or []}
    out = []
    c = cred.get("a0_dry")
    if c:
        where = "inside" if c["in_hdi95"] else "outside"
        out.append(
            f"- `a0_dry` comes from the dry runs above `nu_c` at `gammadot* < 1e-2`; Table 1's {c['reference']:.2f} "
            f"(the same material, monodisperse `mu = 0.5`) is {where} its 95 % HDI."
        )
    if "a0_mu1" in ident.index:
        factor = load_config(None)["parameters"]["a0_mu1"]["also_in"]["mean-diameter units"]
        mean_d = ident.loc["a0_mu1", "median"] * factor
        fric = {r["mu"]: r for r in load_friction_laws()["series"]}
        r1 = fric.get(1.0)
        near = (
            f", {abs(mean_d - r1['a0']):.3f} from the monodisperse `mu = 1` friction series ({r1['a0']:.3f}, "
            f"95 % HDI [{r1['a0_low']:.3f}, {r1['a0_high']:.3f}])"
            if r1 and r1.get("a0") is not None
            else ""
        )
        out.append(
            "- `a0_mu1` comes from the dry partners of the paired runs, the bidisperse `mu = 1` packing of Ness & Sun, "
            f"in units of the small diameter; in units of the mean diameter (x {factor:g}) it is {mean_d:.3f}{near}. "
            "Table 1's 0.25 comes from Ness & Sun's lubricated runs, whose plateau lies above the dry one: it is not "
            "compared with a dry value."
        )
    ce = summary.get("c_eta") or {}
    eq = (ce.get("eq40") or {}).get("paper")
    if eq:
        ref = ce.get("reference")
        lo, hi = eq["hdi95"]
        verdict = (
            f"the 95 % HDI [{lo:.0f}, {hi:.0f}] "
            + {
                "both": f"holds {ref:g} and zero alike",
                "reference": f"holds {ref:g} and excludes zero",
                "zero": f"excludes {ref:g} but holds zero",
                "neither": f"excludes {ref:g} and zero",
            }[reference_and_zero((lo, hi), ref)]
        )
        t = pd.read_csv(results / "c_eta_eq40.csv")
        per_nu = ", ".join(f"{v:.0f}" for v in t["C_eta_paper"])
        nus = ", ".join(f"{v:g}" for v in t["nu"])
        ladder = ce.get("ladder") or []
        ns = [f["n"] for f in ladder]
        outside = [f"{f['nu']:g}" for f in ladder if not f["eq36_n_within_95"]]
        groups = list(((ce.get("secant") or {}).get("groups") or {}).items())
        text = (
            "- **`C_eta`: which estimator.** Table 1's 247 is the paper's eq (40) estimator (the slope of `tau*` "
            "against `gammadot*` at the paper's `eta0* = 2.15e-4`, less the model's granular slope, averaged over "
            "`nu`). Only that estimator is compared with 247, on the `C_eta` campaign (three packings at four rates "
            f"and three `nu`, each with its dry partner). The population value is {eq['median']:.0f} and {verdict}. "
            + (
                f"The concentrations disagree beyond their errors ({per_nu} at `nu` = {nus}; Cochran's p = "
                f"{eq['p_agree']:.2g}): at the paper's `eta0*` the liquid's slope is of the order of the model's "
                "granular slope that eq (40) subtracts. "
                if eq["p_agree"] < 0.05
                else f"The concentrations agree ({per_nu} at `nu` = {nus}). "
            )
        )
        if ns:
            pooled = ce.get("ladder_pooled")
            common = (pooled or {}).get("common")
            one_n = bool(common) and pooled["p_agree"] >= 0.05
            text += (
                "The `eta0*` ladder: the excess over the dry partner grows as `Sigma^n` with `n` from "
                f"{min(ns):.2f} to {max(ns):.2f} (eq (36) has `n = 1`"
                + (f"; `n = 1` is outside the 95 % interval at {', '.join(outside)}" if outside else "")
                + ")"
                + (
                    f"; one `n` for all (not rejected, p = {pooled['p_agree']:.2g}) is {common['n']:.2f} +- "
                    f"{common['n_err']:.2f}, which "
                    + ("holds" if common["eq36_n_within_95"] else "excludes")
                    + " 1, and a population value that lets `n` differ between concentrations "
                    + ("holds" if pooled["eq36_n_within_95"] else "excludes")
                    + f" it (HDI [{pooled['hdi95'][0]:.2f}, {pooled['hdi95'][1]:.2f}])"
                    if one_n
                    else ""
                )
                + (
                    ", so, on the reading of one `n`, the value depends on the `eta0*` it is measured at. "
                    if one_n and not common["eq36_n_within_95"] and pooled["eq36_n_within_95"]
                    else ", so the value depends on the `eta0*` it is measured at. "
                    if outside or (one_n and not common["eq36_n_within_95"])
                    else ". "
                )
            )
        if len(groups) == 2:
            (k1, g1), (k2, g2) = groups
            dis = [k for k, g in groups if g["n"] >= 2 and g["p_agree"] < 0.05]
            sec = ce.get("secant") or {}
            across = sec.get("across") or {}
            p_one = across.get("p_agree")
            liquids = f"{g1['median']:.0f} at `eta0* = {k1}` against {g2['median']:.0f} at {k2}"
            if p_one is not None and p_one < 0.05:
                between = f"They differ between the two liquids ({liquids}; one value for both: p = {p_one:.2g})"
            else:
                said = ([f"p = {p_one:.2g}"] if p_one is not None else []) + (
                    [f"the probability that the first is the larger is {sec['p_first_above_second']:.2f}"]
                    if sec.get("p_first_above_second") is not None
                    else []
                )
                between = f"Between the two liquids ({liquids}) the data do not reject one value" + (
                    f" ({'; '.join(said)})" if said else ""
                )
            text += (
                "The other values are secants, `(tau_lub - tau_dry) / (eta0* gammadot*)` at one rate and at ten and "
                f"twenty times the paper's `eta0*`: another quantity. {between}"
                + (
                    f"; at `eta0* = {', '.join(dis)}` the concentrations disagree (Cochran's test rejects one value "
                    "there)"
                    if dis
                    else ""
                )
                + (
                    ", so no single pooled `C_eta` is given as identified: the pooled line is a population value with "
                    "its predictive interval for a new `eta0*`, beside the test."
                    if dis or (p_one is not None and p_one < 0.05)
                    else "."
                )
            )
        out.append(text)
    bf = report_dir / "boyer_frame_scores.csv"
    if bf.exists():
        b = pd.read_csv(bf).set_index("what")
        dem = b.drop(index="model", errors="ignore")
        if len(dem) and "model" in b.index:
            out.append(
                f"- The saturated reference in Boyer's own frame, `mu` against `J`, lies within "
                f"{dem['rmse_log10_mu'].max():.2f} decades (RMS) of Boyer's law. The model, with its granular "
                f"pressure as the particle pressure, is {b.loc['model', 'rmse_log10_mu']:.2f} decades off in that "
                "frame: below jamming its pressure is collisional only (eq (20)), and the damping of eq (26) takes "
                'the agitation away (`docs/dem.md`, "The suspension reference", has the viscous limit against '
                "Boyer's at the same distance from jamming and the agitation of both)."
            )
    return "\n".join(out)


def channels_block() -> str:
    """The README's bullet on the stress by channel, from the ``C_eta`` campaign (as docs/dem.md's checks)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from ceta_tables import secant_reading

    return secant_reading()


def run_time_block(doc: dict) -> str:
    """How long the run that wrote the README took, stage by stage, and on what machine and load."""
    st, m = doc["stage_times_s"], doc["machine"]
    total = doc["wall_time_s"]

    def minutes(x: float) -> str:  # under a minute in seconds: "0.0 min" would say nothing
        return f"{x:.0f} s" if x < 60 else f"{x / 60:.1f} min"

    comp = st.get("rheology_comparison")
    return (
        f"The run that wrote this README's results took {minutes(total)} on {m['cores']} cores "
        f"(load average {m['load_average_1min']:.1f} when it began; DEM runs beside it slow it): "
        f"{minutes(st['calibration'])} calibrating"
        + (f", of which {minutes(comp)} ({100 * comp / total:.0f} % of the run) ranking the rheologies" if comp else "")
        + f", {minutes(st['validation'])} validating and {minutes(st['report'])} writing the report."
    )


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "rep"
        proc = subprocess.run(
            [sys.executable, "-m", "granmix", "--quiet", "run", "--out", str(out), "--json"],
            check=True,
            capture_output=True,
            text=True,
        )
        doc = json.loads(proc.stdout)
        readme = ROOT / "README.md"
        replace_block(readme, "run-summary", "```\n" + "\n".join(doc["summary"]) + "\n```")
        replace_block(readme, "run-scores", scores_table(doc["scores"]))
        replace_block(readme, "run-reading", reading_block(doc, out))
        replace_block(readme, "ceta-channels", channels_block())
        replace_block(readme, "run-time", run_time_block(doc))
        for src, dst in FIGURES.items():
            if (out / "figures" / src).exists():
                shutil.copy(out / "figures" / src, ROOT / "docs" / dst)
    print(f"README.md: summary and scores of the run written; figures copied to docs/ ({doc['wall_time_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
