"""A benchmark's measurement, kept as a file: the README's benchmark sentences are written from it.

``python benchmarks/bench_X.py --record`` writes ``benchmarks/results/bench_X.json`` (atomically)
with the numbers, the date, the machine's core count and its load when the run began (a DEM
campaign running beside a benchmark slows both of the ways it compares, not always equally), and
the command that measured them. ``granmix.reports.readings.benchmarks`` turns the files into the README's
sentences; ``tests/test_docs_readings.py`` checks that the README says what the files hold.
"""

from __future__ import annotations

import datetime
import json
import os
import platform
import sys
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results"


def machine() -> dict:
    """Where and when: the date, the cores, the load average over the last minute, Python and numpy."""
    import numpy as np

    return {
        "date": datetime.date.today().isoformat(),
        "cores": os.cpu_count(),
        "load_average_1min": round(os.getloadavg()[0], 2),
        "python": platform.python_version(),
        "numpy": np.__version__,
    }


def write_record(name: str, numbers: dict, argv: list[str] | None = None) -> Path:
    """Write ``RESULTS/name.json``: ``numbers`` with :func:`machine` and the command line."""
    argv = sys.argv[1:] if argv is None else argv
    record = {
        "benchmark": name,
        "command": " ".join(["python", f"benchmarks/{name}.py", *[a for a in argv if a != "--record"]]),
        "machine": machine(),
        "results": numbers,
    }
    RESULTS.mkdir(exist_ok=True)
    out = RESULTS / f"{name}.json"
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(json.dumps(record, indent=1) + "\n")
    os.replace(tmp, out)
    print(f"recorded in {out}")
    return out
