"""Report rendering time (issue 16): all figures drawn in one process per core, against one process.

Run: ``python benchmarks/bench_report.py [RESULTS]``. Without RESULTS it first makes a short
calibration of the default config (300 steps, not converged: the figures are what is timed). The
report is written twice into a temporary folder, with ``jobs=1`` (the baseline: every figure drawn
in this process, the former behaviour) and with the default (one drawing process per core), and
the two PNG sets are checked to be byte-identical. On a busy machine (a DEM campaign on every
core) the parallel drawing has nothing to gain: run it on an idle one.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path


def main(argv=None) -> int:
    from granmix.fitting import calibrate
    from granmix.reports.report import make_report

    argv = sys.argv[1:] if argv is None else argv
    tmp = Path(tempfile.mkdtemp(prefix="granmix-bench-report-"))
    results = (
        Path(argv[0])
        if argv
        else calibrate(None, tmp / "results", progress=False, overrides={"steps": 300, "until_converged": False})
    )
    t0 = time.perf_counter()
    make_report(results, tmp / "serial", jobs=1)
    t_serial = time.perf_counter() - t0
    t0 = time.perf_counter()
    make_report(results, tmp / "parallel")
    t_par = time.perf_counter() - t0
    figs = sorted((tmp / "serial" / "figures").glob("*.png"))
    same = all(f.read_bytes() == (tmp / "parallel" / "figures" / f.name).read_bytes() for f in figs)
    print(f"{len(figs)} figures; {os.cpu_count()} cores")
    print(f"report, figures drawn in one process (baseline): {t_serial:.1f} s")
    print(f"report, one drawing process per core          : {t_par:.1f} s")
    print(f"speed-up {t_serial / t_par:.2f}x; PNGs identical: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
