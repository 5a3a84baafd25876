"""The HTML report (one self-contained file) and its Markdown summary, written atomically."""

from __future__ import annotations

import os

from functools import partial

import logging

import base64
import html
import io
import json
import shutil
from pathlib import Path

from granmix._atomic import replace_folder, temporary_sibling

import numpy as np
import pandas as pd

from granmix.data import load
from granmix.fitting.results import load_results
from granmix.fitting.summary import summary_lines
from granmix.model import presets
from granmix.validation import validate_results

from . import figures as F
from typing import TYPE_CHECKING, Callable

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from granmix.data.dataset import Dataset
    from granmix.fitting.results import CalibrationResults

__all__ = ["make_report"]


_log = logging.getLogger(__name__)


def _posterior_draws(res, mats, n=200, seed=0):
    """Per dataset, ``n`` posterior draws as ``(material, discrepancy)`` pairs (empty without a posterior)."""
    if res.samples is None or not len(res.samples):
        return {}
    rng = np.random.default_rng(seed)
    rows = res.samples.iloc[rng.choice(len(res.samples), min(n, len(res.samples)), replace=False)]
    best = res.summary["least_squares"]["best"]
    out = {}
    for d in list(res.config["datasets"]) + list(res.config.get("validation") or []):
        if d["id"] not in mats or "discrepancy" not in d and not d.get("parameters"):
            continue
        pmap = d.get("parameters") or {}
        lst = []
        for _, r in rows.iterrows():
            disc = d.get("discrepancy")  # a validation-only dataset has none: its band is the parameters' alone
            vals = {g: (r[g] if g in r else best[g]) for g in list(pmap.values()) + ([disc] if disc else [])}
            lst.append(
                (
                    mats[d["id"]].with_params(**{mp: float(vals[g]) for mp, g in pmap.items()}),
                    float(vals[disc]) if disc else 0.0,
                )
            )
        out[d["id"]] = lst
    return out


def _png(fig):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    return buf.getvalue()


#: the figures being drawn: set before the drawing processes fork, so that they inherit the closures
_PENDING: list = []


def _draw(i: int, svg: bool = False):
    """PNG (and SVG) bytes of pending figure ``i``."""
    import matplotlib.pyplot as plt

    fig = _PENDING[i][2]()
    try:
        png = _png(fig)
        svg_bytes = None
        if svg:
            buf = io.BytesIO()
            fig.savefig(buf, format="svg", bbox_inches="tight")
            svg_bytes = buf.getvalue()
    finally:
        plt.close(fig)
    return png, svg_bytes


def _draw_with_svg(i: int):
    return _draw(i, svg=True)


def render_figures(
    pending: list[tuple[str, str, Callable[[], Figure]]],
    folder: Path,
    *,
    svg: bool = False,
    progress: bool = False,
    jobs: int | None = None,
) -> list[tuple[str, str, str]]:
    """Draw ``pending`` ``(name, caption, make)`` figures into ``folder``; ``[(name, caption, base64 PNG)]``.

    The figures are independent, so they are drawn in ``jobs`` forked processes (one per core by
    default) and written in their order; where ``fork`` is not available, or ``jobs == 1``, here.
    """
    import multiprocessing

    jobs = jobs or int(os.environ.get("GRANMIX_REPORT_JOBS", 0)) or (os.cpu_count() or 1)
    jobs = max(1, min(int(jobs), len(pending)))
    _PENDING[:] = pending
    draw = _draw_with_svg if svg else _draw
    out = []
    try:
        if jobs > 1 and "fork" in multiprocessing.get_all_start_methods():
            with multiprocessing.get_context("fork").Pool(jobs) as pool:
                drawn = list(_logged(pool.imap(draw, range(len(pending))), pending, progress))
        else:
            drawn = list(_logged((draw(i) for i in range(len(pending))), pending, progress))
    finally:
        _PENDING.clear()
    for (name, caption, _), (png, svg_bytes) in zip(pending, drawn):
        (folder / f"{name}.png").write_bytes(png)
        if svg_bytes is not None:
            (folder / f"{name}.svg").write_bytes(svg_bytes)
        out.append((name, caption, base64.b64encode(png).decode()))
    return out


def _logged(results, pending, progress):
    for k, r in enumerate(results):
        if progress:
            _log.info(f"[report] figure {k + 1} of {len(pending)}: {pending[k][0]}")
        yield r


