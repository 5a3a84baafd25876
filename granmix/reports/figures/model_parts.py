"""The model's parts: stress decomposition, the effect of eta0, granular temperature, the eq (40) lines."""

from __future__ import annotations

from typing import TYPE_CHECKING

from numpy.typing import ArrayLike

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

from ._common import _axes

__all__ = ["fig_eq40_lines", "fig_temperature", "fig_stress_parts", "fig_eta0_effect"]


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
            if np.isfinite(ln.get("C_eta", np.nan))
            else f"{ln['dataset']}, nu = {ln['nu']:g}: a0 = {ln['a0']:.3g}",
        )
    ax.set(xlabel=r"$\dot\gamma^*$", ylabel=r"$\tau^*$", title="eq (40) lines, nu > nu_c")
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
    ax.set(yscale="log", xlabel=r"$\nu$", ylabel=r"$T/(d\dot\gamma)^2$", title="saturated soil preset (Fig 9 analogue)")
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
        xlabel=r"$\nu$",
        ylabel=r"$T/(d\dot\gamma)^2$",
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
    ax.set(yscale="log", xlabel=r"$\nu$", ylabel=r"$\tau^*$", title=f"{material.name} (Fig 10a analogue)")
    ax.legend(fontsize=6)
    r = steady_shear_star(material, nu, rate)
    d = steady_shear_star(dry, nu, rate)
    bx.plot(nu, r.tau_star, "-", label="tau* (saturated)")
    bx.plot(nu, (r.tau_qs + r.tau_col) / material.stress_scale, "-.", label="tau_g* (granular)")
    bx.plot(nu, r.tau_l_star, "--", label="tau_l* (liquid)")
    bx.plot(nu, d.tau_star, ":", color="k", label="tau* (dry)")
    bx.set(yscale="log", xlabel=r"$\nu$", ylabel=r"$\tau^*$", title=rf"$\dot\gamma^*$ = {rate:g} (Fig 10b analogue)")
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
    ax.set(
        xscale="log",
        yscale="log",
        xlabel=r"$\dot\gamma^*$",
        ylabel=r"$\tau^*$",
        title=f"{material.name}, nu = {nu} (Fig 11a)",
    )
    bx.set(yscale="log", xlabel=r"$\nu$", ylabel=r"$\tau^*$", title=rf"$\dot\gamma^*$ = {rate:g} (Fig 11b)")
    ax.legend(fontsize=7)
    bx.legend(fontsize=7)
    return fig
