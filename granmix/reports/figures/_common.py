"""Shared helpers of the figure modules: axes from ``ax=``, labels, the predictive band, panels by friction."""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

from numpy.typing import ArrayLike

if TYPE_CHECKING:  # annotations only
    from granmix.model.material import Material
import matplotlib.pyplot as plt
import numpy as np

from granmix.model import steady_shear_star

__all__ = []

#: Okabe & Ito's colour-blind-safe palette (Okabe & Ito 2008, "Color universal design"), in their order
OKABE_ITO = ("#000000", "#E69F00", "#56B4E9", "#009E73", "#F0E442", "#0072B2", "#D55E00", "#CC79A7")
#: the same colours for series on a white page: yellow left out (too pale for a line or a marker),
#: the darker ones first
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")
#: marker shapes, one per value of a second variable, filled or hollow alike
MARKERS = "osD^vP"


def house_style():
    """The report's matplotlib settings, as a context: series not given a colour take :data:`PALETTE`.

    Seven colours solid, then the same seven dashed, so that up to 14 default-coloured series stay
    apart. Used around every figure the report draws; a user's own figures keep their settings.
    """
    from cycler import cycler

    return plt.rc_context({"axes.prop_cycle": cycler(linestyle=["-", "--"]) * cycler(color=list(PALETTE))})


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


#: each scored quantity as a journal prints it
QUANTITY_LABEL = {"tau_star": r"$\tau^*$", "p_star": r"$p^*$", "T_scaled": r"$T/(d\dot\gamma)^2$"}


#: the model's parameters and the discrepancy scales as the paper writes them
_SYMBOLS = {"a0": r"$a_0$", "C_eta": r"$C_\eta$", "sigma": r"$\sigma$", "nu_c": r"$\nu_c$", "mu": r"$\mu_p$"}


def parameter_label(name: str, log10: bool = False) -> str:
    r"""A calibration parameter's name for a figure: ``C_eta_x10`` -> ``$C_\eta$ (x10)``.

    The longest known symbol that starts the name is typeset; the rest of the name (its group,
    after an underscore) follows in parentheses, so that two groups' parameters stay apart.
    """
    for key in sorted(_SYMBOLS, key=len, reverse=True):
        if name == key or name.startswith(key + "_"):
            rest = name[len(key) + 1 :].replace("_", " ")
            # a0_mu1, a0_dry_mu0p7: the friction 1, 0.7 ("p" stands for the decimal point in a name)
            rest = re.sub(r"\bmu(\d+(?:[.p]\d+)?)\b", lambda m: r"$\mu_p$ = " + m.group(1).replace("p", "."), rest)
            sym = _SYMBOLS[key]
            if log10:
                sym = r"$\log_{10}$ " + sym
            return f"{sym} ({rest})" if rest else sym
    return f"log10 {name}" if log10 else name


def _ratio_axis(axis):
    """A logarithmic axis of ratios labelled in plain numbers (0.2, 0.5, 1, 2, ...), not powers of ten."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

    ticks = [m * 10.0**e for e in range(-4, 5) for m in (1, 2, 5)]
    axis.yaxis.set_major_locator(FixedLocator(ticks))
    axis.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    axis.yaxis.set_minor_formatter(NullFormatter())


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


def band_description(draws: list) -> str:
    """What a band drawn from ``draws`` holds: a predictive band, or the parameters' band alone.

    A dataset that is scored but not fitted has no discrepancy scale (every draw's ``sigma`` is 0):
    its band is the spread of the parameters' posterior, not a posterior predictive band.
    """
    if any(sig > 0 for _, sig in draws):
        return "95 % posterior predictive band (parameters and discrepancy)"
    return "95 % band of the parameters' posterior (scored, not fitted: no discrepancy scale)"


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
