"""How much a calibrated value owes to a fixed choice: ``a0`` against ``nu_c``, and a model comparison.

The paper fixes ``nu_c`` from eq (1) (or Table 1) and calibrates ``a0`` with it; ``a0`` then
moves with ``nu_c``, because ``F_0 = a0 (nu - nu_c)^(2/3)`` (eq (19)) trades one for the other
close to jamming. :func:`nu_c_sensitivity` refits a calibration with ``nu_c`` held at each of
several values; :func:`loo_comparison` compares two calibrations of the same points (for
example ``nu_c`` fixed against ``nu_c`` free) by PSIS-LOO with ArviZ. :func:`exact_marginal`
gives, without a chain, the marginal posterior of a parameter that one term alone holds with its
discrepancy scale (a paired ``C_eta``), under the config's prior of that scale or another: how much
the interval owes to the scale's prior, exactly.
"""

from __future__ import annotations

import copy
import dataclasses
from typing import Any, Iterable

import numpy as np
import pandas as pd

from granmix._errors import GranmixError

from .config import problem_from_config
from .least_squares import fit_least_squares
from .problem import CalibrationProblem, ParameterSpec

__all__ = ["nu_c_sensitivity", "loo_comparison", "exact_marginal", "exact_marginal_table"]


def exact_marginal(
    problem: CalibrationProblem,
    parameter: str,
    scale: str,
    *,
    scale_spec: ParameterSpec | None = None,
    n_grid: tuple[int, int] = (600, 400),
    smallest_scale: float = 1e-5,
) -> dict:
    """The marginal posterior of ``parameter`` on a grid, where one term alone holds it and ``scale``.

    A term whose only varying parameters are ``parameter`` and its discrepancy ``scale`` (a paired
    ``C_eta`` term) factors out of the posterior: their joint density is that term's likelihood
    times the two priors, whatever the other parameters are. It is evaluated on a grid in
    ``(ln parameter, ln scale)`` over both prior ranges (with the Jacobians), and the scale summed
    out. ``scale_spec`` replaces the scale's prior (another shape or range), so that the effect of
    that choice is measured exactly, with no Monte Carlo error. The scale's grid starts at
    ``smallest_scale`` when its prior reaches zero (the likelihood is flat there).

    Returns ``median``, ``q025`` / ``q975`` (equal-tailed 95 %), ``hdi95_low`` / ``hdi95_high``
    (the 95 % HDI in ``ln parameter`` for a log-uniform prior, as the run's headline, else in
    ``parameter``), ``grid_step_ln``, the grid's step in ``ln parameter`` (its resolution), and
    ``cdf``, the marginal's CDF as a function of the parameter.
    ``GranmixError`` if another term holds either parameter, or the term holds another varying one.
    """
    problem.prepare()
    holders = [t for t in problem.terms if parameter in t.parameter_map.values() or t.discrepancy == scale]
    if len(holders) != 1 or holders[0].discrepancy != scale:
        raise GranmixError(
            f"{parameter} and {scale} must be held by one and the same term alone; "
            f"{len(holders)} term(s) hold them ({', '.join(t.dataset_id for t in holders)})"
        )
    term = holders[0]
    others = {g for g in term.parameter_map.values() if problem.parameters[g].vary} - {parameter}
    if others:
        raise GranmixError(f"{term.dataset_id} also varies {sorted(others)}: the marginal would be a conditional")
    specs = dict(problem.parameters)
    if scale_spec is not None:
        specs[scale] = dataclasses.replace(scale_spec, name=scale)
    one = CalibrationProblem([term], list(specs.values()), name=f"{term.dataset_id} alone").prepare()
    sp, ss = one.parameters[parameter], one.parameters[scale]
    ls = np.linspace(np.log(max(ss.min, smallest_scale)), np.log(ss.max), n_grid[1])
    base = [p.value for p in one.parameters.values() if p.vary]

    def marginal(lc: np.ndarray) -> np.ndarray:
        """The scale summed out, per unit ln parameter, at each ``ln parameter`` of ``lc`` (up to a constant)."""
        grid_c, grid_s = np.meshgrid(lc, ls, indexing="ij")
        theta = np.tile(base, (grid_c.size, 1))
        theta[:, one.varying.index(parameter)] = np.exp(grid_c.ravel())
        theta[:, one.varying.index(scale)] = np.exp(grid_s.ravel())
        lp = np.concatenate([one.log_likelihood(theta[i : i + 20000]) for i in range(0, len(theta), 20000)])
        for spec, grid in ((sp, grid_c), (ss, grid_s)):  # density per unit ln x: p(x) x
            lp = lp + (spec.log_prior(np.exp(grid)) + grid).ravel()
        return np.exp(lp - np.max(lp)).reshape(grid_c.shape).sum(axis=1)

    def cdf_of(w: np.ndarray) -> np.ndarray:
        """The CDF at the grid points (each cell's mass split at its point: no half-cell shift)."""
        c = np.cumsum(w) - 0.5 * w
        return c / w.sum()

    # a coarse pass over the prior's range finds where the mass is; the fine pass resolves its core,
    # which can be much narrower than its tails (a scale that the data cannot tell from zero)
    coarse = np.linspace(np.log(max(sp.min, 1e-300)), np.log(sp.max), n_grid[0])
    cdf = cdf_of(marginal(coarse))
    step = coarse[1] - coarse[0]
    lo = max(coarse[0], float(np.interp(1e-5, cdf, coarse)) - 2 * step)
    hi = min(coarse[-1], float(np.interp(1 - 1e-5, cdf, coarse)) + 2 * step)
    lc = np.linspace(lo, hi, n_grid[0] * 4)
    w = marginal(lc)
    cdf = cdf_of(w)
    out: dict[str, Any] = {
        q: float(np.exp(np.interp(p, cdf, lc))) for q, p in (("q025", 0.025), ("median", 0.5), ("q975", 0.975))
    }
    dens = w if sp.prior == "log-uniform" else w / np.exp(lc)  # the headline's space: ln x or x
    order = np.argsort(dens)[::-1]
    inside = order[: int(np.searchsorted(np.cumsum(w[order]) / w.sum(), 0.95)) + 1]
    out.update(
        hdi95_low=float(np.exp(lc[inside.min()])),
        hdi95_high=float(np.exp(lc[inside.max()])),
        grid_step_ln=float(lc[1] - lc[0]),
    )
    out["cdf"] = lambda x: np.interp(np.log(np.asarray(x, dtype=float)), lc, cdf)
    return out


