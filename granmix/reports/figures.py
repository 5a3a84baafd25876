"""Figures in the manner of the paper's (each function returns a matplotlib Figure).

Importing this module does not change the user's plotting backend (a notebook keeps its own);
without a display matplotlib picks a non-interactive one by itself.
"""

from __future__ import annotations

from numpy.typing import ArrayLike
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # annotations only
    from matplotlib.axes import Axes
    from granmix.data.dataset import Dataset
    from matplotlib.figure import Figure
    from granmix.model.material import Material
    import pandas as pd

import matplotlib.pyplot as plt
import numpy as np

from granmix.data.dataset import flagged
from granmix.model import steady_shear_star
from granmix.model.kinetic_theory import f_eta, viscosity_function

__all__ = [
    "fig_flow_curves",
    "fig_apparent_viscosity",
    "fig_newtonian_viscosity",
    "fig_viscosity_functions",
    "fig_eq40_lines",
    "fig_temperature",
    "fig_stress_parts",
    "fig_eta0_effect",
    "fig_corner",
    "fig_traces",
    "fig_stokes",
    "fig_autocorr",
    "fig_suspension_acceptance",
    "fig_paired_differences",
    "fig_validation_map",
    "fig_tabulated_apparent_viscosity",
    "fig_dem_vs_literature",
    "fig_friction",
]


def _axes(ax, figsize, n=1, rows=False, **kw):
    """``(fig, ax)`` (``n = 1``) or ``(fig, axes)``: the given axes and their figure, or new ones of ``figsize``.

    Every figure function takes ``ax=`` (one axes, or a sequence of ``n``) to draw into a user's
    own figure, and returns the figure it drew in.
    """
    if ax is None:
        if n == 1:
            return plt.subplots(figsize=figsize, **kw)
        fig, axes = plt.subplots(n, 1, figsize=figsize, **kw) if rows else plt.subplots(1, n, figsize=figsize, **kw)
        return fig, list(np.atleast_1d(axes))
    if n == 1:
        return ax.figure, ax
    axes = list(np.atleast_1d(ax))
    if len(axes) != n:
        raise ValueError(f"this figure draws {n} panels; ax= gave {len(axes)}")
    return axes[0].figure, axes


def _label(ds):
    return f"{ds.id} [{ds.kind}]"


