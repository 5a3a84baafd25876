"""The main job on synthetic data: the HTML report embeds every figure and every table."""

import math
import os
import re

import pytest

from granmix.fitting import calibrate
from granmix.pipeline.compare import same_within_sampling_error
from granmix.reports import make_report

from ..fitting.test_calibration import config, synthetic_root  # noqa: F401


def test_report_embeds_all_figures_and_tables(synthetic_root, tmp_path):  # noqa: F811
    cfg = config()
    cfg["sampling"].update(steps=400, until_converged=False)
    with pytest.warns(RuntimeWarning, match="do not meet the rule"):
        res = calibrate(cfg, out=tmp_path / "res", progress=False)
    html_path = make_report(res, tmp_path / "rep", svg=True)
    text = html_path.read_text()
    imgs = re.findall(r"<img [^>]*src='data:image/png;base64,([A-Za-z0-9+/=]+)'", text)
    figs = list((tmp_path / "rep" / "figures").glob("*.png"))
    assert len(imgs) == len(figs) >= 12
    assert all(len(b) > 1000 for b in imgs)
    for table_id in ("provenance", "parameters", "credibility", "scores", "paper_method", "findings"):
        assert f"id='{table_id}'" in text or f'id="{table_id}"' in text
    # each simulated dataset's own row of the data table says it is ours, not the authors'
    import html as _html

    rows = {r.split("</td>")[0]: r for r in _html.unescape(text).split("<tr><td>")[1:]}
    assert "NOT the authors' data" in rows["syn-dry"] and "fitted" in rows["syn-dry"]
    # each kind's definition is stated once, not on every row (issue 22, item 8)
    from granmix.reports.sections import KIND_TEXT

    assert _html.unescape(text).count(KIND_TEXT["simulated"]) == 1
    # each citation once, in the sources below the table; a row gives the number of its source
    page = _html.unescape(text)
    sources = dict(re.findall(r"<li id='source-(\d+)'>(.*?)</li>", page))
    table = page[page.index("<table id='provenance'>") : page.index("</table>", page.index("<table id='provenance'>"))]
    assert sources and len(set(sources.values())) == len(sources)
    assert not any(c in table for c in sources.values())
    assert re.search(r"href='#source-(\d+)'", rows["syn-dry"]).group(1) in sources
    md = (tmp_path / "rep" / "summary.md").read_text()
    assert md.count(KIND_TEXT["simulated"]) == 1 and "(fitted; simulated: ours, NOT the authors' data)" in md
    for c in sources.values():  # and in the summary: once, under "Sources"
        assert md.count(c) == 1
    assert len(list((tmp_path / "rep" / "figures").glob("*.svg"))) == len(figs)
    # journal figures: at least 200 dpi (the PNG's own resolution record), a vector copy beside each
    from PIL import Image

    for f in figs:
        dpi = Image.open(f).info.get("dpi", (0, 0))[0]
        assert dpi >= 199, (f.name, dpi)


def _check_paired_c_eta_against_the_exact_marginal(results):
    """Each paired ``C_eta`` of the main job against its marginal posterior on a grid, an independent computation.

    The paired term of one liquid depends on its ``C_eta`` and its discrepancy scale only, and no
    other term does, so their marginal is that term's likelihood times the two priors with the
    scale summed out (:func:`granmix.fitting.exact_marginal`, itself checked against an adaptive
    quadrature in ``tests/fitting/test_exact_marginal.py``). The chain's 2.5, 50 and 97.5 % points
    must sit at those probabilities of the exact CDF within 4 Monte Carlo standard errors,
    ``sqrt(p (1 - p) / ESS)`` with ``ESS = steps x walkers / tau`` of the chain itself: in a heavy
    tail a small error of probability is a large one of value, so the comparison is made in
    probability. Narrowing the sampled ``ln C_eta`` by 15 % about its median moved the 2.5 % point
    to 0.034 on the shipped data (tolerance 0.0077): caught.
    """
    import json
    import math

    import numpy as np
    import pandas as pd

    from granmix.fitting.config import load_config, problem_from_config
    from granmix.fitting.sensitivity import exact_marginal

    problem = problem_from_config(load_config("default"))
    problem.check(sampling=True).prepare()
    samples = pd.read_csv(results / "samples.csv.gz")
    d = json.loads((results / "summary.json").read_text())["sampling"]
    for c_eta, sigma in (("C_eta_x10", "sigma_paired_x10"), ("C_eta_x20", "sigma_paired_x20")):
        m = exact_marginal(problem, c_eta, sigma)
        ess = d["n_steps"] * d["n_walkers"] / d["tau"][c_eta]
        for p in (0.025, 0.5, 0.975):
            at = float(m["cdf"](np.percentile(samples[c_eta], 100 * p)))
            tol = 4 * math.sqrt(p * (1 - p) / ess)
            assert abs(at - p) < tol, (c_eta, p, at, tol)


