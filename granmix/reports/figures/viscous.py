"""The liquid: relative viscosity, Boyer's law, the Stokes map, the saturated reference, the paired runs."""

from __future__ import annotations

import textwrap
from typing import TYPE_CHECKING

from numpy.typing import ArrayLike

if TYPE_CHECKING:  # annotations only
    import pandas as pd
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from granmix.model.material import Material
import matplotlib.pyplot as plt
import numpy as np

from granmix.data.dataset import flagged
from granmix.model import steady_shear_star
from granmix.model.kinetic_theory import f_eta, viscosity_function

from ._common import _axes, band_description, predictive_band

__all__ = [
    "fig_newtonian_viscosity",
    "fig_viscosity_functions",
    "fig_stokes",
    "fig_suspension_acceptance",
    "fig_paired_differences",
    "fig_viscous_map",
]


def fig_newtonian_viscosity(
    boyer_pts: pd.DataFrame, material: Material, C_eta_source: str = "", ax: Axes | None = None
) -> Figure:
    """Relative viscosity vs nu: Boyer et al. (2011) law and the model's St -> 0 limit F_eta(nu) (eq (30)).

    ``C_eta_source`` says where ``material.C_eta`` came from (a calibrated parameter and its
    dataset, or a preset), for the legend.
    """
    from ._common import PALETTE

    fig, ax = _axes(ax, (6.4, 4.8))
    ax.errorbar(
        boyer_pts["nu"],
        boyer_pts["law"],
        yerr=boyer_pts["law_err"],
        fmt="s",
        ms=4,
        color=PALETTE[0],
        label=r"Boyer et al. 2011 law [published-law], $\phi_m$ = 0.585",
    )
    nu = np.linspace(0.3, material.nu_c - 1e-3, 200)
    ax.plot(
        nu,
        viscosity_function(nu, material.nu_c, material.C_eta),
        "-",
        color=PALETTE[1],
        label=rf"model $F_\eta$, $C_\eta$ = {material.C_eta:.4g}" + (f" ({C_eta_source})" if C_eta_source else ""),
    )
    if abs(material.C_eta - 247.0) > 1e-9:
        ax.plot(
            nu,
            viscosity_function(nu, material.nu_c, 247.0),
            "--",
            color=PALETTE[2],
            label=r"model $F_\eta$, Table 1's $C_\eta$ = 247",
        )
    ax.plot(nu, f_eta(nu, material.nu_c), ":", color="0.4", label=r"$f_\eta$ (eq (35), $C_\eta \to \infty$)")
    ax.set(
        yscale="log",
        xlabel=r"$\nu$",
        ylabel=r"$(\tau/\dot\gamma)/\eta_0$ as St $\to$ 0",
        title="Newtonian regime: relative viscosity",
    )
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), frameon=False)  # below: not over the data
    fig.tight_layout()
    return fig


def fig_viscosity_functions(material: Material, ax: Axes | None = None) -> Figure:
    """F_eta/C_eta and f_eta/C_eta vs nu -- paper Fig 5."""
    fig, ax = _axes(ax, (6.4, 4.8))
    nu = np.linspace(0.0, 0.7, 400)
    ax.plot(
        nu,
        viscosity_function(nu, material.nu_c, material.C_eta) / material.C_eta,
        "-",
        label=r"$F_\eta / C_\eta$ (eq (30))",
    )
    with np.errstate(invalid="ignore"):
        fe = f_eta(nu, material.nu_c) / material.C_eta
    ax.plot(nu[np.isfinite(fe)], fe[np.isfinite(fe)], "--", label=r"$f_\eta / C_\eta$ (eq (35))")
    ax.set(
        yscale="log",
        xlabel=r"$\nu$",
        ylabel=r"$F_\eta(\nu)/C_\eta$",
        ylim=(1e-3, 10),
        title=rf"Fig 5 analogue ($C_\eta$ = {material.C_eta:.4g}, $\nu_c$ = {material.nu_c:g})",
    )
    ax.legend()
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
        ax.plot(
            St, r.relative_viscosity, "-", color=cmap(0.85 * i / 3), lw=1, label=rf"{material.name} model, $\nu$ = {nu}"
        )
    if dem is not None and dem_material is not None and dem_material.eta0 > 0:
        e = dem_material.eta0_star
        t = dem.table
        dn = sorted(t["nu"].unique())
        from ._common import OKABE_ITO

        # Okabe & Ito's warm and pink colours, then black (colour-blind safe, apart from the viridis model
        # lines, which stop short of viridis's pale yellow end)
        warm = [OKABE_ITO[i] for i in (1, 6, 7, 0)]
        widths = []  # each band's largest hi/lo - 1: a band narrower than the line is said to be, not keyed as seen
        for j, nu in enumerate(dn):
            c = warm[j] if len(dn) <= len(warm) else plt.get_cmap("plasma")(0.85 * j / max(1, len(dn) - 1))
            g = t[t["nu"] == nu]
            ax.plot(
                g["shear_rate_star"] / e,
                g["tau_star"] / (g["shear_rate_star"] * e),
                "s",
                color=c,
                ms=4,
                label=rf"{dem.id} [{dem.kind}], $\nu$ = {nu:g}",
            )
            rs = np.logspace(-2, 3, 100) * e
            ax.plot(rs / e, steady_shear_star(dem_material, nu, rs).tau_star / (rs * e), "--", color=c, lw=0.8)
            if draws:
                lo, hi = predictive_band(draws, nu, rs)
                ax.fill_between(rs / e, lo / (rs * e), hi / (rs * e), color=c, alpha=0.12, lw=0)
                widths.append(float(np.max(hi / lo)) - 1.0)
    ax.set(
        xscale="log",
        yscale="log",
        xlabel=r"St $= \rho_p \dot\gamma d^2/\eta_0$",
        ylabel=r"$(\tau/\dot\gamma)/\eta_0$",
        title="relative viscosity vs Stokes number (Fig 4 analogue)",
    )
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles, _ = ax.get_legend_handles_labels()
    if dem is not None:
        handles += [Line2D([], [], color="0.3", ls="--", lw=0.8, label="the DEM material's calibrated model")]
        if draws:
            handles.append(Patch(color="0.3", alpha=0.15, label=_stokes_band_label(draws, max(widths, default=0.0))))
    # beside the axes: inside, it covered the curves
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    return fig