def make_report(
    results_path: str | Path,
    out_dir: str | Path,
    *,
    force: bool = False,
    svg: bool = False,
    progress: bool = False,
    jobs: int | None = None,
) -> Path:
    """Write the self-contained HTML report of ``results_path`` and its Markdown summary into ``out_dir``.

    Figures are embedded as PNG and kept in ``figures/``; ``svg=True`` also writes an SVG copy of
    each (one more drawing per figure). ``progress`` logs each figure. ``jobs``: processes that
    draw the figures (default: one per core, or ``$GRANMIX_REPORT_JOBS``; 1 draws in this process).
    """
    res = load_results(results_path)
    if (Path(results_path) / "chain.h5").exists():  # a damaged chain is refused before any drawing
        from granmix.fitting.results import check_chain_file

        check_chain_file(Path(results_path) / "chain.h5")
    scores, pts, boyer, mats = validate_results(res, results_path)
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_sibling(out_dir)
    try:
        (tmp / "figures").mkdir()
        entries = list(res.config["datasets"]) + list(res.config.get("validation") or [])
        datasets = {d["id"]: load(d["id"]) for d in entries if d["id"] in mats}
        all_datasets = _all_datasets(res)
        pending = []

        def add(name, caption, make):  # drawn later, all figures at once, one process per core
            pending.append((name, caption, make))

        draws = _posterior_draws(res, mats)
        for did, ds in datasets.items():
            if ds.kind == "tabulated":  # other authors' tables: shown together in the validation maps below
                continue
            add(
                f"flow_curves_{did}",
                f"tau* vs gammadot* at each nu ({did}); paper Figs 1, 7a, 8a",
                partial(F.fig_flow_curves, ds, mats[did], res.ppc, draws.get(did)),
            )
            add(
                f"apparent_viscosity_{did}",
                f"apparent viscosity vs nu ({did}); paper Figs 2, 7b, 8b",
                partial(F.fig_apparent_viscosity, ds, mats[did]),
            )
        wet = next((m for m in mats.values() if m.eta0 > 0), None)
        if wet is None:  # no saturated flow-curve data: the C_eta of a Newtonian-limit fit, if any
            best = res.summary["least_squares"]["best"]
            wet = presets.get("ness-sun-2015").with_params(C_eta=best.get("C_eta", 247.0))
        if boyer is not None:
            add(
                "newtonian_relative_viscosity",
                "relative viscosity vs nu, Newtonian limit, against the Boyer et al. (2011) law",
                partial(F.fig_newtonian_viscosity, boyer, wet),
            )
        lub = next((did for did, m in mats.items() if m.eta0 > 0), None)
        add(
            "stokes",
            "relative viscosity vs Stokes number (paper Fig 4): the model for the Fall et al. material "
            "(no digitised experimental points shipped) and the lubricated DEM reproduction with its calibrated model",
            partial(
                F.fig_stokes,
                presets.get("fall-2010").with_params(C_eta=wet.C_eta),
                datasets.get(lub) if lub else None,
                mats.get(lub),
                draws.get(lub) if lub else None,
            ),
        )
        susp = suspension_references(all_datasets)
        if susp["frames"]:
            add(
                "suspension_acceptance",
                "Does the saturated DEM reference behave like a suspension? Relative "
                "viscosity and agitation against the Stokes number for each liquid variant (issue 11 acceptance "
                "checks; hollow squares on grey edge: flagged points; dotted: Boyer et al. 2011 at the same distance "
                "from the measured jamming point)",
                partial(F.fig_suspension_acceptance, susp["frames"], susp["nu_J"]),
            )
        if susp["paired"]:
            c = _parameter_value(res, "C_eta")
            add(
                "paired_differences",
                "The liquid's stress from paired runs (lubricated less dry on the same "
                "packing) against eta0* gammadot*: eq (36) makes it a line of slope C_eta above nu_c",
                partial(F.fig_paired_differences, susp["paired"], *(c if c else (None, None))),
            )
        tables = [d for d, _ in all_datasets.values() if d is not None and d.kind == "tabulated" and not d.is_empty]
        literature = None
        if tables:
            for q, what in (
                ("tau_star", "shear stress"),
                ("p_star", "pressure against the model's sigma_g"),
                ("T_scaled", "granular temperature"),
            ):
                add(
                    f"validation_map_{q}",
                    f"Validation map, {what}: model over data against nu for the Chialvo & "
                    "Sundaresan (2013) tables (other authors' DEM, kind tabulated), one panel per friction, coloured "
                    "by restitution; grey: within a factor 2",
                    partial(F.fig_validation_map, tables, q),
                )
            add(
                "tabulated_apparent_viscosity",
                "Apparent viscosity against nu (the paper's Fig 7b) with the Chialvo "
                "& Sundaresan (2013) tables and the model",
                partial(F.fig_tabulated_apparent_viscosity, tables),
            )
            literature = _dem_vs_literature(all_datasets)
            if literature is not None and len(literature):
                add(
                    "dem_vs_literature",
                    "Our dry DEM against the literature table of the same material (e_n = 0.7; mu = 0.5, and "
                    "the friction series where the table has the same nu) at gammadot* = 1e-4",
                    partial(F.fig_dem_vs_literature, literature),
                )
        fric = friction_section(res)
        if fric is not None:
            add(
                "friction",
                "nu_J, a0 and tan_phi_ss against friction: granmix's dry DEM series (one a0 per friction, "
                "posterior median and 95 % HDI; nu_J and tan_phi_ss measured on the same data), the fitted laws with "
                "their 1-sigma bands, eq (1), the appendix formula and Table 1 (hollow: another packing)",
                partial(F.fig_friction, fric["series"], fric["laws"]),
            )
        add(
            "viscosity_functions",
            "F_eta/C_eta and f_eta/C_eta vs nu (paper Fig 5)",
            partial(F.fig_viscosity_functions, wet),
        )
        add(
            "eq40_lines",
            "the eq (40) calibration lines (paper Fig 6)",
            partial(F.fig_eq40_lines, res.paper_method, datasets),
        )
        soil = presets.get("saturated-soil")
        add(
            "temperature",
            "T/(d gammadot)^2 vs nu: the model for the saturated soil (paper Fig 9), and the "
            "model against the granular temperature measured in the DEM reproductions",
            partial(
                F.fig_temperature,
                [ds for ds in datasets.values() if "T_scaled" in ds.table and ds.kind != "tabulated"],
                mats,
            ),
        )
        add(
            "stress_parts",
            "tau* vs nu dry and saturated, and the granular and liquid parts of tau, saturated soil (paper Fig 10)",
            partial(F.fig_stress_parts, soil),
        )
        add("eta0_effect", "effect of eta0 on tau* (paper Fig 11)", partial(F.fig_eta0_effect, soil))
        if res.samples is not None:
            names = list(res.samples.columns)
            refs = {n: r.get("value") for n, r in res.summary.get("references", {}).items()}
            add(
                "corner",
                "posterior corner plot (16, 50, 84 % quantiles; log-uniform parameters in log10; red: the "
                "paper's Table 1 values)",
                partial(
                    F.fig_corner,
                    res.samples.to_numpy(),
                    names,
                    refs,
                    res.summary.get("sampling", {}).get("log_parameters", []),
                ),
            )
            chain_file = Path(results_path) / "chain.h5"
            if chain_file.exists():
                import emcee

                from granmix.fitting.posterior import chain_in_parameters

                chain = chain_in_parameters(
                    emcee.backends.HDFBackend(str(chain_file), read_only=True).get_chain(),
                    names,
                    res.summary["sampling"].get("log_parameters", []),
                )
                add("traces", "walker traces (convergence)", partial(F.fig_traces, chain, names))
                add(
                    "autocorrelation",
                    "autocorrelation time against chain length (convergence: N > 50 tau)",
                    partial(F.fig_autocorr, chain, names),
                )
        figs = render_figures(pending, tmp / "figures", svg=svg, progress=progress, jobs=jobs)
        html_text = _html(res, scores, figs, all_datasets, susp, literature, fric)
        (tmp / "report.html").write_text(html_text)
        (tmp / "summary.md").write_text(_markdown(res, scores, all_datasets, susp, fric))
        scores.to_csv(tmp / "scores.csv", index=False)
        if fric is not None:  # the laws as granmix.presets.for_friction(mu, laws=...) reads them
            from granmix.fitting.friction import laws_document

            (tmp / "friction_laws.json").write_text(json.dumps(laws_document(res, sensitivity=False), indent=1) + "\n")
        replace_folder(tmp, out_dir, kind="report", force=force)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out_dir / "report.html"


