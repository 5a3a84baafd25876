"""A pressure-imposed dataset: ``mu`` against ``I`` (or ``J``), with the calibrated model at each point's pressure."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from granmix.data.dataset import PRESSURE_MU_COLUMNS, PRESSURE_RATE_COLUMNS

from ._common import PALETTE, _axes, _label

if TYPE_CHECKING:  # annotations only
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from granmix.data.dataset import Dataset
    from granmix.model import Material

__all__ = ["fig_pressure_imposed"]

_AXIS = {"inertial_number": "I", "viscous_number": "J", "shear_rate_star": "gammadot*"}


def fig_pressure_imposed(ds: Dataset, material: Material, ax: Axes | None = None) -> Figure:
    """``mu`` against the dataset's rate number at each of its pressures: points with their errors, and the
    model's curve at that pressure (``granmix.model.pressure``), the regime bands of the model shaded.

    One colour per pressure. The model is drawn where it has a steady state on its branch; where it has
    none (a dilute gas, above the branch's largest ``I``) the curve stops, and the key says so.
    """
    from granmix.model.pressure import steady_shear_at_pressure

    df = ds.with_dimensionless()
    rate_col = next(c for c in PRESSURE_RATE_COLUMNS if c in df)
    mu_col = next(c for c in PRESSURE_MU_COLUMNS if c in df)
    u = ds.uncertainty(mu_col, missing_ok=True)
    fig, ax = _axes(ax, (6.4, 4.8))
    pressures = np.unique(np.round(df["p_star"].to_numpy(float), 14))
    for k, p_star in enumerate(pressures):
        color = PALETTE[k % len(PALETTE)]
        sel = np.isclose(df["p_star"].to_numpy(float), p_star, rtol=1e-9)
        x, y = df[rate_col].to_numpy(float)[sel], df[mu_col].to_numpy(float)[sel]
        ax.errorbar(
            x,
            y,
            yerr=np.where(np.isfinite(u[sel]), u[sel], 0.0),
            fmt="o",
            ms=4,
            color=color,
            lw=0.8,
            label=f"data, p* = {p_star:.3g}",
        )
        grid = np.geomspace(x.min() / 3, x.max() * 3, 120)
        p = p_star * material.stress_scale
        kw = {
            "inertial_number": {"inertial_number": grid},
            "viscous_number": {"viscous_number": grid},
            "shear_rate_star": {"shear_rate": grid * material.rate_scale},
        }[rate_col]
        res = steady_shear_at_pressure(material, np.full(grid.shape, p), **kw)
        ax.plot(grid, res.mu, "-", color=color, lw=1.4, label=f"model, p* = {p_star:.3g}")
        gone = ~res.steady
        if gone.any():
            ax.axvline(grid[np.argmax(gone)], color=color, ls=":", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel(_AXIS[rate_col])
    ax.set_ylabel("mu = tau / p")
    ax.set_title(_label(ds), fontsize=9)
    ax.legend(fontsize=7, loc="upper left", frameon=False)
    ax.text(
        0.99,
        0.01,
        "dotted: no steady state on the model's branch beyond",
        transform=ax.transAxes,
        ha="right",
        va="bottom",
        fontsize=7,
        color="0.4",
    )
    return fig
