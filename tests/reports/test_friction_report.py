"""The friction series: the report's friction section, from the shipped friction config on the shipped data."""

from granmix.fitting import calibrate, load_results
from granmix.fitting.friction import friction_series
from granmix.reports import make_report


def test_the_friction_config_calibrates_one_a0_per_friction_and_the_report_shows_the_laws(tmp_path):
    res = calibrate("friction", out=tmp_path / "res", sample=False, progress=False)
    series = friction_series(load_results(res))
    assert len(series) >= 4 and series["mu"].is_monotonic_increasing
    assert 0.5 in set(series["mu"]) and series["dataset"].str.startswith("granmix-dem-dry").all()
    # the calibration stores the laws with its results; the report reads them and writes nothing there
    assert (res / "friction_laws.json").exists()
    before = {p.name: p.read_bytes() for p in res.iterdir() if p.is_file()}
    html = make_report(res, tmp_path / "rep").read_text()
    assert {p.name: p.read_bytes() for p in res.iterdir() if p.is_file()} == before
    assert "<h2>Friction</h2>" in html and "id='fig-friction'" in html
    # each config's report holds its own sections: no saturated reference in a dry friction calibration
    assert "id='fig-suspension_acceptance'" not in html and "id='fig-paired_differences'" not in html
    assert 'id="friction"' in html or "id='friction'" in html
    assert "nu_J(mu) = " in html and "tan_phi_ss(mu) = " in html
    md = (tmp_path / "rep" / "summary.md").read_text()
    assert "## Friction" in md
    # the report carries the laws as for_friction reads them: a user's own calibration gives a material
    from granmix.data.friction_laws import load_friction_laws
    from granmix.presets import for_friction

    laws = load_friction_laws(tmp_path / "rep" / "friction_laws.json")
    m = for_friction(0.4, laws=laws).material
    assert 0.57 < m.nu_c < 0.64 and 0.1 < m.a0 < 0.4 and 0.2 < m.tan_phi_ss < 0.45
