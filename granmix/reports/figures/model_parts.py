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
from matplotlib.lines import Line2D

from granmix.data.dataset import flagged
from granmix.model import steady_shear_star

from ._common import MARKERS, PALETTE, _axes

__all__ = ["fig_eq40_lines", "fig_temperature", "fig_stress_parts", "fig_eta0_effect"]


def fig_eq40_lines(lines: pd.DataFrame | None, datasets: dict[str, Dataset], ax: Axes | None = None) -> Figure:
    """The eq (40) straight lines per nu, over the data with their standard errors -- paper Fig 6."""
    fig, ax = _axes(ax, (7.2, 4.6))
    if lines is None or len(lines) == 0:
        ax.text(
            0.5,
            0.5,
            r"no $\nu > \nu_c$ with two or more rates below $10^{-2}$:" "\nthe eq (40) method cannot run on these data",
            ha="center",
            va="center",
            transform=ax.transAxes,
        )
        return fig
    top_rate = max(float(ln.get("shear_rate_star_max", 1e-2)) for _, ln in lines.iterrows())
    power = int(np.floor(np.log10(top_rate)))  # the rate in units of 10^power: tick labels apart
    scale = 10.0**-power
    one_dataset = lines["dataset"].nunique() == 1  # then named once, in the title, not on every line
    for k, (_, ln) in enumerate(lines.iterrows()):
        ds = datasets[ln["dataset"]]
        df = ds.with_dimensionless()
        top = ln.get("shear_rate_star_max", 1e-2)
        g = df[np.isclose(df["nu"], ln["nu"]) & (df["shear_rate_star"] <= top * (1 + 1e-9))]
        stated = "tau_star" in (ds.metadata.get("uncertainty") or {})
        err = ds.uncertainty("tau_star")[g.index.to_numpy()] if stated else None
        pts = ax.errorbar(
            scale * g["shear_rate_star"],
            g["tau_star"],
            yerr=err,
            fmt="o",
            ms=4,
            capsize=2,
            color=PALETTE[k % len(PALETTE)],
        ).lines[0]
        x = np.linspace(0, g["shear_rate_star"].max() * 1.1, 20)
        if np.isfinite(ln.get("C_eta", np.nan)):
            what = rf"$C_\eta$ = {ln['C_eta']:.3g}"
        else:  # a dry line: its intercept gives a0 (eq (17)); its slope is the collisional part, often ~0
            slope = rf"slope {ln['slope']:.2g} $\pm$ {ln['slope_err']:.2g}" if "slope_err" in ln else ""
            what = rf"$a_0$ = {ln['a0']:.3g}" + (f", {slope}" if slope else "")
        ax.plot(
            scale * x,
            ln["intercept"] + ln["slope"] * x,
            "--",
            lw=1,
            color=pts.get_color(),
            label=("" if one_dataset else f"{ln['dataset']}, ") + rf"$\nu$ = {ln['nu']:g}: {what}",
        )
    ax.set(
        xlabel=r"$\dot\gamma^*$" + (rf" ($10^{{{power}}}$)" if power else ""),
        ylabel=r"$\tau^*$",
        title=r"eq (40) lines, $\nu > \nu_c$ (paper Fig 6)" + (f": {lines['dataset'].iloc[0]}" if one_dataset else ""),
    )
    ax.title.set_fontsize(10)
    ax.legend(
        fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False
    )  # beside: the lines fill the axes
    fig.tight_layout()
    return fig


