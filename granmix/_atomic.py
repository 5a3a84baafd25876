"""Atomic replacement of an output folder (shared by data, fitting and reports).

Every folder granmix writes carries a marker file, :data:`MARKER`, naming what wrote it. An
existing output is replaced only if it carries that marker (or the caller passes
``force=True``): a folder the program did not write is never deleted. The swap is two renames,
and the old copy is kept, under a hidden sibling name, until the new one is in place; if the
second rename fails the old copy is moved back. A crash between the two renames leaves the old
copy beside the output path, never nothing.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

from granmix._errors import GranmixError

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["MARKER", "OutputExistsError", "replace_folder", "is_granmix_output", "temporary_sibling"]

#: the marker file of every folder granmix writes
MARKER = ".granmix-output"


class OutputExistsError(GranmixError):
    """An output path exists and was not written by granmix: it is not replaced."""


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` exists (one we may not signal counts as alive)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def temporary_sibling(out: Path) -> Path:
    """A new private folder beside ``out`` to write into, named ``.<name>.tmp-<pid>-<random>``.

    Leftovers of killed writers (their pid no longer runs) are removed first: a folder only
    granmix makes, under a name only granmix uses, and only once its writer is gone.
    """
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    prefix = f".{out.name}.tmp-"
    for stale in out.parent.glob(f"{glob_escape(prefix)}*"):
        try:
            pid = int(stale.name[len(prefix) :].split("-", 1)[0])
        except ValueError:
            continue
        if stale.is_dir() and pid != os.getpid() and not pid_alive(pid):
            shutil.rmtree(stale, ignore_errors=True)
    return Path(tempfile.mkdtemp(dir=out.parent, prefix=f"{prefix}{os.getpid()}-"))


def glob_escape(text: str) -> str:
    import glob

    return glob.escape(text)


def is_granmix_output(folder: Path) -> bool:
    return (Path(folder) / MARKER).is_file()


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def marker_of(folder: Path) -> dict | None:
    """The marker granmix wrote in ``folder`` (its ``kind`` and ``files``), or ``None``."""
    try:
        doc = json.loads((Path(folder) / MARKER).read_text())
    except (OSError, ValueError, UnicodeDecodeError):
        return None
    return doc if isinstance(doc, dict) else None


def check_output(out: Path, kind: str, *, force: bool = False, reading: tuple = (), protected: tuple = ()) -> None:
    """Refuse, before any work, an output folder granmix must not replace; nothing is changed.

    ``out`` may not be (or be inside, or contain) a folder the command reads (``reading``): a report
    written over its results destroys what it renders. An existing ``out`` must be granmix's own
    output (its marker) of the same ``kind`` (a calibration does not replace a dataset), holding
    no file granmix did not write there (a user's notes inside a results folder are not deleted
    with it). ``force`` overrides the last three, never the first. Nor does it a folder inside one of
    ``protected`` (the shipped datasets: a command's output is never written into the package).
    """
    out = Path(out).resolve()
    for p in protected:
        p = Path(p).resolve()
        if out == p or p in out.parents:
            raise OutputExistsError(f"{out}: inside {p}, granmix's shipped data; write your output elsewhere")
    for r in reading:
        r = Path(r).resolve()
        if out == r or r in out.parents or out in r.parents:
            raise OutputExistsError(
                f"{out}: the output would replace {r}, which this command reads; choose another output"
            )
    if force or not out.exists():
        return
    if not out.is_dir():
        raise OutputExistsError(f"{out}: exists and is not a folder; choose another output path")
    mark = marker_of(out)
    if mark is None:
        raise OutputExistsError(
            f"{out}: the folder exists and was not written by granmix (it has no {MARKER}); "
            "nothing was changed. Choose another output path, or pass --force to replace it"
        )
    if mark.get("kind") not in (None, kind):
        raise OutputExistsError(
            f"{out}: the folder holds granmix's {mark.get('kind')}, not a {kind}; nothing was changed. Choose another "
            "output path, or pass --force to replace it"
        )
    known = set(mark.get("files") or []) | {MARKER}
    foreign = sorted(
        str(p.relative_to(out)) for p in out.rglob("*") if p.is_file() and str(p.relative_to(out)) not in known
    )
    if foreign and mark.get("files") is not None:
        shown = ", ".join(foreign[:5]) + (f" and {len(foreign) - 5} more" if len(foreign) > 5 else "")
        raise OutputExistsError(
            f"{out}: holds files granmix did not write there ({shown}); nothing was changed. Move them, choose "
            "another output path, or pass --force to replace the folder with them"
        )


def write_into_own_folder(folder: Path, kind: str, files: dict) -> None:
    """Write ``files`` (name -> text) atomically into ``folder``, granmix's own output of ``kind``, and
    record them in its marker, so that the folder stays wholly granmix's.

    ``OutputExistsError`` (nothing written) if the folder has no marker, holds another kind, or one of
    the names is a file granmix did not write there.
    """
    folder = Path(folder)
    mark = marker_of(folder)
    if mark is None or mark.get("kind") not in (None, kind):
        what = "was not written by granmix" if mark is None else f"holds granmix's {mark.get('kind')}"
        raise OutputExistsError(f"{folder}: {what}, not its {kind}; nothing was written into it")
    known = set(mark.get("files") or [])
    for name in files:
        if (folder / name).exists() and name not in known and mark.get("files") is not None:
            raise OutputExistsError(f"{folder / name}: a file granmix did not write there; nothing was written")
    for name, text in files.items():
        write_text_atomic(folder / name, text)
    if mark.get("files") is not None:
        mark["files"] = sorted(known | set(files))
        write_text_atomic(folder / MARKER, json.dumps(mark, indent=1) + "\n")


def replace_folder(tmp: Path, out: Path, *, kind: str = "output", force: bool = False, reading: tuple = ()) -> None:
    """Move the finished folder ``tmp`` to ``out``; an existing ``out`` must be granmix's own.

    Writes the marker into ``tmp`` first (with ``kind`` and the files written), gives ``tmp`` the
    permissions of a folder made normally (``mkdtemp`` makes it private), then swaps by renames.
    Raises :class:`OutputExistsError` (the message says what to do) if ``out`` exists, is not
    granmix's output and ``force`` is false, or if ``out`` is a file.
    """
    tmp, out = Path(tmp), Path(out)
    files = sorted(str(p.relative_to(tmp)) for p in tmp.rglob("*") if p.is_file())
    from granmix import __version__

    (tmp / MARKER).write_text(
        json.dumps({"kind": kind, "written_by": f"granmix {__version__}", "files": files}, indent=1) + "\n"
    )
    os.chmod(tmp, 0o777 & ~_umask())
    if out.is_symlink() or (out.exists() and not out.is_dir()):
        raise OutputExistsError(f"{out}: exists and is not a folder; choose another output path")
    check_output(out, kind, force=force, reading=reading)
    if not out.exists():
        os.replace(tmp, out)
        return
    old = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.old-"))
    os.rmdir(old)
    os.replace(out, old)
    try:
        os.replace(tmp, out)
    except BaseException:
        os.replace(old, out)
        raise
    shutil.rmtree(old, ignore_errors=True)


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder, synced, then a rename:
    a reader, or a run killed at any moment, sees the old file or the new one, never half of one.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json_atomic(path: str | Path, obj: object) -> None:
    """:func:`write_text_atomic` of ``obj`` as indented JSON with sorted keys (the folder is made if needed)."""
    import json

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, json.dumps(obj, indent=1, sort_keys=True))


def write_csv_atomic(frame: pd.DataFrame, path: str | Path) -> None:
    """:func:`write_text_atomic` of a pandas ``DataFrame`` as CSV without its index."""
    write_text_atomic(path, frame.to_csv(index=False))