def predictive_band(
    draws: list[tuple[Material, float]], nu: float, rates: ArrayLike, seed: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """2.5 and 97.5 percentiles of the posterior predictive ``tau*`` over ``rates`` at ``nu``.

    ``draws`` is a list of ``(material, sigma)``: a posterior draw of the
    material and the dataset's discrepancy scale (lognormal scatter).
    """
    rng = np.random.default_rng(seed)
    # one normal deviate per draw, shared across rates: the marginal distribution at each rate is the
    # predictive one, and the band edges come out smooth
    curves = np.array(
        [np.log(steady_shear_star(m, nu, rates).tau_star) + sig * rng.standard_normal() for m, sig in draws]
    )
    lo, hi = np.percentile(curves, [2.5, 97.5], axis=0)
    return np.exp(lo), np.exp(hi)


def fig_flow_curves(
    ds: Dataset, material: Material, ppc: pd.DataFrame | None = None, draws: list | None = None, ax: Axes | None = None
) -> Figure:
    """tau* vs gammadot* at each nu: data (symbols) and model (lines) -- paper Figs 1, 7a, 8a.

    With ``draws`` (posterior draws, see :func:`predictive_band`), each line gets its 95 % predictive band.
    """
    df = ds.with_dimensionless()
    u = ds.uncertainty("tau_star")
    fig, ax = _axes(ax, (6.4, 4.8))
    nus = sorted(df["nu"].unique())
    cmap = plt.get_cmap("viridis")
    rs = np.logspace(np.log10(df["shear_rate_star"].min()) - 0.5, np.log10(df["shear_rate_star"].max()) + 0.3, 120)
    bad = flagged(df, "tau_star")
    for i, nu in enumerate(nus):
        c = cmap(0.9 * i / max(1, len(nus) - 1))  # viridis's last tenth is too pale on white
        g = df[(df["nu"] == nu) & ~bad]
        ax.errorbar(
            g["shear_rate_star"],
            g["tau_star"],
            yerr=u[g.index.to_numpy()],
            fmt="o",
            ms=4,
            color=c,
            label=f"nu = {nu:g}",
        )
        gf = df[(df["nu"] == nu) & bad]
        if len(gf):  # hollow: not a steady state, left out of the fit and the scores
            ax.errorbar(
                gf["shear_rate_star"], gf["tau_star"], yerr=u[gf.index.to_numpy()], fmt="o", ms=5, color=c, mfc="none"
            )
        ax.plot(rs, steady_shear_star(material, nu, rs).tau_star, "-", color=c, lw=1)
        if draws:
            lo, hi = predictive_band(draws, nu, rs)
            ax.fill_between(rs, lo, hi, color=c, alpha=0.12, lw=0)
        elif ppc is not None and len(ppc):
            p = ppc[(ppc["dataset"] == ds.id) & (np.isclose(ppc["nu"], nu))].sort_values("shear_rate_star")
            if len(p):
                ax.fill_between(p["shear_rate_star"], p["pred_lo95"], p["pred_hi95"], color=c, alpha=0.15, lw=0)
    ax.axvline(1e-2, color="0.5", ls=":", lw=1)
    ax.set(xscale="log", yscale="log", xlabel="gammadot*", ylabel="tau*", title=_label(ds))
    ax.legend(fontsize=7, ncol=2)
    fig.subplots_adjust(bottom=0.2)
    fig.text(
        0.01,
        0.01,
        "symbols: data with stated uncertainty"
        + ("; hollow: flagged non-stationary, not used in the fit" if bad.any() else "")
        + "; lines: calibrated model (least squares); bands: 95% posterior predictive "
        "(parameters and discrepancy); dotted: gammadot* = 1e-2",
        fontsize=8,
        wrap=True,
    )
    return fig


def fig_apparent_viscosity(ds: Dataset, material: Material, ax: Axes | None = None) -> Figure:
    """tau*/gammadot* vs nu at each rate, with the data's standard errors -- paper Figs 2, 7b, 8b."""
    df = ds.with_dimensionless()
    u = ds.uncertainty("tau_star") if "tau_star" in (ds.metadata.get("uncertainty") or {}) else np.zeros(len(df))
    fig, ax = _axes(ax, (6.4, 4.8))
    rates = sorted(df["shear_rate_star"].unique())
    bad = flagged(df, "tau_star")
    nu_line = np.linspace(max(0.3, df["nu"].min() - 0.05), min(0.66, df["nu"].max() + 0.02), 200)
    cmap = plt.get_cmap("plasma")
    for i, r in enumerate(rates):
        c = cmap(0.85 * i / max(1, len(rates) - 1))  # plasma's yellow end is too pale on white
        g = df[(df["shear_rate_star"] == r) & ~bad]
        ax.errorbar(
            g["nu"],
            g["tau_star"] / r,
            yerr=u[g.index.to_numpy()] / r,
            fmt="o",
            color=c,
            ms=4,
            capsize=2,
            label=f"gammadot* = {r:g}",
        )
        gf = df[(df["shear_rate_star"] == r) & bad]
        if len(gf):  # hollow: flagged non-stationary
            ax.errorbar(
                gf["nu"],
                gf["tau_star"] / r,
                yerr=u[gf.index.to_numpy()] / r,
                fmt="o",
                color=c,
                ms=5,
                mfc="none",
                capsize=2,
            )
        ax.plot(nu_line, steady_shear_star(material, nu_line, r).apparent_viscosity, "-", color=c, lw=1)
    ax.axvline(material.nu_c, color="0.5", ls=":", lw=1)
    ax.set(yscale="log", xlabel="nu", ylabel="tau*/gammadot*", title=_label(ds))
    ax.legend(fontsize=7)
    if bad.any():
        fig.text(0.01, 0.01, "hollow: flagged non-stationary, not used in the fit", fontsize=8)
    return fig


def fig_newtonian_viscosity(boyer_pts: pd.DataFrame, material: Material, ax: Axes | None = None) -> Figure:
    """Relative viscosity vs nu: Boyer et al. (2011) law and the model's St -> 0 limit F_eta(nu)."""
    fig, ax = _axes(ax, (6.4, 4.8))
    ax.errorbar(
        boyer_pts["nu"],
        boyer_pts["law"],
        yerr=boyer_pts["law_err"],
        fmt="s",
        ms=4,
        label="Boyer et al. 2011 law [published-law], phi_m = 0.585",
    )
    nu = np.linspace(0.3, material.nu_c - 1e-3, 200)
    ax.plot(
        nu,
        viscosity_function(nu, material.nu_c, material.C_eta),
        "-",
        label=f"model F_eta, calibrated C_eta = {material.C_eta:.4g}",
    )
    if abs(material.C_eta - 247.0) > 1e-9:
        ax.plot(nu, viscosity_function(nu, material.nu_c, 247.0), "--", label="model F_eta, paper's C_eta = 247")
    ax.plot(nu, f_eta(nu, material.nu_c), ":", color="0.4", label="f_eta (eq (35), C_eta -> inf)")
    ax.set(
        yscale="log", xlabel="nu", ylabel="(tau/gammadot)/eta0 as St -> 0", title="Newtonian regime: relative viscosity"
    )
    ax.legend(fontsize=7)
    return fig


def fig_viscosity_functions(material: Material, ax: Axes | None = None) -> Figure:
    """F_eta/C_eta and f_eta/C_eta vs nu -- paper Fig 5."""
    fig, ax = _axes(ax, (6.4, 4.8))
    nu = np.linspace(0.0, 0.7, 400)
    ax.plot(
        nu, viscosity_function(nu, material.nu_c, material.C_eta) / material.C_eta, "-", label="F_eta / C_eta (eq (30))"
    )
    with np.errstate(invalid="ignore"):
        fe = f_eta(nu, material.nu_c) / material.C_eta
    ax.plot(nu[np.isfinite(fe)], fe[np.isfinite(fe)], "--", label="f_eta / C_eta (eq (35))")
    ax.set(
        yscale="log",
        xlabel="nu",
        ylabel="liquid viscosity function / C_eta",
        ylim=(1e-3, 10),
        title=f"Fig 5 analogue (C_eta = {material.C_eta:.4g}, nu_c = {material.nu_c:g})",
    )
    ax.legend()
    return fig


def fig_eq40_lines(lines: pd.DataFrame | None, datasets: dict[str, Dataset], ax: Axes | None = None) -> Figure:
    """The eq (40) straight lines per nu, over the data with their standard errors -- paper Fig 6."""
    fig, ax = _axes(ax, (6.4, 4.8))
    if lines is None or len(lines) == 0:
        ax.text(
            0.5,
            0.5,
            "no nu > nu_c with two or more rates below 1e-2:\nthe eq (40) method cannot run on these data",
            ha="center",
            va="center",
            transform=ax.transAxes,
        )
        return fig
    for _, ln in lines.iterrows():
        ds = datasets[ln["dataset"]]
        df = ds.with_dimensionless()
        top = ln.get("shear_rate_star_max", 1e-2)
        g = df[np.isclose(df["nu"], ln["nu"]) & (df["shear_rate_star"] <= top * (1 + 1e-9))]
        stated = "tau_star" in (ds.metadata.get("uncertainty") or {})
        err = ds.uncertainty("tau_star")[g.index.to_numpy()] if stated else None
        pts = ax.errorbar(g["shear_rate_star"], g["tau_star"], yerr=err, fmt="o", ms=4, capsize=2).lines[0]
        x = np.linspace(0, g["shear_rate_star"].max() * 1.1, 20)
        ax.plot(
            x,
            ln["intercept"] + ln["slope"] * x,
            "--",
            lw=1,
            color=pts.get_color(),
            label=f"{ln['dataset']}, nu = {ln['nu']:g}: C_eta = {ln['C_eta']:.3g}"
            if np.isfinite(ln["C_eta"])
            else f"{ln['dataset']}, nu = {ln['nu']:g}: a0 = {ln['a0']:.3g}",
        )
    ax.set(xlabel="gammadot*", ylabel="tau*", title="eq (40) lines, nu > nu_c")
    ax.legend(fontsize=7)
    return fig


def fig_temperature(dem: object = None, mats: dict | None = None, ax: Axes | None = None) -> Figure:
    """T/(d gammadot)^2 vs nu -- paper Fig 9 (left, saturated soil) and against the DEM T (right)."""
    from granmix.model import presets

    fig, (ax, bx) = _axes(ax, (11, 4.6), n=2)
    soil = presets.get("saturated-soil")
    nu = np.linspace(0.3, 0.66, 300)
    for r, ls in ((1e-7, "-"), (1e-6, "-."), (1e-5, "--")):
        ax.plot(nu, steady_shear_star(soil, nu, r).T_scaled, ls, label=f"saturated, gammadot* = {r:g}")
    ax.plot(
        nu, steady_shear_star(soil.with_params(eta0=0.0), nu, 1e-5).T_scaled, ":", color="k", label="dry (any rate)"
    )
    ax.set(yscale="log", xlabel="nu", ylabel="T / (d gammadot)^2", title="saturated soil preset (Fig 9 analogue)")
    ax.legend(fontsize=8)
    markers = {"dry": "o", "lubricated": "s"}
    cmap = plt.get_cmap("plasma")
    for ds in dem or []:
        t = ds.table
        if "T_scaled" not in t:
            continue

        t = t[~flagged(t, "T_star")]  # non-stationary temperatures are not steady-state data
        m = (mats or {}).get(ds.id, ds.material)
        kind = "lubricated" if m.eta0 > 0 else "dry"
        rates = sorted(t["shear_rate_star"].unique())
        for r in rates:
            c = cmap(min(1.0, max(0.0, (np.log10(r) + 5.0) / 5.0)))  # one colour per rate across datasets
            g = t[t["shear_rate_star"] == r]
            bx.errorbar(
                g["nu"],
                g["T_scaled"],
                yerr=g["T_scaled_sem"],
                fmt=markers[kind],
                ms=4,
                color=c,
                mfc="none" if kind == "lubricated" else c,
                label=f"{ds.id}, gammadot* = {r:g}",
            )
            bx.plot(nu, steady_shear_star(m, nu, r).T_scaled, "-" if kind == "dry" else "--", color=c, lw=0.8)
    bx.set(
        yscale="log",
        xlabel="nu",
        ylabel="T / (d gammadot)^2",
        title="DEM reproductions [simulated] (symbols) vs model (lines)",
    )
    if bx.get_legend_handles_labels()[0]:  # beside the panel: inside it, it covered the points
        bx.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    else:
        bx.text(0.5, 0.5, "no dataset with a measured granular temperature", ha="center", transform=bx.transAxes)
    return fig


def fig_stress_parts(material: Material, rate: ArrayLike = 1e-6, ax: Axes | None = None) -> Figure:
    """tau* vs nu, dry and saturated, at several rates (Fig 10a); granular and liquid parts (Fig 10b)."""
    fig, (ax, bx) = _axes(ax, (11, 4.6), n=2)
    nu = np.linspace(0.3, 0.66, 300)
    dry = material.with_params(eta0=0.0)
    for r, ls in ((1e-7, "-"), (1e-6, "-."), (1e-5, "--")):
        (line,) = ax.plot(nu, steady_shear_star(material, nu, r).tau_star, ls, label=f"saturated, gammadot* = {r:g}")
        ax.plot(
            nu, steady_shear_star(dry, nu, r).tau_star, ":", color=line.get_color(), label=f"dry, gammadot* = {r:g}"
        )
    ax.set(yscale="log", xlabel="nu", ylabel="tau*", title=f"{material.name} (Fig 10a analogue)")
    ax.legend(fontsize=6)
    r = steady_shear_star(material, nu, rate)
    d = steady_shear_star(dry, nu, rate)
    bx.plot(nu, r.tau_star, "-", label="tau* (saturated)")
    bx.plot(nu, (r.tau_qs + r.tau_col) / material.stress_scale, "-.", label="tau_g* (granular)")
    bx.plot(nu, r.tau_l_star, "--", label="tau_l* (liquid)")
    bx.plot(nu, d.tau_star, ":", color="k", label="tau* (dry)")
    bx.set(yscale="log", xlabel="nu", ylabel="tau*", title=f"gammadot* = {rate:g} (Fig 10b analogue)")
    bx.legend(fontsize=7)
    return fig


def fig_eta0_effect(material: Material, nu: ArrayLike = 0.58, rate: ArrayLike = 1e-6, ax: Axes | None = None) -> Figure:
    """Effect of eta0 on tau* vs gammadot* at nu (Fig 11a) and on tau* vs nu at one rate (Fig 11b)."""
    fig, (ax, bx) = _axes(ax, (11, 4.6), n=2)
    rs = np.logspace(-9, -1, 200)
    nus = np.linspace(0.3, 0.66, 300)
    for f in (0.1, 1.0, 10.0):
        m = material.with_params(eta0=material.eta0 * f)
        ax.plot(rs, steady_shear_star(m, nu, rs).tau_star, "-", label=f"eta0 = {m.eta0:.3g} Pa s")
        bx.plot(nus, steady_shear_star(m, nus, rate).tau_star, "-", label=f"eta0 = {m.eta0:.3g} Pa s")
    dry = material.with_params(eta0=0.0)
    ax.plot(rs, steady_shear_star(dry, nu, rs).tau_star, ":", color="k", label="dry")
    bx.plot(nus, steady_shear_star(dry, nus, rate).tau_star, ":", color="k", label="dry")
    ax.set(xscale="log", yscale="log", xlabel="gammadot*", ylabel="tau*", title=f"{material.name}, nu = {nu} (Fig 11a)")
    bx.set(yscale="log", xlabel="nu", ylabel="tau*", title=f"gammadot* = {rate:g} (Fig 11b)")
    ax.legend(fontsize=7)
    bx.legend(fontsize=7)
    return fig


def fig_stokes(
    material: Material,
    dem: object = None,
    dem_material: Material | None = None,
    draws: list | None = None,
    ax: Axes | None = None,
) -> Figure:
    """Relative viscosity vs Stokes number -- paper Fig 4.

    The model for the Fall et al. material and, where given, lubricated DEM data converted as
    ``(tau/gammadot)/eta0 = tau* / (gammadot* eta0*)``, ``St = gammadot* / eta0*``, with the
    calibrated model of that material (and its 95 % predictive band from posterior draws).
    """
    fig, ax = _axes(ax, (6.4, 4.8))
    St = np.logspace(-4, 3, 200)
    cmap = plt.get_cmap("viridis")
    nus = (0.5, 0.55, 0.58, 0.6)
    for i, nu in enumerate(nus):
        rate = St * material.eta0 / (material.rho_p * material.d**2)
        r = steady_shear_star(material, nu, rate / material.rate_scale)
        ax.plot(St, r.relative_viscosity, "-", color=cmap(i / 3), lw=1, label=f"{material.name} model, nu = {nu}")
    if dem is not None and dem_material is not None and dem_material.eta0 > 0:
        e = dem_material.eta0_star
        t = dem.table
        dn = sorted(t["nu"].unique())
        cm2 = plt.get_cmap("autumn")
        for j, nu in enumerate(dn):
            c = cm2(0.75 * j / max(1, len(dn) - 1))  # the map's yellow end is invisible on white
            g = t[t["nu"] == nu]
            ax.plot(
                g["shear_rate_star"] / e,
                g["tau_star"] / (g["shear_rate_star"] * e),
                "s",
                color=c,
                ms=4,
                label=f"{dem.id} [{dem.kind}], nu = {nu:g}",
            )
            rs = np.logspace(-2, 3, 100) * e
            ax.plot(rs / e, steady_shear_star(dem_material, nu, rs).tau_star / (rs * e), "--", color=c, lw=0.8)
            if draws:
                lo, hi = predictive_band(draws, nu, rs)
                ax.fill_between(rs / e, lo / (rs * e), hi / (rs * e), color=c, alpha=0.12, lw=0)
    ax.set(
        xscale="log",
        yscale="log",
        xlabel="St = rho_p gammadot d^2 / eta0",
        ylabel="(tau/gammadot)/eta0",
        title="relative viscosity vs Stokes number (Fig 4 analogue)",
    )
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles, _ = ax.get_legend_handles_labels()
    if dem is not None:
        handles += [Line2D([], [], color="0.3", ls="--", lw=0.8, label="the DEM material's calibrated model")]
        if draws:
            handles.append(Patch(color="0.3", alpha=0.15, label="its 95 % posterior predictive band"))
    # beside the axes: inside, it covered the curves
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    return fig


def fig_corner(
    samples: ArrayLike,
    names: list,
    truths: dict | None = None,
    log_parameters: tuple | list = (),
    fig: Figure | None = None,
) -> Figure:
    """Posterior corner plot (the ``corner`` package): 1-D and 2-D marginals with 16/50/84 % quantiles.

    ``truths`` maps names to reference values (Table 1), drawn as lines; parameters in
    ``log_parameters`` (log-uniform priors) are drawn as ``log10``, the space they were sampled in.
    """
    import corner

    samples = np.asarray(samples, dtype=float)
    logs = set(log_parameters or ())
    data = np.column_stack([np.log10(samples[:, k]) if n in logs else samples[:, k] for k, n in enumerate(names)])
    labels = [f"log10 {n}" if n in logs else n for n in names]
    tv = None
    if truths:
        tv = [(np.log10(truths[n]) if n in logs else truths[n]) if truths.get(n) is not None else None for n in names]
    k = len(names)
    # each axis spans the central 99 % of the samples and the reference value, a little padded
    ranges = []
    for j in range(k):
        lo, hi = np.quantile(data[:, j], [0.005, 0.995])
        if tv and tv[j] is not None:
            lo, hi = min(lo, tv[j]), max(hi, tv[j])
        pad = 0.05 * (hi - lo or abs(hi) or 1.0)
        ranges.append((lo - pad, hi + pad))
    fig = fig or plt.figure(figsize=(max(6.0, 1.9 * k), max(6.0, 1.9 * k)))
    corner.corner(
        data,
        labels=labels,
        truths=tv,
        truth_color="C3",
        quantiles=[0.16, 0.5, 0.84],
        show_titles=True,
        range=ranges,
        title_fmt=".3g",
        title_kwargs={"fontsize": 8},
        label_kwargs={"fontsize": 9},
        fig=fig,
        max_n_ticks=4,
        plot_datapoints=len(data) < 3000,
    )
    for ax in fig.get_axes():
        ax.tick_params(labelsize=7)
    if truths:
        fig.text(0.98, 0.98, "red lines: the paper's Table 1 values", ha="right", va="top", fontsize=9, color="C3")
    return fig


def fig_autocorr(chain: np.ndarray, names: list, ax: Axes | None = None) -> Figure:
    """Integrated autocorrelation time estimated on the first N steps, against N, with N / 50."""
    import emcee

    n = chain.shape[0]
    Ns = np.unique(np.geomspace(min(100, n), n, 12).astype(int))
    fig, ax = _axes(ax, (6.4, 4.0))
    for k, name in enumerate(names):
        taus = [emcee.autocorr.integrated_time(chain[:N, :, k : k + 1], quiet=True, tol=0)[0] for N in Ns]
        ax.loglog(Ns, taus, "o-", ms=3, label=name)
    ax.loglog(Ns, Ns / 50.0, "k--", label="N / 50 (converged below this line)")
    ax.set(xlabel="steps N", ylabel="tau estimate", title="autocorrelation time vs chain length")
    ax.legend(fontsize=7)
    return fig


def fig_traces(chain: np.ndarray, names: list, ax: Axes | None = None) -> Figure:
    k = len(names)
    fig, axes = _axes(ax, (6.4, 1.3 * k), n=k, rows=True, sharex=True)
    for i, ax in enumerate(axes):
        ax.plot(chain[:, :, i], lw=0.3, alpha=0.4)
        ax.set_ylabel(names[i], fontsize=7)
    axes[-1].set_xlabel("step")
    fig.suptitle("walker traces")
    if ax is None:
        fig.tight_layout()
    return fig


_VARIANT_STYLE = {"ns2015": dict(marker="s", mfc=None, ls="-"), "ns2015-drag": dict(marker="o", mfc="none", ls="--")}


def fig_suspension_acceptance(frames: dict, nu_J: float | None = None, ax: Axes | None = None) -> Figure:
    """Relative viscosity and agitation against St for each liquid variant (issue 11 acceptance).

    ``frames`` maps a variant name to its :func:`granmix.dem.suspension.suspension_frame`.
    Left: ``eta_r = tau*/(eta0* gammadot*)`` with standard errors, one colour per ``nu``, one
    marker per variant; Boyer et al.'s (2011) ``eta_s`` at the same distance from the measured
    jamming point ``nu_J`` drawn as a dotted level at the left edge. Right: ``T / (d gammadot)^2``.
    Flagged (non-stationary) points are hollow and grey-edged.
    """
    from granmix.data.laws import BOYER_2011, boyer_relative_viscosity

    if ax is None:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.4))
    else:
        a1, a2 = ax
        fig = a1.figure
    nus = sorted({round(float(v), 3) for f in frames.values() for v in f["nu"]})
    colours = dict(zip(nus, plt.cm.viridis(np.linspace(0, 0.9, max(len(nus), 1)))))
    for variant, f in frames.items():
        st = _VARIANT_STYLE.get(variant, dict(marker="^", mfc=None, ls=":"))
        for nu in nus:
            g = f[np.isclose(f["nu"], nu)].sort_values("St")
            if g.empty:
                continue
            c = colours[nu]
            for axis, y, e in ((a1, "eta_r", "eta_r_sem"), (a2, "T_scaled", "T_scaled_sem")):
                axis.plot(g["St"], g[y], st["ls"], color=c, lw=0.8)
                for _, r in g.iterrows():
                    hollow = st["mfc"] == "none" or not r["steady"]
                    axis.errorbar(
                        r["St"],
                        r[y],
                        yerr=r[e],
                        marker=st["marker"],
                        color=c,
                        ms=5,
                        capsize=2,
                        mfc="none" if hollow else c,
                        mec="0.5" if not r["steady"] else c,
                    )
    for nu in nus:
        if nu_J is not None and nu < nu_J:
            phi = BOYER_2011["phi_m"] - (nu_J - nu)
            if phi > 0:
                a1.axhline(boyer_relative_viscosity(phi), color=colours[nu], ls=":", lw=1.0, xmax=0.12)
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=colours[nu], lw=2, label=f"nu = {nu:g}") for nu in nus]
    handles += [
        Line2D(
            [],
            [],
            color="k",
            marker=_VARIANT_STYLE.get(v, {}).get("marker", "^"),
            mfc="none" if _VARIANT_STYLE.get(v, {}).get("mfc") == "none" else "k",
            ls=_VARIANT_STYLE.get(v, {}).get("ls", ":"),
            label=v,
        )
        for v in frames
    ]
    if nu_J is not None:
        handles.append(Line2D([], [], color="k", ls=":", label=f"Boyer 2011 at nu_J - nu (nu_J = {nu_J:.3f})"))
    for axis, lab in ((a1, "relative viscosity eta_r = tau*/(eta0* gammadot*)"), (a2, "T / (d gammadot)^2")):
        axis.set_xscale("log")
        axis.set_yscale("log")
        axis.set_xlabel("Stokes number St = gammadot* / eta0*")
        axis.set_ylabel(lab)
    fig.suptitle("granmix DEM [simulated], 500 bidisperse spheres, mu = 1", fontsize=9)
    fig.tight_layout()
    # outside the axes: the points near jamming sit where a legend inside would go
    fig.legend(handles=handles, fontsize=8, loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False)
    return fig


