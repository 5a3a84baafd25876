"""What the redesigned figures claim to draw, checked on the drawn artists (issue 22, item 7).

One meaning per encoding: the paired runs' colour is the liquid and matches its slope; the
estimators' pooled intervals are drawn where the HDI is; the temperature has one panel per
saturated variant; the Newtonian figure's model is the material the Boyer score was computed for.
"""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from matplotlib.colors import to_hex  # noqa: E402

import granmix.data as gd  # noqa: E402
from granmix.model.kinetic_theory import viscosity_function  # noqa: E402
from granmix.reports import figures as F  # noqa: E402

X10, X20 = "granmix-dem-paired-ns2015-eta0.00215", "granmix-dem-paired-ns2015-eta0.0043"
OTHER = "granmix-dem-ceta-paired-ns2015[eta0_star=0.0005375]"


def _lines_through_origin(ax):
    """``{colour: slope}`` of the drawn straight lines that start at the origin (the slopes)."""
    out = {}
    for ln in ax.get_lines():
        x, y = (np.asarray(v, float) for v in ln.get_data())
        if x.size > 2 and x[0] == 0 and y[0] == 0 and x[-1] > 0:
            out[to_hex(ln.get_color())] = (y[-1] / x[-1]) * 1e6  # the axis is in units of 1e-6
    return out


def test_paired_runs_figure_draws_only_the_calibrations_liquids_each_in_its_slopes_colour():
    dss = [gd.load(i) for i in (X10, X20, OTHER)]
    groups = [("C_eta_x10", 1086.0, (558.0, 2096.0), X10), ("C_eta_x20", 686.5, (431.0, 1010.0), X20)]
    fig = F.fig_paired_differences(dss, group_slopes=groups)
    ax = fig.axes[0]
    slopes = _lines_through_origin(ax)
    assert sorted(round(v, 6) for v in slopes.values()) == [686.5, 1086.0]  # no Table 1 line: another estimator
    # every point's colour is the colour of its liquid's slope, and the third dataset is not drawn
    drawn = {}
    for c in ax.containers:
        x = np.asarray(c.lines[0].get_xdata(), float) / 1e6
        drawn.setdefault(to_hex(c.lines[0].get_color()), set()).update(np.round(x, 12))
    eta = {X10: 0.00215, X20: 0.0043}
    for did, slope in (("C_eta_x10", 1086.0), ("C_eta_x20", 686.5)):
        colour = next(k for k, v in slopes.items() if abs(v - slope) < 1e-6)
        ds = dss[0] if did.endswith("x10") else dss[1]
        expected = set(np.round(eta[ds.id] * ds.table["shear_rate_star"].to_numpy(float), 12))
        assert drawn[colour] == expected
    assert len(drawn) == 2
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert sum("eta_0" in t for t in labels) == 2 and any("hollow" in t for t in labels)
    plt.close(fig)


def test_estimators_figure_draws_each_interval_from_its_ends_the_one_value_first_then_each_cap():
    secant = pd.DataFrame(
        {"eta0_star": [0.00215, 0.00215, 0.0043], "nu": [0.59, 0.6, 0.59], "C_eta": [1300.0, 1000.0, 700.0]}
    ).assign(C_eta_err=30.0)
    slope = pd.DataFrame({"group": "all", "nu": [0.59, 0.6], "C_eta": [200.0, 400.0], "C_eta_err": [100.0, 100.0]})
    summary = {
        "liquid_slope": {
            "headline": {"basis": "one value", "value": 300.0, "interval95": (161.4, 438.6)},
            "pooled_by_cap": [{"median": 300.0, "hdi95": (100.0, 500.0)}, {"median": 300.0, "hdi95": (-400.0, 1000.0)}],
        },
        "secant": {
            "groups_by_cap": {
                "0.00215": [{"median": 1100.0, "hdi95": (650.0, 1800.0)}],
                "0.0043": [{"median": 690.0, "hdi95": (500.0, 900.0)}],
            }
        },
        "reference": 247.0,
    }
    fig = F.fig_c_eta_estimators(None, secant, summary, liquid_slope=slope)
    pooled = fig.axes[1]
    drawn = [
        (round(float(seg[:, 0].mean()), 3), float(seg[:, 1].min()), float(seg[:, 1].max()))
        for c in pooled.containers
        for seg in c.lines[2][0].get_segments()
    ]
    # the headline's one value, then its two caps, side by side; each secant's one cap
    assert [d[1:] for d in sorted(drawn)] == [
        (161.4, 438.6),
        (100.0, 500.0),
        (-400.0, 1000.0),
        (650.0, 1800.0),
        (500.0, 900.0),
    ]
    assert [t.get_text() for t in fig.legends[0].get_texts()][0].startswith("Table 1: 247")
    plt.close(fig)