def friction_section(res: CalibrationResults) -> dict | None:
    """The friction series of a calibration with one ``a0`` per friction, and the laws; ``None`` if it has under 2."""
    from granmix.fitting.friction import friction_laws, friction_series

    series = friction_series(res)
    if len(series) < 2:
        return None
    return {"series": series, "laws": friction_laws(series)}


def _law_lines(laws) -> list:
    out = []
    for q in ("nu_J", "a0", "tan_phi_ss"):
        fit = laws.get(q)
        if fit is None:
            out.append(f"{q}: no law ({laws.get(q + '_note', 'too few frictions')})")
            continue
        sd = np.sqrt(np.diag(np.asarray(fit["covariance"], dtype=float)))
        out.append(
            f"{q}(mu) = {fit['y_inf']:.4g} (+-{sd[0]:.2g}) + ({fit['y_0']:.4g} (+-{sd[1]:.2g}) - y_inf) "
            f"exp(-mu / {fit['mu_s']:.3g} (+-{sd[2]:.2g})); chi2 = {fit['chi2']:.2f} on {fit['dof']} dof over "
            f"{fit['n_frictions']} frictions, mu in [{fit['mu_range'][0]:g}, {fit['mu_range'][1]:g}]"
            + (
                "; dof = 0: the law passes through the points and its band does not test the form"
                if fit["dof"] == 0
                else ""
            )
            + (
                "; mu_s at its bound: the data show no saturation over this range, and the law is in effect a "
                "straight line"
                if fit.get("mu_s_at_bound")
                else ""
            )
        )
    return out


