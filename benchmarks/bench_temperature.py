"""Benchmark: vectorised solver + full stress decomposition vs a per-point brentq loop.

Run: ``python benchmarks/bench_temperature.py [--points 1000000] [--baseline-points 3000] [--record]``.
Prints points per second for both and their ratio (target: >= 100 on one core).
The baseline is timed on a subset and reported per point (a full million
``brentq`` calls would take most of a quarter of an hour). ``--record`` keeps the numbers in
``benchmarks/results/bench_temperature.json``, which the README's sentence is written from.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import granmix
from granmix.model.scalar_reference import reference_point


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--baseline-points", type=int, default=3000)
    ap.add_argument("--preset", default="ness-sun-2015")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--record", action="store_true", help="keep the numbers in benchmarks/results/")
    args = ap.parse_args(argv)

    m = granmix.presets.get(args.preset)
    rng = np.random.default_rng(2026)
    nu = rng.uniform(0.01, 0.74, args.points)
    rate_star = 10.0 ** rng.uniform(-12.0, 2.0, args.points)

    granmix.steady_shear_star(m, nu, rate_star)  # warm-up: first-touch page faults of the allocator
    times = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        res = granmix.steady_shear_star(m, nu, rate_star)
        _ = (res.tau, res.sigma_g, res.tau_star)
        times.append(time.perf_counter() - t0)
    fast = args.points / np.median(times)

    k = args.baseline_points
    rates = rate_star[:k] * m.rate_scale
    t0 = time.perf_counter()
    ref = [reference_point(m, a, b) for a, b in zip(nu[:k], rates)]
    slow = k / (time.perf_counter() - t0)
    err = np.max(np.abs(res.T[:k] / np.array([r["T"] for r in ref]) - 1.0))

    print(f"threads: OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')} (numpy ufuncs run on one core)")
    print(
        f"vectorised: {args.points} points, median of {args.repeat}: {np.median(times):.3f} s "
        f"(min {min(times):.3f} s) -> {fast:,.0f} points/s"
    )
    print(f"brentq loop: {k} points: {k / slow:.3f} s -> {slow:,.0f} points/s")
    print(f"speed-up: {fast / slow:.0f}x (target >= 100x)")
    print(f"max relative difference in T over the baseline points: {err:.2e}")
    if args.record:
        from _record import write_record

        write_record(
            "bench_temperature",
            {
                "points": args.points,
                "baseline_points": k,
                "preset": args.preset,
                "vectorised_points_per_s": fast,
                "brentq_points_per_s": slow,
                "speed_up": fast / slow,
                "target_speed_up": 100,
                "max_relative_difference_T": float(err),
            },
            argv,
        )
    return 0 if fast / slow >= 100 else 1


if __name__ == "__main__":
    raise SystemExit(main())
