"""Shared helpers of the figure modules: axes from ``ax=``, labels, the predictive band, panels by friction."""

from __future__ import annotations

from typing import TYPE_CHECKING

from numpy.typing import ArrayLike

if TYPE_CHECKING:  # annotations only
    from granmix.model.material import Material
import matplotlib.pyplot as plt
import numpy as np

from granmix.model import steady_shear_star

__all__ = []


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