_FRICTION_COLUMNS = [
    "mu",
    "dataset",
    "nu_J_rate",
    "a0",
    "a0_low",
    "a0_high",
    "a0_verdict",
    "nu_J",
    "nu_J_low",
    "nu_J_high",
    "nu_c_eq1",
    "tan_phi_ss",
    "tan_phi_ss_sem",
    "tan_phi_ss_appendix",
    "n_points_above",
]


def _friction_html(fric) -> str:
    if fric is None:
        return ""
    esc = html.escape
    return (
        "<h2>Friction</h2><p>One a0 per friction, calibrated on granmix's own dry DEM (kind simulated, "
        "e_n = 0.7, the packing of granmix-dem-dry) with nu_c held at the jamming point measured on the same "
        "data; nu_J and tan_phi_ss are measured directly (quasi-static points at the lowest rate). Laws of the "
        "form of eq (1), weighted by the errors shown:</p><ul id='friction_laws'>"
        + "".join(f"<li>{esc(t)}</li>" for t in _law_lines(fric["laws"]))
        + "</ul>"
        + fric["series"][_FRICTION_COLUMNS].to_html(
            index=False, float_format=lambda v: f"{v:.4g}", table_id="friction", na_rep="-"
        )
    )


def _all_datasets(res) -> dict:
    """Every dataset the report used or could use: the config's first, then every other one found.

    Returns ``{id: (Dataset, role)}`` with role ``fitted``, ``validation only`` or ``not used``.
    """
    from granmix.data import list_datasets

    out = {d["id"]: (load(d["id"]), "fitted") for d in res.config["datasets"]}
    for v in res.config.get("validation") or []:
        out.setdefault(v["id"], (load(v["id"]), "validation only"))
    for info in list_datasets():
        did = info["id"] if isinstance(info, dict) else getattr(info, "id", info)
        if did not in out:
            try:
                out[did] = (load(did), "not used")
            except Exception as exc:  # a malformed user dataset is listed, not fatal
                out[did] = (None, f"unreadable: {exc}")
    return out


KIND_TEXT = {
    "simulated": "OUR reproduction DEM (granmix, LAMMPS) following the cited protocol; NOT the authors' data",
    "published-law": "a published closed-form law evaluated with its stated constants",
    "digitised": "points digitised from a published figure",
    "experiment": "experimental data",
    "tabulated": "OTHER AUTHORS' numbers copied from a table they published (not granmix's); see the "
    "dataset's access route and attribution",
}


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" + ("" if n == 1 else "s")


def data_status(metadata: dict, table: pd.DataFrame | None = None) -> str:
    """One line on how complete a dataset is: pending, unresolved, withdrawn and flagged points.

    A researcher showing the report needs to know what the data do *not* yet contain; the
    counts come from the dataset's provenance (written by ``granmix dem collect``) and its
    ``flags`` column.
    """
    prov = metadata.get("provenance", {}) or {}
    parts = []
    pending = prov.get("pending_points", [])
    if pending:
        cost = sum(p.get("estimated_core_hours", 0.0) for p in pending)
        parts.append(f"{_count(len(pending), 'planned point')} not yet run (about {cost:.1f} core-h)")
    if prov.get("unresolved_points"):
        parts.append(f"{_count(len(prov['unresolved_points']), 'point')} unresolved, kept as upper bounds")
    if prov.get("withdrawn_runs"):
        parts.append(f"{_count(len(prov['withdrawn_runs']), 'run')} withdrawn for a protocol fault (not used)")
    if "uncertainty" in metadata and not metadata["uncertainty"] and not metadata.get("empty"):
        parts.append("no error bars stated by the source (none invented; a fit would use the discrepancy scale alone)")
    if table is not None and "flags" in table and (table["flags"].fillna("") != "").any():
        parts.append(f"{_count(int((table['flags'].fillna('') != '').sum()), 'point')} with a reducer flag")
    return "; ".join(parts) if parts else "-"


