"""What the DEM seeds and settings say about the errors: a state run with a control changed, and
independent seeds of one condition against their stated errors.

A check compares the seed-averaged stress of one state between two settings of a numerical
control (the time step, the lubrication's minimum gap ``h_min``). The packings differ between
settings (the preparation depends on the time step too), so the comparison is statistical: each
setting's mean over its seeds, with the larger of the propagated error and the seeds' scatter,
and ``z`` = difference over the combined error. A time step is adequate where halving it moves
the stress by less than its error (``|z| < 2``); what ``h_min`` does is reported as the ratio of
the liquid's stress (lubricated less dry) between the two gaps. The seed test
(:func:`seed_scatter`, :func:`seed_error_scale`) asks whether seeds of one condition scatter as
their errors say, and by what factor the errors must grow where they do not.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pandas as pd

from granmix.data.dataset import flagged
from granmix.stats.chi2 import bartlett_from_chi2

__all__ = ["SettingMean", "setting_mean", "compare_settings", "seed_scatter", "seed_error_scale", "SEED_QUANTITIES"]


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


def seed_scatter(
    table: pd.DataFrame,
    quantities: tuple[str, ...] = ("tau_star", "p_star"),
    condition: tuple[str, ...] = ("nu", "shear_rate_star", "eta0_star", "n_particles", "dt_fraction"),
    sem_method: str | None = "acf",
) -> dict:
    """Whether independent seeds of one condition scatter as their stated errors say.

    For every condition (``condition`` columns) run with two or more seeds, the rows not flagged in
    the quantity give ``chi2 = sum ((x_i - xbar) / sem_i)^2`` about their weighted mean ``xbar``, on
    ``n - 1`` degrees of freedom. With honest errors the sum over conditions follows a chi-square law
    on the summed degrees of freedom; ``scale = sqrt(chi2 / dof)`` is the factor by which the errors
    would have to grow to explain the scatter. Only rows whose ``sem_method`` is ``sem_method`` are
    used (``None``: all), so that one error rule is tested at a time.

    Returns
    -------
    dict
        Per quantity: ``conditions`` (the number), ``chi2``, ``dof``, ``scale`` and ``p`` (the
        chi-square law's upper tail); and ``rows``, one per condition and quantity.
    """
    from scipy.stats import chi2 as chi2_law  # type: ignore[import-untyped]

    t = table
    if sem_method is not None and "sem_method" in t:
        t = t[t["sem_method"] == sem_method]
    keys = [c for c in condition if c in t]
    rows: list[dict] = []
    out: dict = {}
    for q in quantities:
        if q not in t or f"{q}_sem" not in t or "seed" not in t:
            continue
        ok = t[~flagged(t, q)]
        total, dof, n_cond = 0.0, 0, 0
        for key, g in ok.groupby(keys):
            if g["seed"].nunique() < 2:
                continue
            x, e = g[q].to_numpy(float), g[f"{q}_sem"].to_numpy(float)
            w = 1.0 / e**2
            c = float(np.sum(w * (x - np.sum(w * x) / np.sum(w)) ** 2))
            named = dict(zip(keys, key if isinstance(key, tuple) else (key,)))
            rows.append({**named, "quantity": q, "n_seeds": len(g), "chi2": c})
            total, dof, n_cond = total + c, dof + len(g) - 1, n_cond + 1
        out[q] = {
            "conditions": n_cond,
            "chi2": total,
            "dof": dof,
            "scale": math.sqrt(total / dof) if dof else None,
            "p": float(chi2_law.sf(total, dof)) if dof else None,
        }
    out["rows"] = rows
    return out


#: the quantities whose stated errors the seeds test, and that a seed factor can apply to
SEED_QUANTITIES = ("tau_star", "p_star", "stress_ratio", "T_star", "T_scaled", "delta_tau_star")


def seed_error_scale(
    tables: dict[str, pd.DataFrame],
    quantities: tuple[str, ...] = SEED_QUANTITIES,
    sem_method: str = "acf",
    level: float = 0.95,
) -> dict:
    """The factor by which one error rule's standard errors must grow to cover seed-to-seed scatter.

    The seed test of :func:`seed_scatter`, pooled over datasets: per quantity, the summed ``chi2`` on
    the summed degrees of freedom gives the scale ``k = sqrt(chi2 / dof)`` (the restricted maximum
    likelihood estimate of a common factor on every stated error) and its ``level`` interval from the
    chi-square law. Before pooling, Bartlett's test (:func:`bartlett_from_chi2`) asks whether the
    datasets share one scale.

    The factor to apply (``applied``) is ``k`` where the interval lies above 1 (the errors are too
    small at that level) and 1 where it holds 1 (the errors pass). Where the datasets disagree
    (Bartlett ``p < 1 - level``) the pooled ``k`` describes none of them: each dataset's own factor
    is found by the same rule on its own seeds, and the largest is applied to all (``from_dataset``
    names it), so that no dataset's errors are understated; the verdict says so. A dataset without
    repeated seeds cannot show which group it belongs to, hence one factor for all.

    Parameters
    ----------
    tables
        Dataset id -> table (the columns of :func:`seed_scatter`).
    quantities
        The quantities to test; those no table has are left out.
    sem_method
        The error rule tested (rows of other rules are left out).
    level
        The interval's probability and one minus the heterogeneity test's threshold.

    Returns
    -------
    dict
        ``quantities``: per quantity ``conditions``, ``datasets``, ``chi2``, ``dof``, ``scale``,
        ``interval``, ``heterogeneity`` (``statistic``, ``dof``, ``p``), ``applied``, ``from_dataset``
        (the dataset whose factor is applied where they disagree, else ``None``), ``verdict``;
        ``datasets``: per dataset and quantity its ``conditions``, ``chi2``, ``dof``, ``scale``.
    """
    from scipy.stats import chi2 as chi2_law

    if not 0.5 < level < 1:
        raise ValueError(f"level = {level!r}: needs 0.5 < level < 1")
    per: dict[str, dict] = {}
    for did, table in sorted(tables.items()):
        res = seed_scatter(table, quantities=quantities, sem_method=sem_method)
        row = {q: {k: res[q][k] for k in ("conditions", "chi2", "dof", "scale")} for q in quantities if q in res}
        if any(r["dof"] for r in row.values()):
            per[did] = row
    out: dict = {}
    for q in quantities:
        groups = [(did, row[q]) for did, row in per.items() if q in row and row[q]["dof"]]
        if not groups:
            continue
        c = np.array([g["chi2"] for _, g in groups])
        d = np.array([g["dof"] for _, g in groups])
        total, dof = float(c.sum()), int(d.sum())
        scale = math.sqrt(total / dof)
        lo = math.sqrt(total / chi2_law.ppf(0.5 + level / 2, dof))
        hi = math.sqrt(total / chi2_law.ppf(0.5 - level / 2, dof))
        het = None
        if len(groups) >= 2 and np.all(c[d > 0] > 0):
            stat, hdof, p = bartlett_from_chi2(c, d)
            het = {"statistic": stat, "dof": hdof, "p": p}
        source = None
        if het is not None and het["p"] < 1 - level:
            own = []
            for (did, g), cg, dg in zip(groups, c, d):
                lo_d = math.sqrt(cg / chi2_law.ppf(0.5 + level / 2, dg))
                own.append((g["scale"] if lo_d > 1 else 1.0, did, lo_d))
            applied, source, lo_d = max(own)
            source = source if applied > 1 else None
            verdict = f"the datasets disagree (Bartlett p = {het['p']:.2g}): the pooled k fits none of them; " + (
                f"applied the largest factor a dataset's own seeds need, {applied:.3g} from {source} (the "
                f"{level:.0%} interval of its k starts at {lo_d:.3g}), to all"
                if applied > 1
                else f"no dataset's own {level:.0%} interval of k lies above 1, so 1"
            )
        elif lo > 1:
            applied, verdict = scale, f"errors too small: the {level:.0%} interval of k lies above 1"
        else:
            applied, verdict = 1.0, f"errors pass: the {level:.0%} interval of k holds 1"
        out[q] = {
            "conditions": int(sum(g["conditions"] for _, g in groups)),
            "datasets": len(groups),
            "chi2": total,
            "dof": dof,
            "scale": scale,
            "interval": [lo, hi],
            "heterogeneity": het,
            "applied": applied,
            "from_dataset": source,
            "verdict": verdict,
        }
    return {"quantities": out, "datasets": per, "sem_method": sem_method, "level": level}
