"""Reading a point's work folder: segments done, the merged time series, the loop time from LAMMPS logs."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from granmix._errors import GranmixError

from .reduce import read_series

if TYPE_CHECKING:
    import numpy as np


__all__ = ["segments_done", "progress_text", "transient_segments_done", "point_progress", "merged_series", "loop_time"]


def segments_done(work: Path) -> int:
    """Largest k with ``restart.k`` (0 if none); segment k's series rows are written before it."""
    ks = [int(f.suffix[1:]) for f in work.glob("restart.*") if f.suffix[1:].isdigit()]
    return max(ks, default=0)


def progress_text(work: Path) -> str:
    """How far a point's work folder got, in words (the last measurement or transient segment)."""
    seg, tr = point_progress(work)
    return f"segment {seg}" if seg else (f"transient segment {tr}" if tr else "nothing (starts again)")


def transient_segments_done(work: Path) -> int:
    """Largest k with ``restart.t<k>`` (version 4 checkpoints of the transient; 0 if none)."""
    ks = [int(f.suffix[2:]) for f in work.glob("restart.t*") if f.suffix[2:].isdigit()]
    return max(ks, default=0)


def point_progress(work: Path) -> tuple:
    """``(measurement segments, transient segments)`` done: compares in the order of the run."""
    return segments_done(work), transient_segments_done(work)


def merged_series(work: Path) -> tuple[list[str] | None, np.ndarray]:
    """All ``series.k.txt`` in order; a later file's row replaces an earlier one of the same step.

    Runs made before the measurement was segmented wrote one ``series.txt``; it is used when the
    point's ``in.lmp`` writes that file.
    """
    import numpy as np

    single = (work / "in.lmp").exists() and "file series.txt" in (work / "in.lmp").read_text()
    files = (
        [work / "series.txt"] if single else sorted(work.glob("series.*.txt"), key=lambda f: int(f.name.split(".")[1]))
    )
    if not files:
        raise GranmixError(f"{work}: no measurement series written (the run did not reach the measurement)")
    rows, cols = {}, None
    for f in files:
        try:
            c, arr = read_series(f)
        except ValueError:
            continue  # a file cut by a stop before its first row
        cols = c
        for r in arr:
            rows[int(r[0])] = r
    # a block of one step (gammadot* above about 0.45) makes fix ave/time write a row at the measurement's
    # first step, 0, before anything was measured: it is not a block of the measurement
    rows.pop(0, None)
    if not rows:
        raise GranmixError(f"{work}: the measurement series hold no rows")
    return cols, np.array([rows[k] for k in sorted(rows)])


def loop_time(work: Path) -> float:
    """Sum of LAMMPS 'Loop time' over every log of the point (all runs, resumed ones included)."""
    total = 0.0
    for f in work.glob("log*.lammps"):
        for ln in f.read_text(errors="replace").splitlines():
            if ln.startswith("Loop time of "):
                total += float(ln.split()[3])
    return total
