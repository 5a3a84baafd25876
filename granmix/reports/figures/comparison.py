"""The paper's model against the rheologies a user would pick instead (PSIS-LOO, by regime)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ._common import _axes

if TYPE_CHECKING:  # annotations only
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["fig_rheology_comparison", "RHEOLOGY_COLOURS"]

#: Okabe-Ito colours (told apart with every common colour-vision deficiency), one per rheology
RHEOLOGY_COLOURS = {"paper": "#000000", "boyer-trulsson": "#0072B2", "boyer": "#E69F00", "mu-I": "#009E73"}
_MARKERS = {"paper": "o", "boyer-trulsson": "s", "boyer": "^", "mu-I": "D"}
#: how each rheology is named on a figure (the config's names are identifiers)
RHEOLOGY_LABELS = {
    "paper": "the paper's model",
    "boyer-trulsson": r"Boyer $\mu(J)$, Trulsson $K = J + \alpha I^2$",
    "boyer": r"Boyer $\mu(J)$",
    "mu-I": r"$\mu(I)$",
}


def fig_rheology_comparison(
    regimes: pd.DataFrame, points: pd.DataFrame, point_set: str = "flowing", ax: Axes | None = None
) -> Figure:
    """Per group (columns): top, each alternative's summed PSIS-LOO ``elpd`` less the paper's model's,
    regime by regime, with two standard errors (above zero: the alternative predicts better);
    bottom, each rheology's ``log10`` miss of ``tau*`` at the posterior median against ``nu``.
    """
    reg = regimes[regimes["point_set"] == point_set]
    pts = points[points["point_set"] == point_set]
    groups = list(dict.fromkeys(reg["group"]))
    if ax is None:  # two rows, one column per group
        fig, grid = plt.subplots(2, len(groups), figsize=(5.2 * len(groups), 8.0), squeeze=False)
        axes = list(grid[0]) + list(grid[1])
    else:  # the top row's axes, then the bottom row's
        fig, axes = _axes(ax, None, n=2 * len(groups))
    for j, g in enumerate(groups):
        top, bottom = axes[j], axes[len(groups) + j]
        rg = reg[(reg["group"] == g) & (reg["rheology"] != "paper")]
        names = list(dict.fromkeys(rg["rheology"]))
        regs = list(dict.fromkeys(rg["regime"]))
        width = 0.8 / max(len(names), 1)
        for k, name in enumerate(names):
            r = rg[rg["rheology"] == name].set_index("regime").reindex(regs)
            x = np.arange(len(regs)) + (k - (len(names) - 1) / 2) * width
            top.bar(
                x,
                r["elpd_minus_paper"],
                width,
                color=RHEOLOGY_COLOURS.get(name, "grey"),
                label=RHEOLOGY_LABELS.get(name, name),
            )
            top.errorbar(x, r["elpd_minus_paper"], yerr=2 * r["se_of_difference"], fmt="none", ecolor="0.3", capsize=3)
        top.axhline(0.0, color="black", lw=0.8)
        n_of = reg[reg["group"] == g].groupby("regime")["n_points"].first()
        top.set_xticks(np.arange(len(regs)), [f"{r}\n(n = {int(n_of[r])})" for r in regs])
        top.set_ylabel(r"$\mathrm{elpd}_{\mathrm{LOO}}$ less the paper's model's")
        top.set_title(f"{g} ({point_set} points)\nabove 0, the alternative predicts better; bars: 2 se", fontsize=9)
        gp = pts[pts["group"] == g]
        tau = gp.get("tau_star")
        for name in [c[len("tau_") :] for c in gp.columns if c.startswith("tau_") and c != "tau_star"]:
            if tau is None:
                break
            miss = np.log10(gp[f"tau_{name}"].to_numpy(float) / tau.to_numpy(float))
            if not np.isfinite(miss).any():  # a rheology not calibrated on this group: no entry, no key
                continue
            bottom.scatter(
                gp["nu"],
                miss,
                s=18,
                marker=_MARKERS.get(name, "o"),
                facecolors="none",
                edgecolors=RHEOLOGY_COLOURS.get(name, "grey"),
                label=RHEOLOGY_LABELS.get(name, name),
            )
        bottom.axhspan(-np.log10(2), np.log10(2), color="0.9", zorder=0)
        bottom.axhline(0.0, color="black", lw=0.8)
        bottom.set_xlabel(r"$\nu$")
        bottom.set_ylabel(r"$\log_{10}(\tau^*_{\mathrm{model}} / \tau^*_{\mathrm{DEM}})$ (median)")
        # below the panel, outside the data; the colours are the bars' above too
        bottom.legend(
            fontsize=8,
            title="colour: the rheology (bars above too); grey band: within a factor 2",
            title_fontsize=7,
            loc="upper center",
            bbox_to_anchor=(0.5, -0.16),
            ncol=2,
            frameon=False,
        )
    fig.tight_layout()
    return fig