def nu_c_sensitivity(
    config: dict, dataset_id: str, nu_c_values: Iterable[float], parameter: str | None = None
) -> pd.DataFrame:
    """Least-squares refits of ``config`` with ``nu_c`` of ``dataset_id`` held at each value.

    Returns one row per value: ``nu_c``, the fitted ``parameter`` (default: the dataset's ``a0``
    parameter) with its standard error, ``ln L`` at the optimum and ``ln L`` less the best row's.
    The points used are those of the config (its ``nu_above_nu_c`` filter uses each row's own
    ``nu_c``; use ``nu_above_nu_c: null`` and a ``shear_rate_star`` window to keep the points fixed).
    """
    rows = []
    for v in nu_c_values:
        cfg = copy.deepcopy(config)
        cfg.pop("_path", None)
        entry = next((d for d in cfg["datasets"] if d["id"] == dataset_id), None)
        if entry is None:
            raise GranmixError(f"dataset {dataset_id!r} is not in the config")
        entry.setdefault("parameters", {})["nu_c"] = "nu_c_held"
        cfg["parameters"]["nu_c_held"] = {"value": float(v), "vary": False, "min": 0.4, "max": 0.64}
        prob = problem_from_config(cfg)
        name = parameter or entry["parameters"].get("a0")
        lsq = fit_least_squares(prob)
        rows.append(
            {
                "nu_c": float(v),
                "parameter": name,
                "value": lsq.best[name],
                "stderr": lsq.stderr.get(name),
                "log_likelihood": lsq.log_likelihood,
                "n_points": lsq.n_points,
            }
        )
    out = pd.DataFrame(rows)
    out["delta_log_likelihood"] = out["log_likelihood"] - out["log_likelihood"].max()
    return out


def loo_comparison(inference_data: dict, var_name: str) -> pd.DataFrame:
    """PSIS-LOO comparison (``az.compare``) of calibrations given as ``{label: InferenceData}``.

    ``var_name`` is the dataset whose pointwise log-likelihood is compared: the same points must
    be in every calibration. The table has ArviZ's columns (``elpd_loo``, ``elpd_diff``, ``dse``,
    ``warning``, ...); a high Pareto k (``warning``) says the estimate is unreliable.
    """
    from granmix._optional import import_arviz

    try:
        az = import_arviz()
    except ImportError:
        raise ImportError("the comparison needs ArviZ: pip install 'granmix[arviz]'") from None
    sizes = {k: int(np.prod(v.log_likelihood[var_name].shape[2:])) for k, v in inference_data.items()}
    if len(set(sizes.values())) != 1:
        raise GranmixError(f"the calibrations hold different numbers of points of {var_name!r}: {sizes}")
    return az.compare(inference_data, var_name=var_name)


def exact_marginal_table(problem: CalibrationProblem) -> pd.DataFrame:
    """:func:`exact_marginal` of every varying parameter of a paired term, under three priors of its scale.

    A paired term (``quantity: paired_difference``) holds one ``C_eta`` and its discrepancy scale
    alone, and rests on few conditions, so its scale's prior can set the interval's width. Each such
    parameter gets one row with the config's prior of the scale, one with a log-uniform prior on
    ``[1e-3, max]`` and one with a uniform prior on ``[0, max]`` (columns ``parameter``, ``scale``,
    ``scale_prior``, ``config_prior`` (bool), ``median``, ``hdi95_low``, ``hdi95_high``, ``q025``,
    ``q975``). Empty if the problem has no paired term. The likelihood of a paired term is closed
    form, so each row takes about a second.
    """
    problem.prepare()
    rows = []
    for t in problem.terms:
        if t.quantity != "paired_difference":
            continue
        scale = problem.parameters[t.discrepancy]
        alternatives = [
            (scale.prior_text(), None),
            (
                f"log-uniform on [0.001, {scale.max:g}]",
                ParameterSpec(scale.name, 0.1, min=1e-3, max=scale.max, prior="log-uniform"),
            ),
            (f"uniform on [0, {scale.max:g}]", ParameterSpec(scale.name, 0.1, min=0.0, max=scale.max, prior="uniform")),
        ]
        for g in dict.fromkeys(t.parameter_map.values()):
            if not problem.parameters[g].vary:
                continue
            for label, spec in alternatives:
                m = exact_marginal(problem, g, scale.name, scale_spec=spec)
                rows.append(
                    {"parameter": g, "scale": scale.name, "scale_prior": label, "config_prior": spec is None}
                    | {k: m[k] for k in ("median", "hdi95_low", "hdi95_high", "q025", "q975")}
                )
    return pd.DataFrame(rows)