def _stokes_band_label(draws: list, width: float) -> str:
    """The key of the Stokes figure's band: what it holds, and its width where it is too narrow to see.

    What the band holds is :func:`band_description`'s, wrapped to fit the key beside the axes. A
    width under 0.1 % is said to be that, not rounded to 0.
    """
    label = band_description(draws)
    if width < 0.05:  # on a log axis spanning decades, under 5 % is inside the line's width
        label += f": {_percent_width(width)} wide, too narrow to see"
    return "\n".join(textwrap.wrap(label, 34))


def _percent_width(width: float) -> str:
    """A relative width as a percentage with two significant digits, or ``under 0.1 %``."""
    if width < 1e-3:
        return "under 0.1 %"
    return f"{100 * width:.2g} %"


_VARIANT_STYLE = {"ns2015": dict(marker="s", mfc=None, ls="-"), "ns2015-drag": dict(marker="o", mfc="none", ls="--")}


def _flagged_key(marker: str = "o"):
    """The key of a flagged (not steady) point: open, grey edge, on every figure that draws one."""
    from matplotlib.lines import Line2D

    return Line2D(
        [],
        [],
        color="0.5",
        marker=marker,
        mfc="none",
        mec="0.5",
        ls="none",
        label="grey edge, open: flagged (not steady)",
    )


