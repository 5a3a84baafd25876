"""Least-squares calibration with lmfit (``Parameters``, ``Minimizer``), exact likelihood form.

The residual vector's sum of squares is ``-2 ln L`` up to a constant (``problem.py``), so its
optimum is the maximum-likelihood point. lmfit's covariance is Gauss-Newton's ``(J^T J)^-1`` of that
vector (taken unscaled, ``scale_covar=False``: lmfit's default would multiply it by a reduced
chi-square of the augmented vector, which is not a goodness of fit here). Gauss-Newton drops the
second derivatives of the residuals, and those of the discrepancy terms ``sqrt(2 ln s_i + K)`` are
not small: it gave the discrepancy scales errors 1.31-1.35 times the observed-information ones. So
the reported standard errors are the observed information's, ``H^-1`` of ``-ln L`` by central
differences at the optimum (:func:`observed_information_stderr`); lmfit's stay beside them
(``stderr_lmfit``). Both are large-sample approximations: in simulation-based checks the
least-squares 95 % intervals covered 83-89 %; the posterior's HDI is the headline.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import lmfit
import numpy as np

from .problem import CalibrationProblem

__all__ = ["LeastSquaresResult", "fit_least_squares", "observed_information_stderr"]


@dataclass
class LeastSquaresResult:
    """The least-squares optimum of the exact likelihood: the chain's start, labelled so wherever shown."""

    best: dict  #: all parameter values at the optimum
    stderr: dict  #: standard errors of the varying parameters (None if not estimable)
    correl: dict  #: correlation coefficients, {(a, b): r}
    chisqr: float  #: sum of squared normalised data residuals
    redchi: float
    aic: float  #: -2 ln L_max + 2 k
    bic: float  #: -2 ln L_max + k ln N
    log_likelihood: float
    n_points: int
    n_varying: int
    success: bool
    message: str
    lmfit_report: str
    #: lmfit's Gauss-Newton standard errors (``stderr`` holds the observed information's)
    stderr_lmfit: dict | None = None
    #: which rule made ``stderr``: ``observed information`` or ``lmfit (Gauss-Newton)`` where the
    #: Hessian was not positive definite
    stderr_method: str = "lmfit (Gauss-Newton)"
    #: varying parameters whose optimum lies within one standard error of a bound (``stderr`` None)
    on_bound: list | None = None
    #: lmfit's own result (``lmfit.fit_report(result)``, ``result.params``, ``result.covar``); not saved
    result: object = None

    def as_dict(self) -> dict:
        """The result as plain data for ``summary.json`` (best values, errors, correlations, fit statistics)."""
        return {
            "best": self.best,
            "stderr": self.stderr,
            "correl": {f"{a}|{b}": r for (a, b), r in self.correl.items()},
            "chisqr": self.chisqr,
            "redchi": self.redchi,
            "aic": self.aic,
            "bic": self.bic,
            "log_likelihood": self.log_likelihood,
            "n_points": self.n_points,
            "n_varying": self.n_varying,
            "success": self.success,
            "message": self.message,
            "stderr_lmfit": self.stderr_lmfit,
            "stderr_method": self.stderr_method,
            "on_bound": self.on_bound or [],
        }