def test_temperature_figure_has_one_panel_per_saturated_variant_and_one_for_the_dry_runs():
    ids = ["granmix-dem-dry", "granmix-dem-ns2015", "granmix-dem-ns2015-drag"]
    fig = F.fig_temperature([gd.load(i) for i in ids])
    titles = [a.get_title() for a in fig.axes]
    assert len(fig.axes) == 4
    assert "dry" in titles[1] and titles[2].endswith("lines") and "ns2015-drag" in titles[3]
    # in a saturated panel the colour is the liquid: one colour per eta0*, not per (dataset, rate)
    colours = {to_hex(c.lines[0].get_color()) for c in fig.axes[2].containers}
    assert len(colours) == 1  # granmix-dem-ns2015 is one liquid, at two rates
    plt.close(fig)


def test_newtonian_figure_draws_the_scored_material_with_where_its_c_eta_came_from():
    ds = gd.load(X10)
    m = ds.material.with_params(C_eta=1086.0)
    nu = np.array([0.40, 0.50])
    boyer = pd.DataFrame({"nu": nu, "law": [10.0, 30.0], "law_err": [1.0, 3.0]})
    fig = F.fig_newtonian_viscosity(boyer, m, "C_eta_x10, calibrated on " + X10)
    model = next(ln for ln in fig.axes[0].get_lines() if "C_eta_x10" in ln.get_label())
    x, y = (np.asarray(v, float) for v in model.get_data())
    # eq (30) at the scored C_eta, an independent evaluation at the line's own abscissae
    assert y == pytest.approx(viscosity_function(x, m.nu_c, 1086.0), rel=1e-12)
    plt.close(fig)


def test_parameter_names_are_typeset_and_two_groups_stay_apart():
    from granmix.reports.figures._common import parameter_label

    assert parameter_label("C_eta_x10") == r"$C_\eta$ (x10)" != parameter_label("C_eta_x20")
    assert parameter_label("a0_mu1") == r"$a_0$ ($\mu_p$ = 1)"
    # the friction config's names: "p" stands for the decimal point
    assert parameter_label("a0_dry_mu0p1") == r"$a_0$ (dry $\mu_p$ = 0.1)"
    assert parameter_label("sigma_dry_mu0") == r"$\sigma$ (dry $\mu_p$ = 0)"
    assert parameter_label("C_eta_x10", log10=True).startswith(r"$\log_{10}$ $C_\eta$")
    assert parameter_label("unknown_name") == "unknown_name"  # not guessed


def test_the_corner_plot_labels_each_axis_with_the_typeset_name_and_its_sampling_space():
    rng = np.random.default_rng(3)
    samples = np.column_stack([rng.normal(0.2, 0.01, 500), np.exp(rng.normal(7.0, 0.3, 500))])
    fig = F.fig_corner(samples, ["a0_dry", "C_eta_x10"], log_parameters=["C_eta_x10"])
    labels = {a.get_xlabel() for a in fig.axes} | {a.get_ylabel() for a in fig.axes}
    assert {r"$a_0$ (dry)", r"$\log_{10}$ $C_\eta$ (x10)"} <= labels
    plt.close(fig)


