"""Flow curves and their scores: tau* against gammadot*, apparent viscosity, the validation map, other tables."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # annotations only
    import pandas as pd
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from granmix.data.dataset import Dataset
    from granmix.model.material import Material
import matplotlib.pyplot as plt
import numpy as np

from granmix.data.dataset import flagged
from granmix.model import steady_shear_star
from granmix.validation.regimes import HIGH_RATE

from ._common import (
    PALETTE,
    QUANTITY_LABEL,
    _axes,
    _friction_panels,
    _label,
    _ratio_axis,
    band_description,
    predictive_band,
)

__all__ = [
    "fig_flow_curves",
    "fig_apparent_viscosity",
    "fig_validation_map",
    "fig_tabulated_apparent_viscosity",
    "fig_dem_vs_literature",
]


def fig_flow_curves(
    ds: Dataset,
    material: Material,
    ppc: pd.DataFrame | None = None,
    draws: list | None = None,
    ax: Axes | None = None,
    values: str = "posterior median",
) -> Figure:
    """tau* vs gammadot* at each nu: data (symbols) and model (lines) -- paper Figs 1, 7a, 8a.

    With ``draws`` (posterior draws, see :func:`predictive_band`), each line gets its 95 % band,
    which the figure's note describes (:func:`band_description`). ``values`` names what
    ``material``'s calibrated parameters are, for the figure's key. A new figure of more than six
    concentrations on both sides of ``nu_c`` gets two panels, one per side.
    """
    df = ds.with_dimensionless()
    u = ds.uncertainty("tau_star")
    if df["shear_rate_star"].nunique() == 1:  # one rate: a flow curve has one point per nu; draw it against nu
        return _single_rate_curve(ds, df, u, material, ax, values)
    nus = sorted(df["nu"].unique())
    bad = flagged(df, "tau_star")
    below = [nu for nu in nus if nu < material.nu_c]
    above = [nu for nu in nus if nu >= material.nu_c]
    # more than six concentrations in one panel give colours a reader cannot tell apart: the flowing
    # branch (below nu_c) and the quasi-static one (above) get a panel each, with their own key
    split = ax is None and len(nus) > 6 and bool(below) and bool(above)
    groups: list[tuple[Axes, list, str | None]]
    if split:
        fig, axes = _axes(None, (11.0, 4.6), n=2, sharey=True)
        groups = [(axes[0], below, rf"below $\nu_c$ = {material.nu_c:.3f}"), (axes[1], above, r"at and above $\nu_c$")]
    else:
        fig, ax1 = _axes(ax, (6.4, 4.8))
        groups = [(ax1, nus, None)]
    rs = np.logspace(np.log10(df["shear_rate_star"].min()) - 0.5, np.log10(df["shear_rate_star"].max()) + 0.3, 120)
    for axis, group, subtitle in groups:
        _flow_curve_panel(axis, ds, df, u, bad, material, group, rs, ppc, draws)
        axis.set_title(subtitle or _label(ds), fontsize=10 if subtitle else None)
        # the key outside the data: below the panel, in as many columns as it needs
        axis.legend(fontsize=7, ncol=min(len(group), 5), loc="upper center", bbox_to_anchor=(0.5, -0.19), frameon=False)
    if split:
        groups[1][0].set_ylabel("")
        fig.suptitle(_label(ds), fontsize=11)
    fig.subplots_adjust(bottom=0.29 if split else 0.33, wspace=0.08)
    fig.text(
        0.01,
        0.01,
        "symbols: data with stated uncertainty"
        + ("; hollow: flagged non-stationary, not used in the fit" if bad.any() else "")
        + f"; lines: the model at the calibrated values ({values})"
        + (f"; bands: {band_description(draws)}" if draws else "")
        + r"; dotted: $\dot\gamma^* = 10^{-2}$, above which a point is "
        "scored in the soft/high-rate regime",
        fontsize=8,
        wrap=True,
    )
    return fig


def _flow_curve_panel(
    ax: Axes,
    ds: Dataset,
    df: pd.DataFrame,
    u: np.ndarray,
    bad: np.ndarray,
    material: Material,
    nus: list,
    rs: np.ndarray,
    ppc: pd.DataFrame | None,
    draws: list | None,
) -> None:
    """One panel of :func:`fig_flow_curves`: the concentrations ``nus``, viridis spread over them."""
    cmap = plt.get_cmap("viridis")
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
            label=rf"$\nu$ = {nu:g}",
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
    ax.axvline(HIGH_RATE, color="0.5", ls=":", lw=1)
    ax.set(xscale="log", yscale="log", xlabel=r"$\dot\gamma^*$", ylabel=r"$\tau^*$")


def _single_rate_curve(
    ds: Dataset, df: pd.DataFrame, u: np.ndarray, material: Material, ax: Axes | None, values: str = "posterior median"
) -> Figure:
    """``tau*`` against ``nu`` at a dataset's one rate: data with errors (hollow: flagged) and the model."""
    rate = float(df["shear_rate_star"].iloc[0])
    fig, ax = _axes(ax, (6.4, 4.8))
    bad = flagged(df, "tau_star")
    ok = df[~bad]
    ax.errorbar(ok["nu"], ok["tau_star"], yerr=u[ok.index.to_numpy()], fmt="o", ms=4, color="#0072B2", label="DEM")
    if bad.any():
        gf = df[bad]
        ax.errorbar(
            gf["nu"],
            gf["tau_star"],
            yerr=u[gf.index.to_numpy()],
            fmt="o",
            ms=5,
            color="#0072B2",
            mfc="none",
            label="DEM, flagged (left out)",
        )
    grid = np.linspace(max(0.3, df["nu"].min() - 0.03), min(0.7, df["nu"].max() + 0.02), 200)
    ax.plot(
        grid,
        steady_shear_star(material, grid, np.full(grid.size, rate)).tau_star,
        "-",
        color="black",
        lw=1.2,
        label=f"model ({values})",
    )
    ax.axvline(material.nu_c, color="0.5", ls=":", lw=1)
    ax.set(
        yscale="log",
        xlabel=r"$\nu$",
        ylabel=r"$\tau^*$",
        title=f"{_label(ds)}, one rate: " + rf"$\dot\gamma^*$ = {rate:g}",
    )
    ax.legend(fontsize=8)
    fig.subplots_adjust(bottom=0.16)
    fig.text(0.01, 0.01, r"dotted: the model's $\nu_c$; a dataset with one rate is drawn against $\nu$", fontsize=8)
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
            label=rf"$\dot\gamma^*$ = {r:g}",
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
    ax.set(yscale="log", xlabel=r"$\nu$", ylabel=r"$\tau^*/\dot\gamma^*$", title=_label(ds))
    ax.legend(fontsize=7)
    if bad.any():
        fig.text(0.01, 0.01, "hollow: flagged non-stationary, not used in the fit", fontsize=8)
    return fig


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
                label=rf"$e_n$ = {ds.material.e_n:g}",
            )
        axis.axhspan(0.5, 2.0, color="0.9", zorder=0)
        axis.axhline(1.0, color="k", lw=0.6)
        axis.axvline(dss[0].material.nu_c, color="0.4", ls=":", lw=0.8)
        axis.set_yscale("log")
        _ratio_axis(axis)
        axis.set_xlabel(r"$\nu$")
        axis.set_title(rf"$\mu_p$ = {mu:g} ($\nu_c$ = {dss[0].material.nu_c:.3f}, dotted)", fontsize=9)
    axes[0].set_ylabel(
        f"model / data, {QUANTITY_LABEL[quantity]}" + (r" (model: $\sigma_g^*$)" if quantity == "p_star" else "")
    )
    axes[0].legend(fontsize=7, loc="lower left", title="restitution", title_fontsize=7)
    fig.suptitle(
        r"Chialvo & Sundaresan (2013) tables [tabulated, other authors' DEM], $\dot\gamma^*$ = $10^{-4}$",
        fontsize=9,
    )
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
                t["nu"],
                t["tau_star"] / t["shear_rate_star"],
                "o",
                ms=3.5,
                color=c,
                label=rf"$e_n$ = {ds.material.e_n:g}",
            )
            nu = np.linspace(0.02, 0.99 * ds.material.nu_c + 0.01 * 0.4, 200)
            axis.plot(nu, steady_shear_star(ds.material, nu, rate).tau_star / rate, "-", lw=0.8, color=c)
        axis.set_yscale("log")
        axis.set_xlabel(r"$\nu$")
        axis.set_title(rf"$\mu_p$ = {mu:g}", fontsize=9)
    axes[0].set_ylabel(r"apparent viscosity $\tau^*/\dot\gamma^*$")
    axes[0].legend(fontsize=7, loc="upper left")
    fig.suptitle(
        r"Chialvo & Sundaresan (2013) [tabulated] (symbols) and the model (lines), $\dot\gamma^*$ = $10^{-4}$",
        fontsize=9,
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
        c = PALETTE[k % len(PALETTE)]
        tag = "" if mu is None else rf", $\mu_p$ = {mu:g}"
        ax.errorbar(
            g["nu"],
            g["tau_ratio"],
            yerr=g["tau_ratio_sem"],
            fmt="s-",
            ms=4,
            capsize=2,
            color=c,
            label=rf"$\tau^*${tag}",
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
            label=rf"$T/(d\dot\gamma)^2${tag}",
        )
    ax.axhline(1.0, color="k", lw=0.6)
    ax.set_xlabel(r"$\nu$")
    ax.set_ylabel("granmix / Chialvo & Sundaresan (errors: ours only)")
    ax.set_title(
        r"$e_n$ = 0.7, $\dot\gamma^*$ = $10^{-4}$: granmix DEM [simulated] over the tables [tabulated]", fontsize=8
    )
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