def test_the_readme_comparison_tells_a_changed_word_or_a_moved_number_from_sampling_noise():
    said = "a0_dry = 0.2079, 95 % HDI [0.1986, 0.2182] (posterior median; identified)"
    assert same_within_sampling_error(said, "a0_dry = 0.208, 95 % HDI [0.1986, 0.2187] (posterior median; identified)")
    assert not same_within_sampling_error(said, said.replace("identified", "a bound"))
    assert not same_within_sampling_error(said, said.replace("0.2079", "0.25"))
    chain = "the chain's median and HDI ends are within -0.2, -1.6 and -3.0 % of the exact ones"
    assert same_within_sampling_error(chain, chain.replace("-0.2, -1.6 and -3.0", "-0.1, -0.8 and -1.7"))
    assert not same_within_sampling_error(chain, chain.replace("-3.0 %", "-9.0 %"))


def test_main_job_runs_on_the_shipped_data_and_reproduces_the_stored_run_within_sampling_error(tmp_path, capsys):
    """The README's first command end to end (about 40 s): the report, the shipped calibration's
    convergence and exact-marginal check, ``validate``, and the run against the one the README renders
    from (``docs/run/``): words exactly, numbers within a chain's Monte Carlo error."""
    import json

    from granmix.cli import main

    assert main(["run", "--out", str(tmp_path / "rep"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (tmp_path / "rep" / "report.html").exists() and (tmp_path / "rep" / "summary.md").exists()
    assert {"a0_dry", "C_eta_x10", "C_eta_x20"} <= set(out["best"])
    assert any(c["parameter"] == "a0_dry" for c in out["credibility"])
    kinds = {s["kind"] for s in out["scores"]}
    assert "simulated" in kinds and "published-law" in kinds and "tabulated" in kinds
    # every literature table is scored in tau*, p* and T
    tab = [s for s in out["scores"] if s["kind"] == "tabulated"]
    assert len({s["dataset"] for s in tab}) == 15 and {s["quantity"] for s in tab} == {"tau_star", "p_star", "T_scaled"}
    # C_eta comes from the paired terms, one per liquid, each with its identifiability in the headline
    assert any(line.startswith("C_eta_x10") and ("HDI" in line or "bound" in line) for line in out["summary"])
    # no headline calls a pooled C_eta identified: the groups are pooled only with their agreement test
    pooled = [line for line in out["summary"] if "groups pooled" in line]
    # one value for the groups is rejected or not: a test that does not reject does not show that they agree
    assert pooled and all(
        re.search(r"one value for both groups: (not )?rejected \(p = ", line) and "predictive" in line
        for line in pooled
    )
    # the C_eta headline is the liquid's measured slope, and a secant parameter is never read against 247
    assert any(line.startswith("C_eta from the liquid's measured slope") for line in out["summary"])
    assert not any(re.match(r"C_eta_x\d+ .*247", line) for line in out["summary"])
    text = (tmp_path / "rep" / "report.html").read_text()
    for fig in (
        "validation_map_tau_star",
        "tabulated_apparent_viscosity",
        "dem_vs_literature",
        "suspension_acceptance",
        "paired_differences",
        "c_eta_estimators",
        "viscous_map",
    ):
        assert f"id='fig-{fig}'" in text, fig
    assert "id='c_eta'" in text and "id='c_eta_statements'" in text
    # the model ranked against the rheologies a user would pick instead, on the dry and the saturated data
    # the model's findings on the saturated reference: the crossover St and the Bagnold coefficient
    assert "viscous-to-inertial crossover" in text and "Bagnold coefficient" in text
    assert "id='rheology_comparison'" in text and "id='fig-rheology_comparison_flowing'" in text
    ranked = [line for line in out["summary"] if "PSIS-LOO elpd" in line]
    assert {line.split(",")[0] for line in ranked} == {"dry", "saturated"}
    assert all(line.count(" > ") >= 2 for line in ranked)  # three rheologies each
    # the README renders from the products its run stored in docs/run/ (tests/test_docs_readings.py, exact);
    # this run says the same as that stored run, its words exactly and its numbers within the sampler's
    # Monte Carlo error: a chain's random path depends on the libraries' versions and the machine
    from pathlib import Path

    from granmix.pipeline import steps
    from granmix.reports.readings import readme as rb

    root = Path(__file__).resolve().parents[2]
    diffs = steps.run_differences(out, root)
    assert not diffs, "docs/run/ is stale: run granmix pipeline run --step readme\n" + "\n".join(diffs)
    stored = steps.readme_blocks_from_products(root / steps.RUN_PRODUCTS)
    # its reading of the run (a0 against Table 1, C_eta, Boyer's frame) is written from this run's files
    assert same_within_sampling_error(stored["run-reading"].strip(), rb.reading_block(out, tmp_path / "rep").strip()), (
        "docs/run/'s reading is stale"
    )
    # the C_eta headline as the README states it is the run's stored one (no sampling in it: exact)
    stored_ce = json.loads((tmp_path / "rep-results" / "summary.json").read_text())["c_eta"]["liquid_slope"]
    h = stored_ce["headline"]
    if h["basis"] == "one value":
        assert f"`C_eta = {h['value']:.0f} +- {h['err']:.0f}`" in stored["run-reading"], "C_eta headline is stale"
    else:  # a trend in nu: each concentration's value, as the run stored it
        per_nu = ", ".join(f"{r['C_eta']:.0f} +- {r['C_eta_err']:.0f}" for r in stored_ce["per_nu"])
        assert f"`C_eta` = {per_nu} at `nu`" in stored["run-reading"], "C_eta headline is stale"
    # the LOO margins are each named: over the runner-up, and over the paper's model where it is neither
    for line in (x for x in out["summary"] if "PSIS-LOO elpd" in x and "ranks first by" in x):
        assert "(the runner-up)" in line
        order = [part.split(" (")[0].split()[-1] for part in line.split("elpd ")[1].split(";")[0].split(" > ")]
        assert ("over the paper's model by" in line) == ("paper" in order[2:]), line
    # the run's stage times: the comparison is part of the calibration, and the stages add up to the run
    st = out["stage_times_s"]
    assert 0 < st["rheology_comparison"] <= st["calibration"]
    assert st["calibration"] + st["validation"] + st["report"] <= out["wall_time_s"] + 1e-6
    assert out["machine"]["cores"] == os.cpu_count()  # the machine it ran on, this one
    assert math.isfinite(out["machine"]["load_average_1min"])
    # the README's run-time sentence has the form the script writes (its numbers are another run's)
    said = stored["run-time"].strip()

    def form(text):  # numbers, and a time's unit (seconds under a minute), replaced
        return re.sub(r"\d+(\.\d+)?( min\b| s\b)?", "N", text)

    assert form(said) == form(rb.run_time_block(out)), "README.md's run-time sentence is stale"
    # the shipped calibration's chain converged by the rule it states (a headline from a chain that has
    # not settled would not be one to sign)
    (chain,) = [line for line in out["summary"] if line.startswith("chain:")]
    assert "converged: True (" in chain, chain
    _check_paired_c_eta_against_the_exact_marginal(tmp_path / "rep-results")
    # the viscous map's eta_v and alpha per nu (the compare group reads its datasets)
    for table in ("acceptance", "dem_vs_literature", "viscous_map"):
        assert f"id='{table}'" in text or f'id="{table}"' in text, table
    # `granmix validate` (granmix.cli.validation) rescores the results folder: the same scores, written
    # through a temporary file that does not stay behind
    import io

    import pandas as pd

    res = tmp_path / "rep-results"
    assert main(["validate", str(res), "--csv"]) == 0
    printed = pd.read_csv(io.StringIO(capsys.readouterr().out))
    written = pd.read_csv(res / "scores.csv")
    assert printed.shape == written.shape and len(written) == len(out["scores"])
    assert not [f.name for f in res.iterdir() if f.name.endswith(".tmp")]


def test_report_data_status_names_pending_unresolved_withdrawn_and_flagged_points():
    import pandas as pd

    from granmix.reports.sections import data_status

    meta = {
        "provenance": {
            "pending_points": [{"key": "a", "estimated_core_hours": 1.25}, {"key": "b", "estimated_core_hours": 0.5}],
            "unresolved_points": [{"key": "c"}],
            "withdrawn_runs": [{"key": "d"}, {"key": "e"}],
        }
    }
    table = pd.DataFrame({"flags": ["", "tau_star non-stationary", None]})
    text = data_status(meta, table)
    assert "2 planned points not yet run (about 1.8 core-h)" in text
    assert "1 point unresolved" in text and "2 runs withdrawn" in text and "1 point with a reducer flag" in text
    assert data_status({"provenance": {}}, pd.DataFrame({"flags": ["", ""]})) == "-"


def test_report_data_status_counts_the_points_whose_errors_are_by_the_old_rule_and_names_their_rerun():
    import pandas as pd

    from granmix.reports.sections import data_status

    table = pd.DataFrame({"flags": ["", "", ""], "sem_method": ["acf", "blocks-1tau", "blocks-1tau"]})
    text = data_status({"provenance": {"rerun": {"rerun": "dry-v6"}}}, table)
    assert "2 of 3 points with errors by the old rule" in text and "dry-v6 pending" in text
    assert data_status({"provenance": {}}, table.assign(sem_method="acf")) == "-"


def test_flagged_points_are_drawn_hollow_in_the_data_figures(tmp_path):
    import numpy as np
    import pandas as pd

    import granmix.data as gd
    from granmix.data.dataset import write_dataset
    from granmix.model import presets
    from granmix.reports.figures import fig_apparent_viscosity, fig_flow_curves

    df = pd.DataFrame(
        {
            "nu": [0.6, 0.6, 0.6],
            "shear_rate_star": [1e-4, 1e-3, 1e-2],
            "tau_star": [4e-3, 5e-3, 7e-3],
            "tau_star_sem": [1e-4] * 3,
            "flags": ["", "tau_star non-stationary", ""],
        }
    )
    meta = {
        "id": "hollow-dem",
        "title": "t",
        "kind": "simulated",
        "citation": {"authors": "t", "year": 1},
        "source": "t",
        "material": "chialvo-2012-dry",
        "columns": {c: {"unit": "text" if c == "flags" else "-"} for c in df.columns},
        "dimensionless": {},
        "uncertainty": {"tau_star": {"column": "tau_star_sem", "source": "t"}},
        "licence": "CC0",
        "provenance": {},
    }
    ds = gd.read_dataset(write_dataset(tmp_path / "hollow-dem", meta, df))
    mat = presets.get("chialvo-2012-dry")
    for fig, x_of in ((fig_flow_curves(ds, mat), lambda r: r), (fig_apparent_viscosity(ds, mat), lambda r: 0.6)):
        markers = [ln for ln in fig.axes[0].get_lines() if ln.get_marker() == "o"]
        hollow = [ln for ln in markers if str(ln.get_markerfacecolor()) == "none"]
        filled = [ln for ln in markers if str(ln.get_markerfacecolor()) != "none"]
        assert len(hollow) == 1 and np.allclose(hollow[0].get_xdata(), [x_of(1e-3)])
        assert sum(len(ln.get_xdata()) for ln in filled) == 2
        assert any("hollow" in t.get_text() for t in fig.texts)


def test_importing_the_figures_does_not_switch_the_users_backend():
    import subprocess
    import sys

    code = (
        "import matplotlib; matplotlib.use('svg'); import granmix.reports.figures; "
        "assert matplotlib.get_backend() == 'svg', matplotlib.get_backend()"
    )
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


def test_summary_tables_are_markdown_tables():
    import numpy as np
    import pandas as pd

    from granmix.reports.markdown import markdown_table

    text = markdown_table(pd.DataFrame({"parameter": ["a0", "C|eta"], "median": [0.208866, np.nan]}))
    assert text.splitlines() == ["| parameter | median |", "|---|---|", "| a0 | 0.2089 |", "| C\\|eta | - |"]


def test_every_command_line_option_has_help_text():
    import argparse

    from granmix.cli import build_parser

    missing = []

    def walk(parser, prefix):
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, prefix + [name])
            elif not action.help:
                missing.append(" ".join(prefix + [action.option_strings[0] if action.option_strings else action.dest]))

    walk(build_parser(), ["granmix"])
    assert not missing, missing