def fit_least_squares(problem: CalibrationProblem, params: "lmfit.Parameters | None" = None) -> LeastSquaresResult:
    """Maximise the likelihood of ``problem`` with lmfit's Levenberg-Marquardt.

    Parameters
    ----------
    problem : CalibrationProblem
    params : lmfit.Parameters, optional
        The user's own parameters: their values, bounds, ``vary`` and ``expr`` replace the
        problem's for the names they hold (each name must be a parameter of the problem).
        A parameter tied by ``expr`` is not varied; its value follows the expression.

    Returns
    -------
    LeastSquaresResult
        With ``result``, lmfit's ``MinimizerResult`` (``lmfit.fit_report(res.result)`` works).
    """
    problem.check(sampling=False).prepare()
    pars = lmfit.Parameters()
    for p in problem.parameters.values():
        pars.add(p.name, value=p.value, vary=p.vary, min=p.min, max=p.max)
    if params is not None:
        unknown = sorted(set(params) - set(pars))
        if unknown:
            from .problem import ConfigError

            raise ConfigError(f"lmfit parameters {unknown} are not parameters of the problem ({sorted(pars)})")
        for n, up in params.items():
            pars[n].set(value=up.value, vary=up.vary, min=up.min, max=up.max, expr=up.expr)
    names = [n for n in problem.parameters if pars[n].vary and not pars[n].expr]

    def residual(ps):
        return problem.residual_vector_values({n: ps[n].value for n in problem.parameters})

    mini = lmfit.Minimizer(residual, pars, nan_policy="raise", scale_covar=False)
    out = mini.minimize(method="leastsq")
    vals = {n: float(out.params[n].value) for n in problem.parameters}
    lnL = float(problem.log_likelihood_values(vals))
    N, k = problem.n_points, len(names)
    chisqr = float(sum(np.sum(r**2) for _, _, r, _ in problem.term_parts(vals)))
    correl = {}
    for a in names:
        for b, r in (out.params[a].correl or {}).items():
            if (b, a) not in correl:
                correl[(a, b)] = float(r)
    best = {n: float(out.params[n].value) for n in problem.parameters}
    gauss_newton = {n: (None if out.params[n].stderr is None else float(out.params[n].stderr)) for n in problem.varying}
    free = [n for n in problem.varying if n in names]
    x0 = np.array([best[n] for n in free])

    def neg_log_like(x):
        v = dict(best)
        v.update(zip(free, map(float, x)))
        return -problem.log_likelihood_values(v)

    lo = np.array([pars[n].min for n in free], dtype=float)
    hi = np.array([pars[n].max for n in free], dtype=float)
    info = observed_information_stderr(neg_log_like, x0, lo, hi) if free else None
    on_bound = []
    if info is not None:
        stderr = dict(gauss_newton)
        for n, e, x, a, b in zip(free, info, x0, lo, hi):
            near = min(x - a, b - x) < e  # the optimum within one error of a bound: no Gaussian error there
            stderr[n] = None if near else float(e)
            if near:
                on_bound.append(n)
        method = "observed information"
    else:
        stderr, method = gauss_newton, "lmfit (Gauss-Newton)"
    return LeastSquaresResult(
        best=best,
        stderr=stderr,
        stderr_lmfit=gauss_newton,
        stderr_method=method,
        on_bound=on_bound,
        correl=correl,
        chisqr=chisqr,
        redchi=chisqr / max(1, N - k),
        aic=-2 * lnL + 2 * k,
        bic=-2 * lnL + k * np.log(N),
        log_likelihood=lnL,
        n_points=N,
        n_varying=k,
        success=bool(out.success),
        message=str(out.message),
        lmfit_report=lmfit.fit_report(out),
        result=out,
    )


def observed_information_stderr(
    neg_log_like: Callable[[np.ndarray], float],
    x: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    rel_step: float = 1e-4,
) -> np.ndarray | None:
    """Standard errors ``sqrt(diag(H^-1))`` of ``-ln L`` at its minimum ``x``, by central differences.

    The step of parameter ``i`` is ``rel_step * max(|x_i|, 1e-3 (upper_i - lower_i))``, shrunk to stay
    inside the bounds. ``None`` when the Hessian is not finite or not positive definite (an optimum
    on a bound, or a direction the data do not constrain): then no error is better than a wrong one.
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    span = np.where(np.isfinite(upper - lower), upper - lower, np.abs(x) + 1.0)
    h = rel_step * np.maximum(np.abs(x), 1e-3 * span)
    room = np.minimum(x - lower, upper - x)
    h = np.minimum(h, 0.5 * np.where(np.isfinite(room), room, np.inf))
    if np.any(h <= 0):
        return None
    f0 = neg_log_like(x)
    H = np.empty((n, n))
    for i in range(n):
        ei = np.zeros(n)
        ei[i] = h[i]
        H[i, i] = (neg_log_like(x + ei) - 2 * f0 + neg_log_like(x - ei)) / h[i] ** 2
        for j in range(i):
            ej = np.zeros(n)
            ej[j] = h[j]
            H[i, j] = H[j, i] = (
                neg_log_like(x + ei + ej)
                - neg_log_like(x + ei - ej)
                - neg_log_like(x - ei + ej)
                + neg_log_like(x - ei - ej)
            ) / (4 * h[i] * h[j])
    if not np.all(np.isfinite(H)):
        return None
    try:
        np.linalg.cholesky(H)
    except np.linalg.LinAlgError:
        return None
    return np.sqrt(np.diag(np.linalg.inv(H)))