def fig_paired_differences(
    datasets: list,
    C_eta: ArrayLike = None,
    C_eta_band: tuple | None = None,
    C_eta_reference: float = 247.0,
    ax: Axes | None = None,
) -> Figure:
    """The liquid's shear stress of paired runs, ``tau_lub - tau_dry``, against ``eta0* gammadot*``.

    Above ``nu_c`` the model says the points lie on a line through the origin of slope ``C_eta``
    (eq (36)). Drawn: each pair with its standard error (hollow: flagged), the calibrated slope
    (``C_eta``, with its 95 % interval ``C_eta_band`` shaded) and the paper's 247.
    """
    if ax is None:
        fig, ax = _axes(ax, (5.8, 4.4))
    else:
        fig = ax.figure
    markers = "osD^v"
    xmax = 0.0
    for k, ds in enumerate(datasets):
        t = ds.table
        x = ds.material.eta0_star * t["shear_rate_star"].to_numpy(float)
        ok = ~flagged(t, "tau_star")
        for nu in sorted(t["nu"].unique()):
            sel = np.isclose(t["nu"], nu)
            c = plt.cm.plasma(0.1 + 0.8 * (nu - 0.57) / 0.06)
            for s_ok, face in ((ok & sel, c), (~ok & sel, "none")):
                if s_ok.any():
                    ax.errorbar(
                        x[s_ok],
                        t["delta_tau_star"][s_ok],
                        yerr=t["delta_tau_star_sem"][s_ok],
                        marker=markers[k % len(markers)],
                        ls="none",
                        color=c,
                        mfc=face,
                        capsize=2,
                        label=f"nu = {nu:g}, eta0* = {ds.material.eta0_star:.3g}",
                    )
        xmax = max(xmax, float(x.max()))
    xs = np.linspace(0, 1.1 * xmax, 50)
    if C_eta_band is not None:
        ax.fill_between(xs, C_eta_band[0] * xs, C_eta_band[1] * xs, color="0.8", alpha=0.6, label="95 % interval")
    if C_eta is not None:
        ax.plot(xs, C_eta * xs, "k-", lw=1, label=f"calibrated C_eta = {C_eta:.3g}")
    ax.plot(xs, C_eta_reference * xs, "k--", lw=1, label=f"paper's C_eta = {C_eta_reference:g}")
    ax.axhline(0, color="0.6", lw=0.5)
    ax.set_xlabel("eta0* gammadot*")
    ax.set_ylabel("tau*_lubricated - tau*_dry (same packing)")
    ax.set_title("paired runs, granmix DEM [simulated]: eq (36)", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return fig


def _friction_panels(datasets, ax=None):
    """``(groups, fig, axes, colours)``: the datasets by friction, one panel each, a colour per restitution."""
    groups = {}
    for ds in datasets:
        groups.setdefault(round(ds.material.mu, 3), []).append(ds)
    groups = dict(sorted(groups.items()))
    if ax is None:
        fig, axes = plt.subplots(1, len(groups), figsize=(3.8 * len(groups), 3.8), sharey=True, squeeze=False)
        axes = axes[0]
    else:
        axes = np.atleast_1d(ax)
        fig = axes[0].figure
    es = sorted({round(d.material.e_n, 3) for d in datasets})
    colours = dict(zip(es, plt.cm.viridis(np.linspace(0, 0.9, max(len(es), 2)))))
    return groups, fig, axes, colours


def fig_validation_map(datasets: list, quantity: str = "tau_star", ax: Axes | None = None) -> Figure:
    """Model over data against ``nu``, one panel per friction ``mu_p``, coloured by restitution ``e``.

    ``datasets``: other authors' tables (kind ``tabulated``), each with its own material. The
    model is evaluated with each table's material (``nu_c`` and ``tan_phi_ss`` from ``mu`` where
    Table 1 has no row). ``quantity``: ``tau_star``, ``p_star`` (against ``sigma_g``) or ``T_scaled``.
    A ratio of 1 is a perfect prediction; the grey band is a factor 2.
    """
    groups, fig, axes, colours = _friction_panels(datasets, ax)
    model_of = {"tau_star": "tau_star", "p_star": "sigma_g_star", "T_scaled": "T_scaled"}[quantity]
    for axis, (mu, dss) in zip(axes, groups.items()):
        for ds in sorted(dss, key=lambda d: d.material.e_n):
            t = ds.table
            res = steady_shear_star(ds.material, t["nu"].to_numpy(float), t["shear_rate_star"].to_numpy(float))
            ratio = getattr(res, model_of) / t[quantity].to_numpy(float)
            axis.plot(
                t["nu"],
                ratio,
                "o-",
                ms=3.5,
                lw=0.8,
                color=colours[round(ds.material.e_n, 3)],
                label=f"e = {ds.material.e_n:g}",
            )
        axis.axhspan(0.5, 2.0, color="0.9", zorder=0)
        axis.axhline(1.0, color="k", lw=0.6)
        axis.axvline(dss[0].material.nu_c, color="0.4", ls=":", lw=0.8)
        axis.set_yscale("log")
        axis.set_xlabel("nu")
        axis.set_title(f"mu_p = {mu:g} (nu_c = {dss[0].material.nu_c:.3f}, dotted)", fontsize=9)
    axes[0].set_ylabel(f"model / data, {quantity}" + (" (model: sigma_g)" if quantity == "p_star" else ""))
    axes[0].legend(fontsize=7, loc="lower left", title="restitution", title_fontsize=7)
    fig.suptitle("Chialvo & Sundaresan (2013) tables [tabulated, other authors' DEM], gammadot* = 1e-4", fontsize=9)
    fig.tight_layout()
    return fig


def fig_tabulated_apparent_viscosity(datasets: list, ax: Axes | None = None) -> Figure:
    """Apparent viscosity ``tau*/gammadot*`` against ``nu`` (the paper's Fig 7b), tables and model, per friction."""
    groups, fig, axes, colours = _friction_panels(datasets, ax)
    for axis, (mu, dss) in zip(axes, groups.items()):
        for ds in sorted(dss, key=lambda d: d.material.e_n):
            t = ds.table
            c = colours[round(ds.material.e_n, 3)]
            rate = float(t["shear_rate_star"].iloc[0])
            axis.plot(
                t["nu"], t["tau_star"] / t["shear_rate_star"], "o", ms=3.5, color=c, label=f"e = {ds.material.e_n:g}"
            )
            nu = np.linspace(0.02, 0.99 * ds.material.nu_c + 0.01 * 0.4, 200)
            axis.plot(nu, steady_shear_star(ds.material, nu, rate).tau_star / rate, "-", lw=0.8, color=c)
        axis.set_yscale("log")
        axis.set_xlabel("nu")
        axis.set_title(f"mu_p = {mu:g}", fontsize=9)
    axes[0].set_ylabel("apparent viscosity tau* / gammadot*")
    axes[0].legend(fontsize=7, loc="upper left")
    fig.suptitle(
        "Chialvo & Sundaresan (2013) [tabulated] (symbols) and the model (lines), gammadot* = 1e-4", fontsize=9
    )
    fig.tight_layout()
    return fig


def fig_dem_vs_literature(comparison: pd.DataFrame, ax: Axes | None = None) -> Figure:
    """Our dry DEM against the literature table of the same material: ``tau*`` and ``T`` ratios against ``nu``.

    ``comparison``: :func:`granmix.validation.literature.compare_with_table` rows, with a ``mu``
    column when several frictions are compared (one colour each).
    """
    fig, ax = _axes(ax, (5.6, 4.0))
    groups = comparison.groupby("mu") if "mu" in comparison else [(None, comparison)]
    for k, (mu, g) in enumerate(groups):
        c = f"C{k}"
        tag = "" if mu is None else f", mu = {mu:g}"
        ax.errorbar(
            g["nu"], g["tau_ratio"], yerr=g["tau_ratio_sem"], fmt="s-", ms=4, capsize=2, color=c, label=f"tau*{tag}"
        )
        ax.errorbar(
            g["nu"],
            g["T_ratio"],
            yerr=g["T_ratio_sem"],
            fmt="o--",
            ms=4,
            capsize=2,
            color=c,
            mfc="none",
            label=f"T/(d gammadot)^2{tag}",
        )
    ax.axhline(1.0, color="k", lw=0.6)
    ax.set_xlabel("nu")
    ax.set_ylabel("granmix / Chialvo & Sundaresan (errors: ours only)")
    ax.set_title("e_n = 0.7, gammadot* = 1e-4: granmix DEM [simulated] over the tables [tabulated]", fontsize=8)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


#: Table 1's values and the packings they belong to: mu = 0.5 is our series' packing, mu = 1 is not
_TABLE1 = {
    "nu_J": ((0.5, 0.587, True), (1.0, 0.582, False)),
    "a0": ((0.5, 0.20, True), (1.0, 0.25, False)),
    "tan_phi_ss": ((0.5, 0.386, True), (1.0, 0.393, False)),
}


def fig_friction(series: pd.DataFrame, laws: dict | None = None, ax: Axes | None = None) -> Figure:
    """``nu_J``, ``a0``, ``tan_phi_ss`` against friction: our DEM, the laws, eq (1), the appendix and Table 1.

    ``series``: :func:`granmix.fitting.friction.friction_series` rows; ``laws``: the
    :func:`granmix.fitting.friction.friction_laws` dict (each law drawn with its 1-sigma band
    over the frictions it was fitted to). ``ax``: three axes to draw into. Table 1's points are
    filled where the packing is ours (``mu = 0.5``, Chialvo et al. 2012) and hollow where it is
    not (``mu = 1``: Ness & Sun's bidisperse packing, not like for like).
    """
    from granmix.data.friction_laws import law_band
    from granmix.model import nu_c_from_friction, presets
    from granmix.model.friction import appendix_tan_phi_ss

    if ax is None:
        fig, axes = plt.subplots(1, 3, figsize=(12.0, 3.9))
    else:
        axes = np.atleast_1d(ax)
        fig = axes[0].figure
    mus = np.linspace(0.0, 1.0, 101)
    base = presets.get("chialvo-2012-dry")
    cols = {
        "nu_J": (
            "nu_J",
            series["nu_J"] - series["nu_J_low"],
            series["nu_J_high"] - series["nu_J"],
            "jamming point nu_J",
        ),
        "a0": ("a0", series["a0"] - series["a0_low"], series["a0_high"] - series["a0"], "a0 (eq (19))"),
        "tan_phi_ss": ("tan_phi_ss", series["tan_phi_ss_sem"], series["tan_phi_ss_sem"], "tan phi_ss (eq (18))"),
    }
    for axis, (q, (col, lo, hi, ylabel)) in zip(axes, cols.items()):
        ok = np.isfinite(series[col])
        axis.errorbar(
            series["mu"][ok],
            series[col][ok],
            yerr=[lo[ok], hi[ok]],
            fmt="o",
            color="C0",
            capsize=3,
            label="granmix DEM [simulated]" + (" (95 % HDI)" if q == "a0" else ""),
        )
        fit = (laws or {}).get(q)
        if fit is not None:
            m = np.linspace(*fit["mu_range"], 80)
            v, sd = law_band(fit, m)
            axis.fill_between(m, v - sd, v + sd, color="C0", alpha=0.2, lw=0, label="law, 1-sigma band")
            axis.plot(
                m, v, "-", color="C0", lw=1, label=f"law (eq (1) form), chi2 = {fit['chi2']:.2f} on {fit['dof']} dof"
            )
        if q == "nu_J":
            axis.plot(mus, [nu_c_from_friction(float(m)) for m in mus], "k--", lw=1, label="eq (1)")
        if q == "tan_phi_ss":
            # from mu = 0.01: at mu = 0 eq (1) gives nu_c = 0.640, where Table 2's correlation length diverges
            m_app = mus[1:]
            app = [appendix_tan_phi_ss(base.with_params(mu=float(m), nu_c=float(nu_c_from_friction(m)))) for m in m_app]
            axis.plot(m_app, app, "k:", lw=1, label="appendix formula (nu_c from eq (1); mu > 0)")
        for mu, val, ours in _TABLE1[q]:
            axis.plot(
                [mu],
                [val],
                "s",
                ms=7,
                color="C3",
                mfc="C3" if ours else "none",
                label="Table 1" + (" (same packing)" if ours else " (bidisperse: other packing)"),
            )
        axis.set_xlabel("inter-particle friction mu")
        axis.set_ylabel(ylabel)
        axis.set_xlim(-0.05, 1.05)
        if q == "a0":  # room below the rising points for the legend
            lo, hi = axis.get_ylim()
            axis.set_ylim(lo - 0.6 * (hi - lo), hi)
        # where each panel has no points (the a0 points rise from lower left to upper right)
        axis.legend(fontsize=7, loc={"nu_J": "upper right", "a0": "lower right", "tan_phi_ss": "lower right"}[q])
    fig.suptitle("Against friction: granmix dry DEM [simulated], e_n = 0.7, 1000 spheres (1 +- 5 %)", fontsize=9)
    fig.tight_layout()
    return fig