def suspension_references(all_datasets: dict[str, tuple[Dataset | None, str]]) -> dict:
    """The shipped saturated references that carry acceptance checks, grouped by liquid variant.

    Returns ``frames`` (variant -> suspension frame), ``blocks`` (variant -> the metadata block
    with the checks), ``nu_J`` (the measured jamming point, if any) and ``paired`` (paired-run
    datasets).
    """
    from granmix.dem.suspension import suspension_frame

    groups, blocks = {}, {}
    paired = []
    for did, (ds, _role) in all_datasets.items():
        if ds is None or ds.is_empty:
            continue
        block = ds.metadata.get("suspension_reference")
        if block:
            groups.setdefault(block["variant"], []).append(ds)
            blocks[block["variant"]] = block
        if "delta_tau_star" in ds.table:
            paired.append(ds)
    frames = {v: suspension_frame(dss) for v, dss in groups.items()}
    nu_J = next((b["jamming_point"].get("nu_J") for b in blocks.values() if b.get("jamming_point")), None)
    return {"frames": frames, "blocks": blocks, "nu_J": nu_J, "paired": paired}


#: our dry DEM and the Chialvo & Sundaresan (2013) table of the same friction and restitution (e_n = 0.7)
_LIKE_FOR_LIKE = (
    (0.5, "granmix-dem-dry", "chialvo-sundaresan-2013-mu0.5-e0.7", 0.57),
    (0.0, "granmix-dem-dry-mu0", "chialvo-sundaresan-2013-mu0-e0.7", 0.632),
    (0.1, "granmix-dem-dry-mu0.1", "chialvo-sundaresan-2013-mu0.1-e0.7", 0.61),
)


def _dem_vs_literature(all_datasets):
    """Our dry DEM over the Chialvo & Sundaresan table of the same material, per friction; ``None`` if none pair.

    Only concentrations below jamming that both have (the tables stop short of it): up to 0.57 at
    ``mu = 0.5``, 0.632 at 0, 0.61 at 0.1; at ``gammadot* = 1e-4``.
    """
    from granmix.validation.literature import compare_with_table

    frames = []
    for mu, dem_id, table_id, nu_max in _LIKE_FOR_LIKE:
        dem = all_datasets.get(dem_id, (None, ""))[0]
        table = all_datasets.get(table_id, (None, ""))[0]
        if dem is None or table is None or dem.material is None:
            continue
        c = compare_with_table(dem, table, nu_max=nu_max)
        if len(c):
            c.insert(0, "mu", mu)
            c.insert(1, "dataset", dem_id)
            frames.append(c)
    return pd.concat(frames, ignore_index=True) if frames else None


def _parameter_value(res, name):
    """``(median, (hdi95_low, hdi95_high))`` of a varying parameter, or ``None``."""
    if res.identifiability is None or name not in set(res.identifiability["parameter"]):
        return None
    r = res.identifiability.set_index("parameter").loc[name]
    return float(r["median"]), (float(r["hdi95_low"]), float(r["hdi95_high"]))


def acceptance_table(susp: dict) -> pd.DataFrame:
    """One row per liquid variant and check: passed, and the numbers it rests on."""
    rows = []
    for v, b in susp["blocks"].items():
        for name, c in b["acceptance"].items():
            rows.append(
                {
                    "variant": v,
                    "role": b.get("role", ""),
                    "check": name.replace("_", " "),
                    "passed": {True: "yes", False: "NO", None: "not reached"}[c["passed"]],
                    "numbers": c["text"],
                }
            )
    return pd.DataFrame(rows)


def _superseded(ds) -> str:
    """``'by X, Y: why'`` for a dataset that newer ones replace, else ``'-'``."""
    by = ds.metadata.get("superseded_by")
    if not by:
        return "-"
    return f"by {', '.join(by)}: {ds.metadata.get('superseded_because', '')}"


