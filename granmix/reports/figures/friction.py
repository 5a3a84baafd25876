"""The friction series: nu_J, a0 and tan_phi_ss against mu with their laws."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # annotations only
    import pandas as pd
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
import matplotlib.pyplot as plt
import numpy as np

__all__ = ["fig_friction"]


#: Table 1's values and the packings they belong to: mu = 0.5 is our series' packing, mu = 1 is not
_TABLE1 = {
    "nu_J": ((0.5, 0.587, True), (1.0, 0.582, False)),
    "a0": ((0.5, 0.20, True), (1.0, 0.25, False)),
    "tan_phi_ss": ((0.5, 0.386, True), (1.0, 0.393, False)),
}


def _no_a0_reason(row: pd.Series, width: int = 48) -> str:
    """Why a measured friction has no ``a0``, short enough to stand on the panel.

    Past the correlation length's pole (``nu_J >= 0.64``) the reason is the model's; any other
    reason is the row's own ``a0_verdict`` (its first clause after "not calibrated: "), cut to
    ``width`` characters, so a friction left out for another reason is not labelled with this one.
    """
    from granmix.data.tables import NU_C_MAX

    if row["nu_J"] >= NU_C_MAX:
        return rf"$\nu_J \geq$ {NU_C_MAX:g}, no model material"
    verdict = str(row.get("a0_verdict") or "no verdict recorded")
    reason = verdict.split(":", 1)[1] if verdict.startswith("not calibrated:") else verdict
    reason = reason.strip().split(";")[0].split(":")[0].strip()
    return reason if len(reason) <= width else reason[: width - 1].rstrip() + "\u2026"


def fig_friction(series: pd.DataFrame, laws: dict | None = None, ax: Axes | None = None) -> Figure:
    """``nu_J``, ``a0``, ``tan_phi_ss`` against friction: our DEM, the laws, eq (1), the appendix and Table 1.

    ``series``: :func:`granmix.fitting.friction.friction_series` rows; ``laws``: the
    :func:`granmix.fitting.friction.friction_laws` dict (each law drawn with its 1-sigma band
    over the frictions it was fitted to). ``ax``: three axes to draw into. Table 1's points are
    filled where the packing is ours (``mu = 0.5``, Chialvo et al. 2012) and hollow where it is
    not (``mu = 1``: Ness & Sun's bidisperse packing, not like for like). A friction whose measured
    ``nu_J`` lies at or above 0.64 (Table 2's correlation length diverges there, so the model has
    no material) has no ``a0``: the ``a0`` panel says so, written upright at its friction, and a dotted line
    on the ``nu_J`` panel marks 0.64. A friction with no ``a0`` for another reason carries its own
    ``a0_verdict`` there instead.
    """
    from granmix.data.friction_laws import law_band
    from granmix.data.tables import NU_C_MAX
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
            r"jamming point $\nu_J$",
        ),
        "a0": ("a0", series["a0"] - series["a0_low"], series["a0_high"] - series["a0"], r"$a_0$ (eq (19))"),
        "tan_phi_ss": ("tan_phi_ss", series["tan_phi_ss_sem"], series["tan_phi_ss_sem"], r"$\tan\phi_{ss}$ (eq (18))"),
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
                m,
                v,
                "-",
                color="C0",
                lw=1,
                label=f"law (eq (1) form), $\\chi^2$ = {fit['chi2']:.2f} on {fit['dof']} dof",
            )
        if q == "nu_J":
            axis.plot(mus, [nu_c_from_friction(float(m)) for m in mus], "k--", lw=1, label="eq (1)")
            axis.axhline(NU_C_MAX, color="0.45", ls=":", lw=1, label=rf"$\nu$ = {NU_C_MAX:g}: Table 2's $L$ diverges")
        if q == "a0":  # frictions measured but not calibrated: written where their point would be, not drawn
            for _, row in series[~ok & np.isfinite(series["nu_J"])].iterrows():
                axis.text(
                    row["mu"],
                    0.5,
                    rf"$\mu_p$ = {row['mu']:g}: no $a_0$ ({_no_a0_reason(row)})",
                    transform=axis.get_xaxis_transform(),
                    rotation=90,
                    ha="center",
                    va="center",
                    fontsize=7,
                    color="C0",
                )
        if q == "tan_phi_ss":
            # from mu = 0.01: at mu = 0 eq (1) gives nu_c = 0.640, where Table 2's correlation length diverges
            m_app = mus[1:]
            app = [appendix_tan_phi_ss(base.with_params(mu=float(m), nu_c=float(nu_c_from_friction(m)))) for m in m_app]
            axis.plot(m_app, app, "k:", lw=1, label=r"appendix formula ($\nu_c$ from eq (1); $\mu_p > 0$)")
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
        axis.set_xlabel(r"inter-particle friction $\mu_p$")
        axis.set_ylabel(ylabel)
        axis.set_xlim(-0.05, 1.05)
        if q == "a0":  # room below the rising points for the legend
            lo, hi = axis.get_ylim()
            axis.set_ylim(lo - 0.6 * (hi - lo), hi)
        # where each panel has no points (the a0 points rise from lower left to upper right)
        axis.legend(fontsize=7, loc={"nu_J": "upper right", "a0": "lower right", "tan_phi_ss": "lower right"}[q])
    fig.suptitle(
        r"Against friction: granmix dry DEM [simulated], $e_n$ = 0.7, 1000 spheres (diameters 1 $\pm$ 5 %)", fontsize=9
    )
    fig.tight_layout()
    return fig