def fig_temperature(dem: object = None, mats: dict | None = None, ax: Axes | None = None) -> Figure:
    r"""``T/(d gammadot)^2`` against ``nu``: the paper's Fig 9, and the model against the DEM's temperature.

    First panel: the model for the saturated-soil preset (Fig 9). Then one panel of the dry DEM
    datasets (colour: the rate; marker: the dataset), and one per saturated variant (colour: the
    liquid's ``eta0*``; marker: the rate). Symbols: the measured temperature with its standard error
    (flagged, non-stationary points left out); lines: the model at the calibrated values, in the
    colour of its symbols (dashed for a second marker's series). Below ``nu_c`` the model's
    saturated temperature depends on ``St = gammadot*/eta0*``: lines of one ``St`` coincide.

    Parameters
    ----------
    dem
        Datasets with a ``T_scaled`` column.
    mats
        The calibrated material of each dataset id (default: each dataset's own).
    ax
        ``2 + number of saturated variants`` axes, or none.
    """
    from granmix.model import presets

    panels: dict[str, list] = {"dry": []}
    for ds in dem or []:
        if "T_scaled" not in ds.table:
            continue
        m = (mats or {}).get(ds.id, ds.material)
        key = "dry" if m.eta0 == 0 else (ds.metadata.get("suspension_reference") or {}).get("variant", "saturated")
        panels.setdefault(key, []).append((ds, m))
    if not panels["dry"] and len(panels) > 1:
        del panels["dry"]
    n = len(panels) + 1
    if ax is None:
        rows = (n + 1) // 2
        fig, grid = plt.subplots(rows, 2, figsize=(11, 4.3 * rows), squeeze=False)
        axes = list(grid.ravel())
        for extra in axes[n:]:
            extra.remove()
        axes = axes[:n]
    else:
        fig, axes = _axes(ax, None, n=n)
    soil = presets.get("saturated-soil")
    nu = np.linspace(0.3, 0.66, 300)
    a = axes[0]
    for k, (r, ls) in enumerate(((1e-7, "-"), (1e-6, "-."), (1e-5, "--"))):
        a.plot(
            nu,
            steady_shear_star(soil, nu, r).T_scaled,
            ls,
            color=PALETTE[k],
            label=rf"saturated, $\dot\gamma^*$ = {r:g}",
        )
    a.plot(nu, steady_shear_star(soil.with_params(eta0=0.0), nu, 1e-5).T_scaled, ":", color="k", label="dry (any rate)")
    a.set_title("saturated-soil preset, the model (Fig 9 analogue)", fontsize=9)
    a.legend(fontsize=7)
    for a, (key, members) in zip(axes[1:], panels.items()):
        wet = key != "dry"
        rates_of = {
            ds.id: sorted(ds.table[~flagged(ds.table, "T_star")]["shear_rate_star"].unique()) for ds, _ in members
        }
        ckeys = sorted({(m.eta0_star if wet else float(r)) for ds, m in members for r in rates_of[ds.id]})
        colour_of = {k: PALETTE[i % len(PALETTE)] for i, k in enumerate(ckeys)}  # in order of the value
        marker_of: dict = {}
        for ds, m in members:
            t = ds.table[~flagged(ds.table, "T_star")]  # non-stationary temperatures are not steady-state data
            for r in sorted(t["shear_rate_star"].unique()):
                ck, mk = (m.eta0_star, float(r)) if wet else (float(r), ds.id)
                c = colour_of[ck]
                mark = marker_of.setdefault(mk, MARKERS[len(marker_of) % len(MARKERS)])
                g = t[t["shear_rate_star"] == r]
                a.errorbar(g["nu"], g["T_scaled"], yerr=g["T_scaled_sem"], fmt=mark, ms=4, color=c, capsize=2)
                ls = "-" if mark == MARKERS[0] else "--"
                a.plot(nu, steady_shear_star(m, nu, r).T_scaled, ls, color=c, lw=0.9)
        name = r"$\eta_0^*$" if wet else r"$\dot\gamma^*$"
        handles = [Line2D([], [], color=c, marker="o", lw=0.9, label=f"{name} = {k:g}") for k, c in colour_of.items()]
        other = (lambda k: rf"$\dot\gamma^*$ = {k:g}") if wet else (lambda k: str(k))
        handles += [
            Line2D([], [], color="0.35", marker=mk, ls="-" if mk == MARKERS[0] else "--", lw=0.9, label=other(k))
            for k, mk in marker_of.items()
        ]
        a.legend(handles=handles, fontsize=6.5, loc="best")
        a.set_title(f"DEM [simulated], {'saturated, ' + key if wet else 'dry'}: symbols; the model: lines", fontsize=9)
    for a in axes:
        a.set(yscale="log", xlabel=r"$\nu$", ylabel=r"$T/(d\dot\gamma)^2$")
    if not any(panels.values()):
        axes[1].text(
            0.5, 0.5, "no dataset with a measured granular temperature", ha="center", transform=axes[1].transAxes
        )
    fig.tight_layout()
    return fig


