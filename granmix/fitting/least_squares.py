"""Least-squares calibration with lmfit (``Parameters``, ``Minimizer``), exact likelihood form.

The residual vector's sum of squares is ``-2 ln L`` up to a constant (``problem.py``), so the
curvature at the optimum is the observed information: the covariance is taken unscaled
(``scale_covar=False``). lmfit's default would multiply it by a reduced chi-square of that
augmented vector, which is not a goodness of fit here and inflated the errors about 2.2 times.
"""

from __future__ import annotations

from dataclasses import dataclass

import lmfit
import numpy as np

from .problem import CalibrationProblem

__all__ = ["LeastSquaresResult", "fit_least_squares"]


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
    return LeastSquaresResult(
        best={n: float(out.params[n].value) for n in problem.parameters},
        stderr={n: (None if out.params[n].stderr is None else float(out.params[n].stderr)) for n in problem.varying},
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