def _param_table(res):
    """Posterior first (median, HDIs, what the data say), then least squares, labelled as the start."""
    s = res.summary
    lsq = s["least_squares"]
    post = res.posterior.set_index("parameter") if res.posterior is not None else None
    ident = res.identifiability.set_index("parameter") if res.identifiability is not None else None
    rows = []
    for n in s["varying"]:
        ref = s.get("references", {}).get(n, {})
        row = {"parameter": n}
        if post is not None and n in post.index:
            row.update(
                {
                    "posterior median": post.loc[n, "median"],
                    "68% HDI": f"[{post.loc[n, 'hdi68_low']:.4g}, {post.loc[n, 'hdi68_high']:.4g}]",
                    "95% HDI": f"[{post.loc[n, 'hdi95_low']:.4g}, {post.loc[n, 'hdi95_high']:.4g}]",
                }
            )
        if ident is not None and n in ident.index:
            row["what the data say"] = ident.loc[n, "verdict"]
        if post is not None and n in post.index:
            row["N/tau"] = post.loc[n, "N_over_tau"]
        row.update({"least squares (chain start)": lsq["best"][n], "its std. error": lsq["stderr"][n]})
        row["paper (Table 1)"] = ref.get("value")
        rows.append(row)
    return pd.DataFrame(rows)


#: how many of the largest tau* misses the findings name one by one
MAX_MISS_FINDINGS = 6


def findings(res: CalibrationResults, scores: pd.DataFrame) -> list[str]:
    """Plain statements drawn from the scores and the posterior, for the report's first section."""
    out = []
    if res.identifiability is not None:
        out += [
            f"{h}."
            for p, h in zip(res.identifiability["parameter"], res.identifiability["headline"])
            if not p.startswith("sigma")
        ]
    if res.credibility is not None:
        for _, c in res.credibility.iterrows():
            if isinstance(c.get("statement"), str):
                out.append(f"The paper's {c['parameter']} = {c['reference']:g}: {c['statement']}.")
                continue
            where = (
                "inside the 68 % HDI"
                if c["in_hdi68"]
                else "inside the 95 % but outside the 68 % HDI"
                if c["in_hdi95"]
                else "outside the 95 % HDI"
            )
            out.append(
                f"The paper's {c['parameter']} = {c['reference']:g} lies {where} of the posterior "
                f"(percentile {c['posterior_percentile']:.0f})."
            )
    # the largest misses of tau* on our own and digitised data (the literature tables are summarised
    # below, every other score is in the table)
    misses = scores[(scores.get("quantity", "tau_star") == "tau_star") & (scores["kind"] != "tabulated")]
    misses = misses[misses["rmse_log10"] > 0.15].sort_values("rmse_log10", ascending=False)
    for _, r in misses.head(MAX_MISS_FINDINGS).iterrows():
        out.append(
            f"{r['dataset']} ({r['kind']}), {r['regime']}: the model misses tau* by {r['rmse_log10']:.2f} "
            f"decades RMS (bias {r['bias_log10']:+.2f}; n = {int(r['n_points'])})."
        )
    if len(misses) > MAX_MISS_FINDINGS:
        out.append(
            f"{len(misses) - MAX_MISS_FINDINGS} more dataset-regime pairs miss tau* by over 0.15 decades, and "
            "the p* and T scores are beside them: see 'Scores by regime'."
        )
    disagree = scores[
        (scores.get("quantity", "tau_star") == "tau_star") & (scores.get("n_regime_disagreements", 0) > 0)
    ]
    if len(disagree):
        n = int(disagree["n_regime_disagreements"].sum())
        out.append(
            f"For {n} points the data's local slope puts them in another regime than the model's dominant "
            f"stress ({', '.join(sorted(set(disagree['dataset'])))})."
        )
    out += literature_findings(res)
    d = res.summary.get("sampling")
    if d and not d.get("converged_N_gt_50_tau"):
        out.append("The chain is shorter than 50 autocorrelation times: intervals are provisional.")
    return out


def _span(values) -> str:
    lo, hi = min(values), max(values)
    return f"{lo:g}" if lo == hi else f"{lo:g} to {hi:g}"


