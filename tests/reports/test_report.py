"""The main job on synthetic data: the HTML report embeds every figure and every table."""

import re

import pytest

from granmix.fitting import calibrate
from granmix.reports import make_report

from ..fitting.test_calibration import config, synthetic_root  # noqa: F401


def test_report_embeds_all_figures_and_tables(synthetic_root, tmp_path):  # noqa: F811
    cfg = config()
    cfg["sampling"].update(steps=400, until_converged=False)
    with pytest.warns(RuntimeWarning, match="shorter than 50 autocorrelation times"):
        res = calibrate(cfg, out=tmp_path / "res", progress=False)
    html_path = make_report(res, tmp_path / "rep")
    text = html_path.read_text()
    imgs = re.findall(r"<img [^>]*src='data:image/png;base64,([A-Za-z0-9+/=]+)'", text)
    figs = list((tmp_path / "rep" / "figures").glob("*.png"))
    assert len(imgs) == len(figs) >= 12
    assert all(len(b) > 1000 for b in imgs)
    for table_id in ("provenance", "parameters", "credibility", "scores", "paper_method", "findings"):
        assert f"id='{table_id}'" in text or f'id="{table_id}"' in text
    assert "NOT the authors' data" in text or "not the authors' points" in text
    assert (tmp_path / "rep" / "summary.md").exists() and len(list((tmp_path / "rep" / "figures").glob("*.svg"))) == len(figs)


def test_main_job_runs_on_the_shipped_data_and_writes_the_report(tmp_path, capsys):
    import json

    from granmix.cli import main

    assert main(["run", "--out", str(tmp_path / "rep"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (tmp_path / "rep" / "report.html").exists() and (tmp_path / "rep" / "summary.md").exists()
    assert {"a0_dry", "C_eta"} <= set(out["best"])
    assert any(c["parameter"] == "a0_dry" for c in out["credibility"])
    kinds = {s["kind"] for s in out["scores"]}
    assert "simulated" in kinds and "published-law" in kinds
    assert out["wall_time_s"] < 180


def test_report_data_status_names_pending_unresolved_withdrawn_and_flagged_points():
    import pandas as pd

    from granmix.reports.report import data_status

    meta = {"provenance": {"pending_points": [{"key": "a", "estimated_core_hours": 1.25},
                                              {"key": "b", "estimated_core_hours": 0.5}],
                           "unresolved_points": [{"key": "c"}],
                           "withdrawn_runs": [{"key": "d"}, {"key": "e"}]}}
    table = pd.DataFrame({"flags": ["", "tau_star non-stationary", None]})
    text = data_status(meta, table)
    assert "2 planned points not yet run (about 1.8 core-h)" in text
    assert "1 point unresolved" in text and "2 runs withdrawn" in text and "1 point with a reducer flag" in text
    assert data_status({"provenance": {}}, pd.DataFrame({"flags": ["", ""]})) == "-"
