"""The measured time series of each finished point, kept compressed beside its result.

A point's ``work/`` folder (checkpoints, snapshots, series) is machine-local and is not committed,
so a fresh clone cannot reduce a point again when the error rule changes: it would have to run
LAMMPS again. The series are small once merged and compressed (about 50 kB a point), so each
finished point's merged series is kept in ``<campaign>/series/<key>.txt.xz``, which is committed
with the result. :func:`granmix.dem.runner.rereduce_campaign` reads it when ``work/`` is gone.

The file is text, compressed with ``xz`` (the standard library's ``lzma``)::

    # granmix series archive 1
    # GRANMIX_DONE steps=... block=... dt=... L=...      (the run's own end line)
    # step c_ptens[4] ...                                (the series' columns)
    <rows, every value written with 17 significant digits, so read back bit for bit>

The contact snapshots are not kept (several MB a point): the overlap statistics stay those the
run reduced.
"""

from __future__ import annotations

import io
import lzma
import os
from pathlib import Path

import numpy as np

from granmix._errors import GranmixError

__all__ = [
    "ARCHIVE_FORMAT",
    "archive_path",
    "write_series_archive",
    "read_series_archive",
    "archive_campaign",
    "check_series_matches_result",
]

#: the first line of every archive; another first line is not ours
ARCHIVE_FORMAT = "# granmix series archive 1"


def archive_path(folder: str | Path, key: str) -> Path:
    """Where the series of point ``key`` of campaign ``folder`` is kept."""
    return Path(folder) / "series" / f"{key}.txt.xz"


def write_series_archive(
    path: str | Path, done_line: str, columns: list[str], series: np.ndarray, *, replace_ours: bool = False
) -> bool:
    """Write one point's merged series to ``path`` (atomically); ``False`` if a file is already there.

    An existing file is kept: a finished point's series does not change. With ``replace_ours`` (a point
    run again, after its result was lost), an archive granmix wrote is replaced; a file granmix did not
    write never is (``GranmixError``).
    """
    path = Path(path)
    if path.exists():
        if not replace_ours:
            return False
        read_series_archive(path)  # refuses a file that is not one of ours
    done_line = done_line.strip()
    if not done_line.startswith("GRANMIX_DONE"):
        raise GranmixError(f"{path}: the end line must be the run's GRANMIX_DONE line, got {done_line[:40]!r}")
    series = np.asarray(series, dtype=float)
    if series.ndim != 2 or series.shape[1] != len(columns) or not len(series):
        raise GranmixError(f"{path}: series of shape {series.shape} does not match {len(columns)} columns")
    buf = io.StringIO()
    buf.write(f"{ARCHIVE_FORMAT}\n# {done_line.strip()}\n# {' '.join(columns)}\n")
    np.savetxt(buf, series, fmt="%.17g")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    try:
        with lzma.open(tmp, "wt", preset=6) as fh:
            fh.write(buf.getvalue())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return True


def read_series_archive(path: str | Path) -> tuple[dict, list[str], np.ndarray]:
    """``(end-line fields, columns, series)`` of an archive; ``GranmixError`` naming the file and line."""
    path = Path(path)
    try:
        with lzma.open(path, "rt") as fh:
            lines = fh.read().splitlines()
    except (OSError, EOFError, lzma.LZMAError, UnicodeDecodeError) as exc:
        raise GranmixError(f"{path}: not a readable xz file ({exc})") from None
    if len(lines) < 4 or lines[0] != ARCHIVE_FORMAT:
        raise GranmixError(f"{path}:1: not a granmix series archive (first line {lines[0][:40] if lines else ''!r})")
    if not lines[1].startswith("# GRANMIX_DONE"):
        raise GranmixError(f"{path}:2: no GRANMIX_DONE line")
    try:
        meta = dict(kv.split("=", 1) for kv in lines[1][2:].split()[1:])
    except ValueError:
        raise GranmixError(f"{path}:2: malformed GRANMIX_DONE fields {lines[1][:60]!r}") from None
    columns = lines[2][2:].split()
    rows = []
    for lineno, ln in enumerate(lines[3:], start=4):
        try:
            vals = [float(v) for v in ln.split()]
        except ValueError:
            raise GranmixError(f"{path}:{lineno}: not a number in {ln[:60]!r}") from None
        if len(vals) != len(columns):
            raise GranmixError(f"{path}:{lineno}: {len(vals)} values, the header has {len(columns)} columns")
        rows.append(vals)
    return meta, columns, np.array(rows)


def check_series_matches_result(res: dict, done_line: str, columns: list[str], series: np.ndarray, where: str) -> None:
    """``GranmixError`` unless ``series`` is the one ``res`` was reduced from: its row count is the run's
    steps over its block, and its mean of ``tau*`` is the result's (the mean does not depend on the error
    rule, so a result reduced again still matches).
    """
    from .protocols import StatePoint
    from .reduce import reduce_series

    meta = dict(kv.split("=", 1) for kv in done_line.split()[1:])
    expected = int(meta["steps"]) // int(meta["block"])
    if series.shape[0] != expected:
        raise GranmixError(f"{where}: {series.shape[0]} block rows, the run measured {expected}")
    pt = StatePoint(**res["point"])
    red = reduce_series(columns, series, 1.0 / (int(meta["block"]) * float(meta["dt"]) * pt.shear_rate_star))
    if not np.isclose(red["tau_star"], res["tau_star"], rtol=1e-12, atol=0.0):
        raise GranmixError(
            f"{where}: the series' mean tau* {red['tau_star']:.6g} is not the result's {res['tau_star']:.6g}: "
            "not the series of this result"
        )


def archive_campaign(folder: str | Path) -> dict:
    """Keep the series of every finished point of ``folder`` whose ``work/`` still holds it.

    Returns ``{"written": [...], "kept": [...], "no_series": [...]}`` (point keys): written now,
    archived before, and finished points whose series this machine no longer has (or never had: a
    point run elsewhere). Only this folder's own points are archived, not its re-run's.
    """
    from .logs import merged_series
    from .plan import campaign_status

    out: dict[str, list[str]] = {"written": [], "kept": [], "no_series": []}
    for res in campaign_status(folder, follow_rerun=False)["done"]:
        key = res["key"]
        dest = archive_path(folder, key)
        if dest.exists():
            out["kept"].append(key)
            continue
        work = Path(folder) / "work" / key
        done = [
            ln
            for f in sorted(work.glob("log*.lammps"))
            for ln in f.read_text(errors="replace").splitlines()
            if ln.startswith("GRANMIX_DONE")
        ]
        try:
            cols, arr = merged_series(work) if done else (None, None)
        except GranmixError:
            cols = None
        if cols is None or arr is None:
            out["no_series"].append(key)
            continue
        check_series_matches_result(res, done[-1], cols, arr, where=str(work))
        write_series_archive(dest, done[-1], cols, arr)
        out["written"].append(key)
    return out