def literature_findings(res: CalibrationResults) -> list[str]:
    """Where the model misses other authors' tables systematically: near jamming and in the dilute limit.

    For each friction, the range over restitutions of model / data of ``tau*`` at each table's
    densest and most dilute point (the calibrated material of each table, as scored).
    """
    from granmix.model import steady_shear_star

    groups = {}
    for v in res.config.get("validation") or []:
        try:
            ds = load(v["id"])
        except Exception:
            continue
        if ds.kind != "tabulated" or ds.is_empty:
            continue
        best = res.summary["least_squares"]["best"]
        m = ds.material.with_params(**{mp: best[g] for mp, g in (v.get("parameters") or {}).items()})
        t = ds.table.sort_values("nu")
        ratio = steady_shear_star(m, t["nu"].to_numpy(float), t["shear_rate_star"].to_numpy(float)).tau_star / t[
            "tau_star"
        ].to_numpy(float)
        g = groups.setdefault(round(m.mu, 3), {"dense": [], "dilute": [], "nu_dense": [], "nu_dilute": []})
        g["dense"].append(ratio[-1])
        g["dilute"].append(ratio[0])
        g["nu_dense"].append(float(t["nu"].iloc[-1]))
        g["nu_dilute"].append(float(t["nu"].iloc[0]))
    out = []
    for mu, g in sorted(groups.items()):
        out.append(
            f"Chialvo & Sundaresan (2013) tables, mu_p = {mu:g} ({len(g['dense'])} restitutions, tabulated, "
            f"no error bars): model / data of tau* is {min(g['dense']):.2g} to {max(g['dense']):.2g} at the "
            f"densest point (nu = {_span(g['nu_dense'])}, just below jamming) and "
            f"{min(g['dilute']):.2g} to {max(g['dilute']):.2g} at the most dilute (nu = {_span(g['nu_dilute'])}); "
            "a limitation shown, not fitted away."
        )
    return out


def _html(res, scores, figs, datasets, susp=None, literature=None, fric=None):
    esc = html.escape
    prov = "".join(
        f"<tr><td>{esc(i)}</td><td>{esc(role)}</td><td><b>{esc(d.kind)}</b>: {esc(KIND_TEXT.get(d.kind, ''))}</td>"
        f"<td>{esc(d.citation_text)}</td><td>{d.n_points}</td><td>{esc(data_status(d.metadata, d.table))}</td>"
        f"<td>{esc(_superseded(d))}</td><td>{esc(res.summary['datasets'].get(i, {}).get('hash', ''))}</td></tr>"
        if d is not None
        else f"<tr><td>{esc(i)}</td><td colspan='7'>{esc(role)}</td></tr>"
        for i, (d, role) in datasets.items()
    )
    pm = res.paper_method
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>granmix report: "
        + esc(res.summary["name"])
        + "</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}table{border-collapse:collapse;"
        "font-size:12px}td,th{border:1px solid #bbb;padding:3px 6px}figure{display:inline-block;width:48%;margin:0.5%}"
        "figure img{width:100%}figcaption{font-size:12px}.warn{background:#fff3cd;padding:0.5em}</style></head><body>",
        f"<h1>granmix calibration and validation: {esc(res.summary['name'])}</h1>",
        "<p class='warn'>Data provenance: the datasets below are labelled by kind. <b>simulated</b> data are granmix's "
        "own reproduction DEM runs, made by following the cited authors' protocol with LAMMPS; they are not the "
        "authors' points. <b>tabulated</b> data are other authors' numbers (Chialvo &amp; Sundaresan 2013), "
        "attributed by file name, without error bars. Until digitised points of the paper's own figures are "
        "imported, the calibration does not test the paper against the paper's own data.</p>",
        "<h2>Findings</h2><ul id='findings'>" + "".join(f"<li>{esc(t)}</li>" for t in findings(res, scores)) + "</ul>",
        "<h2>Data</h2><p>Every dataset found: those the calibration fitted, those it only scores, and the rest "
        "(empty digitised slots a user can fill, superseded references).</p>"
        "<table id='provenance'><tr><th>dataset</th><th>role</th><th>kind</th><th>citation</th><th>points</th>"
        "<th>not yet in the data</th><th>superseded</th><th>hash</th></tr>" + prov + "</table>",
        _suspension_html(susp),
        (
            "<h2>Our DEM against the literature's own table</h2><p>granmix's dry DEM (ours, simulated: "
            "granmix-dem-dry at mu = 0.5 and the friction series at mu = 0 and 0.1) over the Chialvo &amp; "
            "Sundaresan (2013) table of the same friction at e_n = 0.7 (tabulated; attributed by file name), at "
            "equal nu below jamming, gammadot* = 1e-4; the errors are ours alone (the table states none).</p>"
            + literature.to_html(index=False, float_format=lambda v: f"{v:.4g}", table_id="dem_vs_literature")
            if literature is not None and len(literature)
            else ""
        ),
        _friction_html(fric),
        "<h2>Calibrated parameters</h2>",
        _param_table(res).to_html(index=False, float_format=lambda v: f"{v:.4g}", table_id="parameters", na_rep="-"),
        "<h2>Credibility of the paper's values</h2>",
        (
            res.credibility.to_html(index=False, float_format=lambda v: f"{v:.4g}", table_id="credibility")
            if res.credibility is not None
            else "<p>no posterior</p>"
        ),
        "<h2>The paper's method, eq (40)</h2>",
        (
            pm.to_html(index=False, float_format=lambda v: f"{v:.4g}", table_id="paper_method")
            if pm is not None and len(pm)
            else "<p id='paper_method'>Not applicable: no nu &gt; nu_c has two or more rates below 1e-2 in "
            "these data.</p>"
        ),
        "<h2>Convergence</h2><pre id='convergence'>"
        + esc(json.dumps(res.summary.get("sampling", {}), indent=1))
        + "</pre>",
        "<h2>Scores by regime</h2>",
        scores.to_html(index=False, float_format=lambda v: f"{v:.3g}", table_id="scores", na_rep="-"),
        "<h2>Figures</h2>",
    ]
    parts += [
        f"<figure id='fig-{esc(n)}'><img alt='{esc(c)}' src='data:image/png;base64,{b}'><figcaption>{esc(c)}"
        f"</figcaption></figure>"
        for n, c, b in figs
    ]
    parts.append("<h2>Config</h2><pre>" + esc(json.dumps(res.config, indent=1, default=str)) + "</pre>")
    parts.append("<h2>Software</h2><pre>" + esc(json.dumps(res.summary["versions"], indent=1)) + "</pre></body></html>")
    return "\n".join(parts)


