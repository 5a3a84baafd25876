"""Benchmark: the vectorised pressure-imposed solve against a per-point ``brentq`` on the same model.

Run: ``python benchmarks/bench_pressure.py [--points 2000] [--baseline-points 100]``. Both solve
``sigma_g(nu, gammadot) = p`` on the model's rising branch for the same random points of ``p*`` and
``I``. The baseline is ``scipy.optimize.brentq`` on the vectorised model called one point at a time,
bracketed in ``[0.2, NU_MAX]``, which is what a user would write. Prints points per second for both,
their ratio, and the largest difference in ``nu`` between them.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.optimize import brentq

import granmix
from granmix.model.material import NU_MAX
from granmix.model.pressure import steady_shear_at_pressure_star
from granmix.model.stresses import steady_shear


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--points", type=int, default=2000)
    ap.add_argument("--baseline-points", type=int, default=100)
    ap.add_argument("--preset", default="chialvo-2012-dry")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)

    m = granmix.presets.get(args.preset)
    rng = np.random.default_rng(2026)
    p_star = 10.0 ** rng.uniform(-6.0, -3.0, args.points)
    inertial = 10.0 ** rng.uniform(-4.0, -1.0, args.points)
    steady_shear_at_pressure_star(m, p_star[:10], inertial_number=inertial[:10])  # warm-up
    times = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        res = steady_shear_at_pressure_star(m, p_star, inertial_number=inertial)
        times.append(time.perf_counter() - t0)
    fast = args.points / np.median(times)

    k = args.baseline_points
    p = p_star[:k] * m.stress_scale
    rate = inertial[:k] * np.sqrt(p / m.rho_p) / m.d
    t0 = time.perf_counter()
    ref = [
        brentq(lambda nu: float(steady_shear(m, nu, g).sigma_g) - pp, 0.2, NU_MAX, xtol=1e-15, rtol=1e-15)
        for pp, g in zip(p, rate)
    ]
    slow = k / (time.perf_counter() - t0)
    err = float(np.max(np.abs(res.nu[:k] - np.array(ref))))
    print(
        f"vectorised: {args.points} points, median of {args.repeat}: {np.median(times):.3f} s -> {fast:,.0f} points/s"
    )
    print(f"brentq per point: {k} points -> {slow:,.0f} points/s")
    print(f"speed-up: {fast / slow:.0f}x; largest |nu - nu_brentq| = {err:.1e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
