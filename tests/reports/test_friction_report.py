"""The friction series: the report's friction section, from the shipped friction config on the shipped data."""

import numpy as np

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


def _series(nu_J_mu0):
    """Two frictions, the first measured (``nu_J``) but calibrated only when its ``nu_J`` is below 0.64."""
    import numpy as np
    import pandas as pd

    a0 = np.nan if nu_J_mu0 >= 0.64 else 0.15
    return pd.DataFrame(
        {
            "mu": [0.0, 0.5],
            "nu_J": [nu_J_mu0, 0.587],
            "nu_J_low": [nu_J_mu0 - 0.002, 0.585],
            "nu_J_high": [nu_J_mu0 + 0.001, 0.589],
            "a0": [a0, 0.208],
            "a0_low": [a0 - 0.01, 0.198],
            "a0_high": [a0 + 0.01, 0.218],
            "tan_phi_ss": [0.10, 0.386],
            "tan_phi_ss_sem": [0.005, 0.004],
        }
    )


def test_the_friction_figure_says_at_its_friction_why_a_jamming_point_past_the_correlation_length_pole_has_no_a0():
    """Table 2's L has 1 / (0.64 - nu): a friction with nu_J >= 0.64 has no model material, and the
    a0 panel says so where its point would stand instead of leaving a silent gap."""
    import matplotlib.pyplot as plt

    from granmix.reports.figures.friction import fig_friction

    fig = fig_friction(_series(0.6423))
    nu_j_ax, a0_ax = fig.axes[0], fig.axes[1]
    notes = [t for t in a0_ax.texts if "no $a_0$" in t.get_text()]
    assert len(notes) == 1 and notes[0].get_position()[0] == 0.0 and "0.64" in notes[0].get_text()
    pole = [ln for ln in nu_j_ax.lines if np.allclose(ln.get_ydata(), 0.64) and ln.get_linestyle() == ":"]
    assert len(pole) == 1
    plt.close(fig)
    fig = fig_friction(_series(0.630))  # below the pole: calibrated, drawn, and no note
    assert not [t for t in fig.axes[1].texts if "no $a_0$" in t.get_text()]
    plt.close(fig)


def test_the_friction_figure_gives_a_friction_left_out_below_the_pole_its_own_reason_not_the_poles():
    """A friction with nu_J < 0.64 and no a0 is not past the pole: the panel carries its verdict."""
    import matplotlib.pyplot as plt

    from granmix.reports.figures.friction import fig_friction

    series = _series(0.630)
    series["a0"] = [np.nan, 0.208]
    series["a0_verdict"] = ["not calibrated: too few points above nu_c (2 of 3 needed); data shipped", "identified"]
    fig = fig_friction(series)
    notes = [t.get_text() for t in fig.axes[1].texts if "no $a_0$" in t.get_text()]
    assert len(notes) == 1 and "too few points above nu_c (2 of 3 needed)" in notes[0]
    assert "0.64" not in notes[0] and "model material" not in notes[0]
    plt.close(fig)