def _suspension_html(susp) -> str:
    esc = html.escape
    if not susp or not susp["blocks"]:
        return ""
    jam = next((b["jamming_point"] for b in susp["blocks"].values() if b.get("jamming_point")), {})
    jtxt = (
        f"nu_J = {jam['nu_J']:.4f} (interval {jam['nu_J_low']:.4f} to {jam['nu_J_high']:.4f}) and a0 = {jam['a']:.3g}"
        f" for this packing, from {jam['n']} dry partner points"
        if jam.get("nu_J") is not None
        else esc(jam.get("note", "no jamming point measured"))
    )
    return (
        "<h2>Saturated reference: does it behave like a suspension?</h2><p>The acceptance checks of each "
        "liquid variant of the saturated DEM reference (granmix's own runs, kind simulated). The measured "
        f"jamming point of the packing: {jtxt}. A variant that misses a check is shown with the miss.</p>"
        + acceptance_table(susp).to_html(index=False, table_id="acceptance")
    )


def _markdown(res, scores, datasets, susp=None, fric=None):
    out = [f"# granmix report: {res.summary['name']}", "", "## Data", ""]
    for i, (d, role) in datasets.items():
        if d is None:
            out.append(f"- `{i}`: {role}")
            continue
        status = data_status(d.metadata, d.table)
        sup = _superseded(d)
        out.append(
            f"- `{i}` ({role}; {d.kind}: {KIND_TEXT.get(d.kind, '')}), {d.n_points} points; {d.citation_text}"
            + (f". Not yet in the data: {status}" if status != "-" else "")
            + (f". Superseded: {sup}" if sup != "-" else "")
        )
    if susp and susp["blocks"]:
        out += ["", "## Saturated reference: acceptance checks", ""]
        out += [
            f"- {r['variant']}, {r['check']}: {r['passed']} ({r['numbers']})"
            for _, r in acceptance_table(susp).iterrows()
        ]
    if fric is not None:
        out += ["", "## Friction", ""] + [f"- {ln}" for ln in _law_lines(fric["laws"])]
        out += ["", markdown_table(fric["series"][_FRICTION_COLUMNS])]
    out += ["", "## Summary", ""] + [f"- {ln}" for ln in summary_lines(res, scores)]
    out += ["", "## Findings", ""] + [f"- {ln}" for ln in findings(res, scores)]
    out += ["", "## Parameters", "", markdown_table(_param_table(res)), "", "## Scores", "", markdown_table(scores), ""]
    return "\n".join(out)


def markdown_table(df: pd.DataFrame) -> str:
    """A GitHub-flavoured Markdown table of ``df`` (numbers to 4 significant digits, '-' for missing)."""

    def cell(v):
        if v is None or (isinstance(v, float) and not np.isfinite(v)):
            return "-"
        if isinstance(v, (float, np.floating)):
            return f"{v:.4g}"
        return str(v).replace("|", "\\|").replace("\n", " ")

    cols = list(df.columns)
    lines = ["| " + " | ".join(map(str, cols)) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join(lines)
