"""Numerical checks of a DEM protocol: the same state run with a control changed.

A check compares the seed-averaged stress of one state between two settings of a numerical
control (the time step, the lubrication's minimum gap ``h_min``). The packings differ between
settings (the preparation depends on the time step too), so the comparison is statistical: each
setting's mean over its seeds, with the larger of the propagated error and the seeds' scatter,
and ``z`` = difference over the combined error. A time step is adequate where halving it moves
the stress by less than its error (``|z| < 2``); what ``h_min`` does is reported as the ratio of
the liquid's stress (lubricated less dry) between the two gaps.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pandas as pd

from granmix.data.dataset import flagged

__all__ = ["SettingMean", "setting_mean", "compare_settings"]


class SettingMean(NamedTuple):
    """The stress of one state at one setting, over its seeds."""

    mean: float
    err: float  #: the larger of the propagated error and the seeds' scatter over sqrt(n)
    n_seeds: int
    seeds: tuple


def setting_mean(table: pd.DataFrame, column: str = "tau_star", sem: str | None = None) -> SettingMean:
    """Weighted mean of ``column`` over the rows (one per seed) that are not flagged in it."""
    sem = sem or f"{column}_sem"
    quantity = "tau_star" if column.startswith("delta") else column
    t = table[~flagged(table, quantity)] if "flags" in table else table
    if t.empty:
        return SettingMean(float("nan"), float("nan"), 0, ())
    x, e = t[column].to_numpy(float), t[sem].to_numpy(float)
    w = 1.0 / e**2
    mean = float(np.sum(w * x) / np.sum(w))
    err = float(np.sum(w) ** -0.5)
    if len(t) > 1:
        err = max(err, float(np.std(x, ddof=1) / math.sqrt(len(t))))
    return SettingMean(mean, err, len(t), tuple(int(s) for s in t["seed"]))


def compare_settings(a: SettingMean, b: SettingMean, *, what: str, control: str) -> dict:
    """``b`` against ``a``: the difference, its ``z``, the ratio ``b / a``, and a sentence."""
    diff = b.mean - a.mean
    err = math.hypot(a.err, b.err)
    z = diff / err if err > 0 else float("nan")
    ratio = b.mean / a.mean if a.mean else float("nan")
    ratio_err = abs(ratio) * math.hypot(a.err / a.mean, b.err / b.mean) if a.mean and b.mean else float("nan")
    text = (
        f"{what}: {a.mean:.4g} +- {a.err:.2g} ({a.n_seeds} seeds) against {b.mean:.4g} +- {b.err:.2g} "
        f"({b.n_seeds} seeds) with {control}: ratio {ratio:.3f} +- {ratio_err:.2g}, z = {z:.1f}"
    )
    return {
        "what": what,
        "control": control,
        "reference": a._asdict(),
        "changed": b._asdict(),
        "difference": diff,
        "difference_err": err,
        "z": z,
        "ratio": ratio,
        "ratio_err": ratio_err,
        "text": text,
    }
