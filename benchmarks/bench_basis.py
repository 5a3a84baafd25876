"""The likelihood's inner loop: the default calibration's log-probability for 32 walkers (issue 16, item 7).

Run: ``python benchmarks/bench_basis.py``. Above ``nu_c`` eq (30) gives ``F_eta = C_eta``; the
stress basis folds that in and evaluates eq (30) only below ``nu_c``. The baseline, in the same
run, evaluates eq (30) at every point (the former code, patched in). Prints both times per call,
their ratio, and checks that the two log-probabilities agree.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from granmix.model.kinetic_theory import viscosity_function
from granmix.model.stresses import StressBasis


def best_of(fn, repeat=5, number=300) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return min(times)


def main() -> int:
    from granmix.fitting.config import load_config, problem_from_config

    prob = problem_from_config(load_config(None))  # the default calibration's likelihood
    prob.prepare()
    rng = np.random.default_rng(1)
    start = np.array([prob.parameters[n].value for n in prob.varying])
    theta = start * (1 + 0.01 * rng.standard_normal((32, start.size)))
    prob.log_probability(theta)  # builds the bases
    bases = [b for t in prob.terms for b in (t.basis, t.dry_basis) if b is not None]
    n = sum(b.nu.size for b in bases)
    above = sum(int(np.sum(~b._below)) for b in bases)

    def unfolded(self, a0, C_eta):  # the former code: eq (30) at every point
        F = viscosity_function(self.nu, self.material.nu_c, C_eta)
        return a0 * self._qs_per_a0 + self.tau_col_star + self._eta_rate * F

    lp_new = prob.log_probability(theta)
    t_new = best_of(lambda: prob.log_probability(theta))
    folded = StressBasis.tau_star
    StressBasis.tau_star = unfolded
    try:
        lp_old = prob.log_probability(theta)
        t_old = best_of(lambda: prob.log_probability(theta))
    finally:
        StressBasis.tau_star = folded
    assert np.allclose(lp_new, lp_old, rtol=1e-12, atol=1e-9)
    print(f"default calibration: {n} basis points ({above} at or above nu_c), 32 walkers per call")
    print(f"log-probability, F_eta = C_eta folded above nu_c : {t_new * 1e6:.0f} us per call")
    print(f"log-probability, eq (30) at every point (baseline): {t_old * 1e6:.0f} us per call")
    print(f"speed-up {t_old / t_new:.2f}x")
    return 0 if t_new <= t_old * 1.05 else 1


if __name__ == "__main__":
    sys.exit(main())
