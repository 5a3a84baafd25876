"""Boyer's frame, ``mu`` against ``J``: his digitised points, the saturated DEM reference, and the model."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from granmix.data.laws import BOYER_2011, boyer_mu_of_Iv

from ._common import PALETTE, _axes

if TYPE_CHECKING:  # annotations only
    import pandas as pd
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["fig_boyer_frame"]


def fig_boyer_frame(
    boyer_points: pd.DataFrame | None,
    reference: dict,
    model: pd.DataFrame | None,
    scores: list | None = None,
    ax: Axes | None = None,
) -> Figure:
    r"""``mu = tau / P_p`` against ``J = eta0 gammadot / P_p``, both logarithmic.

    Grey diamonds: Boyer et al.'s (2011) points (digitised by a third party); black line: their law
    with the paper's constants; circles (one colour per liquid variant): the saturated DEM reference,
    ``tau* / p*`` against ``eta0* gammadot* / p*``; crosses: the model with its granular normal stress
    as the particle pressure. The legend gives each one's RMS of ``log10 mu`` about the law.
    """
    fig, ax = _axes(ax, (6.4, 5.8))
    by_what = {s["what"]: s for s in scores or []}
    if boyer_points is not None and len(boyer_points):
        ax.plot(
            boyer_points["viscous_number"],
            boyer_points["friction_coefficient"],
            "D",
            color="0.6",
            ms=4,
            label="Boyer et al. 2011, Fig. 3(b) [digitised by a third party]",
        )
    j = np.logspace(-7, 6, 300)
    c = BOYER_2011
    ax.plot(j, boyer_mu_of_Iv(j, c["mu1"], c["mu2"], c["I0"], c["phi_m"]), "k-", lw=1, label="Boyer et al.'s law")
    for k, (variant, pts) in enumerate(reference.items()):
        s = by_what.get(f"DEM {variant}")
        extra = rf", RMS $\log_{{10}}\mu$ {s['rmse_log10_mu']:.2f}" if s else ""
        ax.plot(
            pts["J"],
            pts["mu"],
            "o",
            color=PALETTE[k % len(PALETTE)],
            ms=4,
            label=f"granmix DEM {variant} [simulated]{extra}",
        )
    if model is not None and len(model):
        s = by_what.get("model")
        extra = rf", RMS $\log_{{10}}\mu$ {s['rmse_log10_mu']:.2f}" if s else ""
        ax.plot(model["J"], model["mu"], "x", color="k", ms=5, label=rf"model, $\sigma_g$ as $P_p${extra}")
    ax.set(xscale="log", yscale="log", xlabel=r"$J = \eta_0 \dot\gamma / P_p$", ylabel=r"$\mu = \tau / P_p$")
    ax.set_title("Boyer's frame: the reference and the model against the experiments", fontsize=9)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False, ncol=1)
    fig.tight_layout()
    return fig