def fig_suspension_acceptance(frames: dict, nu_J: float | None = None, ax: Axes | None = None) -> Figure:
    """Relative viscosity and agitation against St for each liquid variant (saturated-reference acceptance).

    ``frames`` maps a variant name to its :func:`granmix.analysis.suspension.suspension_frame`.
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
    from ._common import OKABE_ITO

    nus = sorted({round(float(v), 3) for f in frames.values() for v in f["nu"]})
    # Okabe & Ito's colour-blind-safe colours (yellow left out: too pale on white) while they suffice
    safe = [OKABE_ITO[i] for i in (0, 1, 2, 3, 5, 6, 7)]
    palette = safe[: len(nus)] if len(nus) <= len(safe) else list(plt.cm.viridis(np.linspace(0, 0.9, len(nus))))
    colours = dict(zip(nus, palette))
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

    handles = [Line2D([], [], color=colours[nu], lw=2, label=rf"$\nu$ = {nu:g}") for nu in nus]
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
    if any((~f["steady"].astype(bool)).any() for f in frames.values() if "steady" in f):
        handles.append(_flagged_key("s"))
    if nu_J is not None:
        handles.append(Line2D([], [], color="k", ls=":", label=rf"Boyer 2011 at $\nu_J - \nu$ ($\nu_J$ = {nu_J:.3f})"))
    for axis, lab in (
        (a1, r"relative viscosity $\eta_r = \tau^*/(\eta_0^*\dot\gamma^*)$"),
        (a2, r"$T/(d\dot\gamma)^2$"),
    ):
        axis.set_xscale("log")
        axis.set_yscale("log")
        axis.set_xlabel(r"Stokes number St $= \dot\gamma^*/\eta_0^*$")
        axis.set_ylabel(lab)
    fig.suptitle(r"granmix DEM [simulated], 500 bidisperse spheres, $\mu_p$ = 1", fontsize=9)
    fig.tight_layout()
    # outside the axes: the points near jamming sit where a legend inside would go
    fig.legend(handles=handles, fontsize=8, loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False)
    return fig


def fig_paired_differences(
    datasets: list,
    C_eta: ArrayLike = None,
    C_eta_band: tuple | None = None,
    ax: Axes | None = None,
    group_slopes: list | None = None,
) -> Figure:
    r"""The liquid's shear stress of paired runs, ``tau_lub - tau_dry``, against ``eta0* gammadot*`` (eq (36)).

    Above ``nu_c`` eq (36) puts the pairs of one liquid on a line through the origin of slope
    ``C_eta``. Drawn: each pair with its standard error, the calibrated slope of each liquid with
    its 95 % HDI shaded. One meaning per encoding: the colour is the liquid (``eta0*``), the marker
    is ``nu``, a hollow marker is a flagged pair, left out of the fit.

    Parameters
    ----------
    datasets
        Paired-run datasets (a ``delta_tau_star`` column).
    C_eta, C_eta_band
        One calibrated slope for every dataset, and its 95 % interval ``(low, high)``; used when
        ``group_slopes`` is not given.
    group_slopes
        ``[(label, median, (low, high), dataset_id), ...]``: one calibrated slope per liquid, drawn in
        that dataset's colour. Only these datasets are drawn: the other pairs of the same liquids
        (the ``C_eta`` campaign's) are in the ladder figure, the paper's eq (40) and Table 1's value
        in the estimators figure (a secant and eq (40) are not one estimator).
    """
    from matplotlib.lines import Line2D

    from ._common import MARKERS, PALETTE

    fig, ax = _axes(ax, (6.4, 4.2))
    slopes = {g[3]: g[:3] for g in group_slopes or [] if len(g) > 3}
    if slopes:
        datasets = [ds for ds in datasets if ds.id in slopes]
    elif C_eta is not None:
        slopes = {ds.id: ("C_eta", C_eta, C_eta_band) for ds in datasets}
    scale = 1e6  # x in units of 1e-6: no offset text over the axis
    all_nu = sorted({round(float(v), 4) for ds in datasets for v in ds.table["nu"].unique()})
    marker = {nu: MARKERS[k % len(MARKERS)] for k, nu in enumerate(all_nu)}
    liquid_handles, xmax = [], 0.0
    for k, ds in enumerate(sorted(datasets, key=lambda d: d.material.eta0_star)):
        colour = PALETTE[k % len(PALETTE)]
        t = ds.table
        x = ds.material.eta0_star * t["shear_rate_star"].to_numpy(float)
        ok = ~flagged(t, "tau_star")
        for nu in all_nu:
            sel = np.isclose(t["nu"].to_numpy(float), nu)
            for s_ok, face in ((ok & sel, colour), (~ok & sel, "none")):
                if s_ok.any():
                    ax.errorbar(
                        scale * x[s_ok],
                        t["delta_tau_star"][s_ok],
                        yerr=t["delta_tau_star_sem"][s_ok],
                        marker=marker[nu],
                        ms=5,
                        ls="none",
                        color=colour,
                        mfc=face,
                        capsize=2,
                    )
        xmax = max(xmax, float(x.max()))
        xs = np.linspace(0, 1.05 * float(x.max()), 50)
        label = rf"$\eta_0^*$ = {ds.material.eta0_star:.3g}"
        if ds.id in slopes:
            name, med, band = slopes[ds.id]
            if band is not None and band[0] is not None:
                ax.fill_between(scale * xs, band[0] * xs, band[1] * xs, color=colour, alpha=0.15, lw=0)
                label += rf": $C_\eta$ = {med:.4g} [{band[0]:.4g}, {band[1]:.4g}]"
            else:
                label += rf": $C_\eta$ = {med:.4g}"
            ax.plot(scale * xs, med * xs, "-", color=colour, lw=1)
        liquid_handles.append(Line2D([], [], color=colour, marker="o", lw=1, label=label))
    nu_handles = [Line2D([], [], marker=marker[nu], ls="none", color="0.35", label=rf"$\nu$ = {nu:g}") for nu in all_nu]
    nu_handles.append(
        Line2D([], [], marker="o", ls="none", color="0.35", mfc="none", label="hollow: flagged, left out")
    )
    ax.axhline(0, color="0.6", lw=0.5)
    ax.set_xlim(left=0)
    ax.set_xlabel(r"$\eta_0^* \dot\gamma^*$ ($10^{-6}$)")
    ax.set_ylabel(r"$\tau^*_{\mathrm{lub}} - \tau^*_{\mathrm{dry}}$ (same packing)")
    ax.set_title("paired runs, granmix DEM [simulated]: slope per liquid, eq (36), 95 % HDI shaded", fontsize=9)
    fig.tight_layout()
    # one legend beside the axes (a figure legend: the saved page's tight box holds it)
    fig.legend(
        handles=liquid_handles + nu_handles, fontsize=7, loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False
    )
    return fig


def fig_viscous_map(frame: pd.DataFrame, summary: dict, ax: Axes | None = None) -> Figure:
    """The viscous map: ``eta_r`` against ``St`` per ``nu`` at the map's ``Sigma``, with its viscous limit.

    Left: ``eta_r`` with standard errors (filled circles: the map's ``Sigma``; open squares: the
    softness repeat at ten times ``Sigma``; grey edge: a flagged, non-stationary point), the fitted
    ``eta_v (1 + alpha St)`` drawn over the ``St`` it was fitted on (solid) and beyond (dotted, where
    ``alpha > 0``), and ``B St`` of the dry partners' Bagnold coefficient ``B`` (dashed, at the rates where they ran).
    Right: the softness ``delta / h_min`` of every point, against ``St``: the third control.
    ``frame``: :func:`granmix.analysis.suspension.suspension_frame` of the map's datasets; ``summary``:
    :func:`granmix.analysis.viscous_map.viscous_map_summary`.
    """
    from matplotlib.lines import Line2D

    from granmix.analysis.viscous_map import with_map_sigma

    from ._common import OKABE_ITO

    fig, (a1, a2) = _axes(ax, (11, 4.4), n=2)
    f = with_map_sigma(frame)
    nus = sorted({round(float(v), 4) for v in f["nu"]})
    colours = dict(zip(nus, [OKABE_ITO[i] for i in (0, 1, 2, 3, 5, 6, 7)]))
    for nu in nus:
        g = f[np.isclose(f["nu"], nu)].sort_values("St")
        c = colours[nu]
        for r in g.itertuples():
            marker = "o" if r.at_map_sigma else "s"
            face = c if (r.at_map_sigma and r.steady) else "none"
            edge = c if r.steady else "0.5"
            a1.errorbar(r.St, r.eta_r, yerr=r.eta_r_sem, marker=marker, ms=5, capsize=2, color=c, mfc=face, mec=edge)
            a2.plot(r.St, r.delta_over_hmin, marker=marker, ms=5, color=c, mfc=face, mec=edge, ls="none")
        e = summary["by_nu"].get(f"{nu:g}") or {}
        if e.get("viscous_limit"):
            inside = np.geomspace(e["St_low"], e["St_high"], 20)
            beyond = np.geomspace(e["St_high"], max(float(g["St"].max()), e["St_high"]), 20)
            for s, ls in ((inside, "-"), (beyond, ":") if e["alpha"] > 0 else (inside[:0], ":")):
                a1.plot(s, e["eta_v"] * (1 + e["alpha"] * s), ls, color=c, lw=1.0)
        dry = (summary.get("inertial") or {}).get(f"{nu:g}")
        if dry:
            s = np.array([q["St"] for q in dry["lubricated_over_dry"]])
            if s.size:
                a1.plot(s, dry["bagnold_dry"] * s, "--", color=c, lw=1.0)
    a2.axhline(0.05, color="0.4", lw=0.8, ls="-.")
    a2.text(0.06, 0.055, "0.05: the plan's target", fontsize=7, color="0.3", va="bottom")
    for axis, lab in ((a1, r"relative viscosity $\eta_r = \tau^*/(\eta_0^*\dot\gamma^*)$"), (a2, r"$\delta/h_{min}$")):
        axis.set_xscale("log")
        axis.set_yscale("log")
        axis.set_xlabel(r"Stokes number St $= \dot\gamma^*/\eta_0^*$")
        axis.set_ylabel(lab)
    handles = [Line2D([], [], color=colours[nu], lw=2, label=rf"$\nu$ = {nu:g}") for nu in nus]
    handles += [
        Line2D([], [], color="k", marker="o", ls="none", label=r"the map's $\Sigma$"),
        Line2D([], [], color="k", marker="s", mfc="none", ls="none", label=r"10 $\Sigma$ (softness test)"),
        _flagged_key(),
        Line2D([], [], color="k", ls="-", label=r"$\eta_v(1+\alpha\,$St$)$, fitted"),
        Line2D([], [], color="k", ls=":", label="the same, extrapolated"),
        Line2D([], [], color="k", ls="--", label=r"$B\,$St, $B$ of the dry partners"),
    ]
    fig.suptitle(
        r"granmix DEM [simulated], the viscous map: 500 bidisperse spheres, $\mu_p$ = 1, Ness & Sun lubrication",
        fontsize=9,
    )
    fig.tight_layout()
    fig.legend(handles=handles, fontsize=8, loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False)
    return fig