def test_the_corner_plot_states_the_headlines_median_and_hdi_not_other_quantiles():
    rng = np.random.default_rng(4)
    samples = np.column_stack([rng.normal(0.2, 0.01, 500), np.exp(rng.normal(7.0, 0.3, 500))])
    heads = {"a0_dry": (0.2085, (0.1981, 0.2187)), "C_eta_x10": (1086.0, (558.3, 2096.0))}
    fig = F.fig_corner(samples, ["a0_dry", "C_eta_x10"], log_parameters=["C_eta_x10"], intervals=heads)
    a, c = fig.axes[0], fig.axes[3]  # the two diagonal panels
    assert a.get_title() == "$a_0$ (dry) = 0.2085\n95 % HDI [0.1981, 0.2187]"
    dashed = sorted(ln.get_xdata()[0] for ln in c.get_lines() if ln.get_linestyle() == "--")
    assert dashed == pytest.approx(np.log10([558.3, 1086.0, 2096.0]))  # in the space it is drawn in
    plt.close(fig)


def test_the_corner_plot_states_a_bound_only_parameter_as_its_bound():
    rng = np.random.default_rng(5)
    samples = np.column_stack([rng.normal(0.2, 0.01, 500), np.abs(rng.normal(0.0, 0.3, 500))])
    fig = F.fig_corner(samples, ["a0_dry", "sigma_paired_x20"], intervals={"sigma_paired_x20": ("<", 0.7525)})
    assert fig.axes[3].get_title() == "$\\sigma$ (paired x20) < 0.7525\nat 95 % (a bound only)"
    assert [ln.get_xdata()[0] for ln in fig.axes[3].get_lines() if ln.get_linestyle() == "--"] == [0.7525]
    plt.close(fig)


def test_the_corner_plots_contours_hold_68_and_95_percent_of_the_samples_as_its_caption_says():
    from matplotlib.contour import ContourSet

    rng = np.random.default_rng(6)
    samples = np.column_stack([rng.normal(0.2, 0.01, 20000), rng.normal(0.1, 0.02, 20000)])
    fig = F.fig_corner(samples, ["a0_dry", "sigma_dry"])
    panel = fig.axes[2]  # row 1, column 0: sigma against a0
    lines = [c for c in panel.collections if isinstance(c, ContourSet) and not c.filled]
    assert len(lines) == 1
    paths = lines[0].get_paths()
    assert len(paths) == 2  # one per level, no more
    inside = [np.mean(p.contains_points(samples)) for p in paths]
    # the fraction of the samples each contour encloses; the 20-bin histogram sets the tolerance
    assert sorted(inside) == pytest.approx([0.68, 0.95], abs=0.03)
    plt.close(fig)


def test_the_autocorrelation_legend_lies_beside_the_axes_not_over_the_curves():
    chain = np.random.default_rng(7).standard_normal((400, 16, 12))
    names = [f"a0_dry_mu{m}" for m in ("0", "0p1", "0p3", "0p5", "0p7", "1")]
    names += [n.replace("a0", "sigma") for n in names]
    fig = F.fig_autocorr(chain, names)
    fig.canvas.draw()
    ax = fig.axes[0]
    legend = ax.get_legend().get_window_extent()
    assert legend.x0 >= ax.get_window_extent().x1  # entirely to the right of the axes
    plt.close(fig)


def test_the_walker_traces_title_sits_just_above_the_first_panel():
    chain = np.random.default_rng(8).standard_normal((200, 16, 12))
    fig = F.fig_traces(chain, [f"p{i}" for i in range(12)])
    # the figure is 15.6 in tall: without its own tight layout the first panel ends at 0.88 of it
    assert fig.axes[0].get_position().y1 > 0.94
    plt.close(fig)
