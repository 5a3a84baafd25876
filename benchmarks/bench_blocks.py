"""Benchmark: sampling independent blocks apart against one ensemble of all the parameters.

Run: ``python benchmarks/bench_blocks.py``. For the default and the ``friction`` configs, on the
shipped data, the same posterior is sampled for the same number of steps both ways
(``blocks="joint"`` is the baseline, in the same run). Printed per way: wall time, the largest
integrated autocorrelation time, and the effective sample size per second of the worst-mixing
parameter (``walkers x steps / tau_max / seconds``). Target: blocks give at least twice the
baseline's effective samples per second on both configs. ``--record`` keeps the numbers in
``benchmarks/results/bench_blocks.json``, which the README's sentence is written from.
"""

import sys
import time
import warnings

import numpy as np

from granmix.fitting import fit_least_squares, load_config, problem_from_config, sample_posterior

STEPS = 20000


def _run(problem, lsq, blocks, walkers, seed):
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a fixed length, not run to convergence
        post = sample_posterior(
            problem,
            lsq.best,
            lsq.stderr,
            walkers=walkers,
            steps=STEPS,
            until_converged=False,
            seed=seed,
            progress=False,
            blocks=blocks,
        )
    seconds = time.perf_counter() - t0
    tau = float(np.max(post.tau))
    return seconds, tau, walkers * STEPS / tau / seconds


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ok = True
    record = {"steps": STEPS, "target_gain": 2.0, "configs": {}}
    for name in ("default", "friction"):
        cfg = load_config(name)
        problem = problem_from_config(cfg).check(sampling=True).prepare()
        lsq = fit_least_squares(problem)
        samp = cfg["sampling"]
        res = {b: _run(problem, lsq, b, samp["walkers"], samp["seed"]) for b in ("joint", "independent")}
        n_blocks = len(problem.independent_blocks())
        for b, (sec, tau, ess) in res.items():
            print(f"{name:9s} {b:12s}: {sec:6.1f} s, max tau {tau:6.1f} steps, {ess:8.1f} effective samples / s")
        gain = res["independent"][2] / res["joint"][2]
        print(f"{name:9s} {n_blocks} blocks apart: {gain:.1f}x the effective samples per second (target >= 2)")
        ok = ok and gain >= 2.0
        record["configs"][name] = {
            "walkers": samp["walkers"],
            "blocks_apart": n_blocks,
            **{
                b: {"seconds": sec, "max_tau_steps": tau, "effective_samples_per_s": ess}
                for b, (sec, tau, ess) in res.items()
            },
            "gain": gain,
        }
    if "--record" in argv:
        from _record import write_record

        write_record("bench_blocks", record, argv)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
