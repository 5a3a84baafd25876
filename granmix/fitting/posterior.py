"""What a posterior says: HDIs, identifiability (a value or a bound), credibility of reference values,
posterior predictive tables.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Iterable

import numpy as np

from granmix.stats.intervals import hdi, hdi_in

from .problem import CalibrationProblem

if TYPE_CHECKING:
    import pandas as pd

    from .sampler import SamplingResult

__all__ = [
    "hdi",
    "EDGE_SD",
    "EDGE_DENSITY",
    "identifiability_table",
    "credibility_table",
    "posterior_predictive_table",
]


#: width of the band at each prior bound, in posterior standard deviations (in the sampled space),
#: whose posterior density tells whether the data exclude that bound; an HDI that ends closer to a
#: bound than this ends there because of the prior, not the data
EDGE_SD = 0.5


#: a bound is not excluded when the posterior density next to it is at least this fraction of the
#: posterior's highest density (a likelihood ratio of 1/4 or more, under the flat prior of that space)
EDGE_DENSITY = 0.25


def _edge_density(z: np.ndarray, bound: float, width: float, *, side: str) -> float:
    """Posterior mass within ``width`` of ``bound`` over the largest mass in any window of that width."""
    if not (math.isfinite(bound) and width > 0):
        return 0.0
    near = np.count_nonzero(z <= bound + width) if side == "low" else np.count_nonzero(z >= bound - width)
    zs = np.sort(z)
    # the densest window of this width: for each sample, how many lie within width above it
    peak = int(np.max(np.searchsorted(zs, zs + width, side="right") - np.arange(zs.size)))
    return near / peak if peak else 0.0


def identifiability_table(problem: CalibrationProblem, samp: SamplingResult) -> pd.DataFrame:
    """What the data say about each parameter: identified, only bounded, or not at all.

    Per parameter, in the space it was sampled in (``ln x`` for a log-uniform prior):

    * ``contraction = 1 - var_posterior / var_prior`` (0: the posterior is the prior; 1: a point);
    * ``edge_density_low`` / ``edge_density_high``: the posterior density in the band of
      :data:`EDGE_SD` posterior standard deviations next to each bound, over the posterior's
      highest density in bands of that width: near 0 where the data exclude the bound, near 1
      where the posterior is still dense there (judged on the posterior's own scale, not on a
      share of the prior range, which made a sharp posterior near a wide prior's bound look open);
    * ``hdi_gap_low_sd`` / ``hdi_gap_high_sd``: how far the 95 % HDI ends from each bound, in
      posterior standard deviations;
    * ``verdict``: ``bounded above`` (the low bound is not excluded: density >= :data:`EDGE_DENSITY`
      there, or the 95 % HDI ends within :data:`EDGE_SD` of it; the data give an upper bound only,
      ``upper_95`` the one-sided 95 % quantile), ``bounded
      below`` (likewise, ``lower_95``), ``not constrained`` (both bounds), ``identified``
      (neither, and contraction >= 0.9), else ``weakly identified``;
    * ``headline``: the text to print, a value with its 95 % HDI or a bound.
    """
    import pandas as pd

    rows = []
    logs = set(samp.log_parameters or ())
    for k, n in enumerate(samp.names):
        spec = problem.parameters[n]
        x = samp.samples[:, k]
        log = n in logs or spec.prior == "log-uniform"
        z = np.log(x) if log else x
        lo, hi = (math.log(spec.min), math.log(spec.max)) if log else (spec.min, spec.max)
        if spec.prior == "normal":
            prior_var = spec.prior_sd**2
        else:
            prior_var = (hi - lo) ** 2 / 12.0
        sd = float(np.std(z, ddof=1))
        band = EDGE_SD * sd
        m_lo, m_hi = _edge_density(z, lo, band, side="low"), _edge_density(z, hi, band, side="high")
        contraction = float(1.0 - np.var(z, ddof=1) / prior_var) if math.isfinite(prior_var) else float("nan")
        lo95, hi95 = hdi_in(x, 0.95, log=log)
        z95 = (math.log(lo95), math.log(hi95)) if log else (lo95, hi95)
        gap_lo = (z95[0] - lo) / sd if sd > 0 and math.isfinite(lo) else math.inf
        gap_hi = (hi - z95[1]) / sd if sd > 0 and math.isfinite(hi) else math.inf
        # a bound is not excluded where the posterior is still dense next to it, or where the 95 % HDI
        # ends within EDGE_SD posterior sd of it (then the interval's end is the prior's, not the data's)
        open_lo = m_lo >= EDGE_DENSITY or gap_lo < EDGE_SD
        open_hi = m_hi >= EDGE_DENSITY or gap_hi < EDGE_SD
        med = float(np.median(x))
        if open_lo and open_hi:
            verdict, head = (
                "not constrained",
                f"{n}: not constrained by the data (the posterior is the prior, [{spec.min:g}, {spec.max:g}])",
            )
        elif open_lo:
            q = float(np.quantile(x, 0.95))
            verdict, head = (
                "bounded above",
                f"{n} < {q:.4g} at 95 % (an upper bound only: the data do not exclude "
                f"the prior's lower bound {spec.min:g})",
            )
        elif open_hi:
            q = float(np.quantile(x, 0.05))
            verdict, head = (
                "bounded below",
                f"{n} > {q:.4g} at 95 % (a lower bound only: the data do not exclude "
                f"the prior's upper bound {spec.max:g})",
            )
        else:
            verdict = "identified" if contraction >= 0.9 else "weakly identified"
            head = (
                f"{n} = {med:.4g}, 95 % HDI [{lo95:.4g}, {hi95:.4g}] (posterior median; {verdict}, "
                f"contraction {contraction:.3f})"
            )
        rows.append(
            {
                "parameter": n,
                "space": "log" if log else "linear",
                "contraction": contraction,
                "edge_density_low": float(m_lo),
                "edge_density_high": float(m_hi),
                "hdi_gap_low_sd": float(gap_lo),
                "hdi_gap_high_sd": float(gap_hi),
                "median": med,
                "hdi95_low": lo95,
                "hdi95_high": hi95,
                "upper_95": float(np.quantile(x, 0.95)),
                "lower_95": float(np.quantile(x, 0.05)),
                "verdict": verdict,
                "headline": head,
            }
        )
    return pd.DataFrame(rows)


def credibility_table(problem: CalibrationProblem, samp: SamplingResult, reference: dict | None = None) -> pd.DataFrame:
    """Posterior percentile and 68 / 95 % HDI membership of each reference value (default: the paper's).

    HDIs of log-uniform parameters are taken in ``ln x``. ``statement`` words the comparison for
    what the data can say (:func:`identifiability_table`): against a bound where the data give
    only a bound, against the prior where they give nothing.
    """
    import pandas as pd

    ident = identifiability_table(problem, samp).set_index("parameter")
    rows = []
    for k, n in enumerate(samp.names):
        spec = problem.parameters[n]
        ref = (reference or {}).get(n, spec.reference)
        if ref is None:
            continue
        x = samp.samples[:, k]
        log = spec.prior == "log-uniform" or n in set(samp.log_parameters or ())
        lo68, hi68 = hdi_in(x, 0.68, log=log)
        lo95, hi95 = hdi_in(x, 0.95, log=log)
        v = ident.loc[n]
        if v["verdict"] == "not constrained":
            statement = f"the data do not constrain {n}: no test of the reference value {ref:g} is possible"
        elif v["verdict"] == "bounded above":
            statement = (
                f"{n} < {v['upper_95']:.4g} at 95 %: the reference value {ref:g} is "
                + ("within" if ref <= v["upper_95"] else "above")
                + " that bound"
            )
        elif v["verdict"] == "bounded below":
            statement = (
                f"{n} > {v['lower_95']:.4g} at 95 %: the reference value {ref:g} is "
                + ("within" if ref >= v["lower_95"] else "below")
                + " that bound"
            )
        else:
            where = (
                "inside the 68 % HDI"
                if lo68 <= ref <= hi68
                else "inside the 95 % but outside the 68 % HDI"
                if lo95 <= ref <= hi95
                else "outside the 95 % HDI"
            )
            statement = f"the reference value {ref:g} lies {where} (posterior percentile {np.mean(x < ref) * 100:.0f})"
        rows.append(
            {
                "parameter": n,
                "reference": ref,
                "reference_source": spec.reference_source,
                "posterior_percentile": float(np.mean(x < ref) * 100),
                "in_hdi68": bool(lo68 <= ref <= hi68),
                "in_hdi95": bool(lo95 <= ref <= hi95),
                "hdi95_low": lo95,
                "hdi95_high": hi95,
                "verdict": v["verdict"],
                "statement": statement,
            }
        )
    return pd.DataFrame(rows)


def posterior_predictive_table(
    problem: CalibrationProblem, samp: SamplingResult, n_draws: int = 400, seed: int = 0
) -> pd.DataFrame:
    """Each data point's percentile in its posterior predictive distribution, and 68 / 95 % coverage."""
    import pandas as pd

    rng = np.random.default_rng(seed)
    idx = rng.choice(samp.samples.shape[0], min(n_draws, samp.samples.shape[0]), replace=False)
    theta = samp.samples[idx]
    vals = problem.values(theta)
    frames = []
    for t in problem.terms:
        model = np.atleast_2d(problem.terms_model(t, vals))  # (draws, points)
        # a fixed discrepancy scale is one number for every draw
        sig = np.broadcast_to(np.asarray(vals[t.discrepancy], dtype=float), (len(idx),))[:, None]
        if t.linear:  # paired differences: linear residuals, back in tau* units
            s = np.sqrt(t.abs_u**2 + (sig * model) ** 2)
            pred = (model + s * rng.standard_normal(model.shape)) * t.scale
            ly, back, observed = t.y * t.scale, (lambda v: v), t.y * t.scale
        else:
            s = np.sqrt(t.rel_u**2 + sig**2)
            pred = np.log(model) + s * rng.standard_normal(model.shape)
            ly, back, observed = np.log(t.y), np.exp, t.y
        pct = np.mean(pred < ly, axis=0) * 100
        q = np.percentile(pred, [2.5, 16, 50, 84, 97.5], axis=0)
        frames.append(
            pd.DataFrame(
                {
                    "dataset": t.dataset_id,
                    "row": t.row_index,
                    "quantity": t.quantity,
                    "nu": t.nu,
                    "shear_rate_star": t.rate,
                    "observed": observed,
                    "ppc_percentile": pct,
                    "pred_median": back(q[2]),
                    "pred_lo68": back(q[1]),
                    "pred_hi68": back(q[3]),
                    "pred_lo95": back(q[0]),
                    "pred_hi95": back(q[4]),
                    "in68": (ly >= q[1]) & (ly <= q[3]),
                    "in95": (ly >= q[0]) & (ly <= q[4]),
                }
            )
        )
    return pd.concat(frames, ignore_index=True)


def chain_in_parameters(chain: np.ndarray, names: list[str], log_parameters: Iterable[str] = ()) -> np.ndarray:
    """The stored chain with the log-sampled parameters mapped back to the parameters themselves."""
    chain = np.array(chain, dtype=float, copy=True)
    for k, n in enumerate(names):
        if n in set(log_parameters or ()):
            chain[..., k] = np.exp(chain[..., k])
    return chain
