"""Least-squares calibration with lmfit (``Parameters``, ``Minimizer``), exact likelihood form."""

from __future__ import annotations

from dataclasses import dataclass

import lmfit
import numpy as np

from .problem import CalibrationProblem

__all__ = ["LeastSquaresResult", "fit_least_squares"]


@dataclass
class LeastSquaresResult:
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

    def as_dict(self):
        return {"best": self.best, "stderr": self.stderr,
                "correl": {f"{a}|{b}": r for (a, b), r in self.correl.items()}, "chisqr": self.chisqr,
                "redchi": self.redchi, "aic": self.aic, "bic": self.bic, "log_likelihood": self.log_likelihood,
                "n_points": self.n_points, "n_varying": self.n_varying, "success": self.success,
                "message": self.message}


def fit_least_squares(problem: CalibrationProblem) -> LeastSquaresResult:
    problem.check(sampling=False).prepare()
    pars = lmfit.Parameters()
    for p in problem.parameters.values():
        pars.add(p.name, value=p.value, vary=p.vary, min=p.min, max=p.max)
    names = problem.varying

    def residual(ps):
        return problem.residual_vector(np.array([ps[n].value for n in names]))

    mini = lmfit.Minimizer(residual, pars, nan_policy="raise")
    out = mini.minimize(method="leastsq")
    theta = np.array([out.params[n].value for n in names])
    lnL = float(problem.log_likelihood(theta))
    N, k = problem.n_points, len(names)
    chisqr = float(sum(np.sum(r**2) for _, _, r, _ in problem._term_parts(problem.values(theta))))
    correl = {}
    for a in names:
        for b, r in (out.params[a].correl or {}).items():
            if (b, a) not in correl:
                correl[(a, b)] = float(r)
    return LeastSquaresResult(
        best={n: float(out.params[n].value) for n in problem.parameters},
        stderr={n: (None if out.params[n].stderr is None else float(out.params[n].stderr)) for n in names},
        correl=correl, chisqr=chisqr, redchi=chisqr / max(1, N - k), aic=-2 * lnL + 2 * k,
        bic=-2 * lnL + k * np.log(N), log_likelihood=lnL, n_points=N, n_varying=k,
        success=bool(out.success), message=str(out.message), lmfit_report=lmfit.fit_report(out))
