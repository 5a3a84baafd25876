"""The main job on synthetic data: the HTML report embeds every figure and every table."""

import re

import pytest

from granmix.fitting import calibrate
from granmix.reports import make_report

from .fitting.test_calibration import config, synthetic_root  # noqa: F401


def test_report_embeds_all_figures_and_tables(synthetic_root, tmp_path):  # noqa: F811
    cfg = config()
    cfg["sampling"].update(steps=400, until_converged=False)
    res = calibrate(cfg, out=tmp_path / "res", progress=False)
    html_path = make_report(res, tmp_path / "rep")
    text = html_path.read_text()
    imgs = re.findall(r"<img [^>]*src='data:image/png;base64,([A-Za-z0-9+/=]+)'", text)
    figs = list((tmp_path / "rep" / "figures").glob("*.png"))
    assert len(imgs) == len(figs) >= 12
    assert all(len(b) > 1000 for b in imgs)
    for table_id in ("provenance", "parameters", "credibility", "scores", "paper_method"):
        assert f"id='{table_id}'" in text or f'id="{table_id}"' in text
    assert "NOT the authors' data" in text or "not the authors' points" in text
    assert (tmp_path / "rep" / "summary.md").exists() and len(list((tmp_path / "rep" / "figures").glob("*.svg"))) == len(figs)