def fig_stress_parts(material: Material, rate: ArrayLike = 1e-6, ax: Axes | None = None) -> Figure:
    """tau* vs nu, dry and saturated, at several rates (Fig 10a); granular and liquid parts (Fig 10b)."""
    fig, (ax, bx) = _axes(ax, (11, 4.6), n=2)
    nu = np.linspace(0.3, 0.66, 300)
    dry = material.with_params(eta0=0.0)
    for r, ls in ((1e-7, "-"), (1e-6, "-."), (1e-5, "--")):
        (line,) = ax.plot(
            nu, steady_shear_star(material, nu, r).tau_star, ls, label=rf"saturated, $\dot\gamma^*$ = {r:g}"
        )
        ax.plot(
            nu,
            steady_shear_star(dry, nu, r).tau_star,
            ":",
            color=line.get_color(),
            label=rf"dry, $\dot\gamma^*$ = {r:g}",
        )
    ax.set(yscale="log", xlabel=r"$\nu$", ylabel=r"$\tau^*$", title=f"{material.name} (Fig 10a analogue)")
    ax.legend(fontsize=6)
    r = steady_shear_star(material, nu, rate)
    d = steady_shear_star(dry, nu, rate)
    bx.plot(nu, r.tau_star, "-", label=r"$\tau^*$ (saturated)")
    bx.plot(nu, (r.tau_qs + r.tau_col) / material.stress_scale, "-.", label=r"$\tau_g^*$ (granular)")
    bx.plot(nu, r.tau_l_star, "--", label=r"$\tau_l^*$ (liquid)")
    bx.plot(nu, d.tau_star, ":", color="k", label=r"$\tau^*$ (dry)")
    bx.set(yscale="log", xlabel=r"$\nu$", ylabel=r"$\tau^*$", title=rf"$\dot\gamma^*$ = {rate:g} (Fig 10b analogue)")
    bx.legend(fontsize=7)
    return fig


def fig_eta0_effect(material: Material, nu: ArrayLike = 0.58, rate: ArrayLike = 1e-6, ax: Axes | None = None) -> Figure:
    """Effect of eta0 on tau* vs gammadot* at nu (Fig 11a) and on tau* vs nu at one rate (Fig 11b)."""
    fig, (ax, bx) = _axes(ax, (11, 4.6), n=2)
    rs = np.logspace(-9, -1, 200)
    nus = np.linspace(0.3, 0.66, 300)
    for k, f in enumerate((0.1, 1.0, 10.0)):
        m = material.with_params(eta0=material.eta0 * f)
        colour, ls, label = PALETTE[k], ("-", "-.", "--")[k], rf"$\eta_0$ = {m.eta0:.3g} Pa s"
        ax.plot(rs, steady_shear_star(m, nu, rs).tau_star, ls=ls, color=colour, label=label)
        bx.plot(nus, steady_shear_star(m, nus, rate).tau_star, ls=ls, color=colour, label=label)
    dry = material.with_params(eta0=0.0)
    ax.plot(rs, steady_shear_star(dry, nu, rs).tau_star, ":", color="k", label="dry")
    bx.plot(nus, steady_shear_star(dry, nus, rate).tau_star, ":", color="k", label="dry")
    ax.set(
        xscale="log",
        yscale="log",
        xlabel=r"$\dot\gamma^*$",
        ylabel=r"$\tau^*$",
        title=rf"{material.name}, $\nu$ = {nu} (Fig 11a)",
    )
    bx.set(yscale="log", xlabel=r"$\nu$", ylabel=r"$\tau^*$", title=rf"$\dot\gamma^*$ = {rate:g} (Fig 11b)")
    ax.legend(fontsize=7)
    bx.legend(fontsize=7)
    return fig
