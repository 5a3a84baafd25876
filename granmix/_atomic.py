"""Atomic replacement of an output folder (shared by data, fitting and reports).

Every folder granmix writes carries a marker file, :data:`MARKER`, naming what wrote it. An
existing output is replaced only if it carries that marker (or the caller passes
``force=True``, which then keeps the files granmix did not write): a folder the program did not
write is never deleted, with or without ``force``. The swap is two renames,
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

__all__ = [
    "MARKER",
    "FORCE_HELP",
    "OutputExistsError",
    "replace_folder",
    "is_granmix_output",
    "temporary_sibling",
    "package_folder",
    "check_output",
    "check_output_location",
]

#: the marker file of every folder granmix writes
MARKER = ".granmix-output"

#: what ``--force`` does, for every command's help
FORCE_HELP = (
    "replace granmix's own output there even where you added files to it (yours are kept); a folder granmix did "
    "not write is never replaced"
)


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


def package_folder() -> Path:
    """The installed ``granmix`` package: no command writes its output into it."""
    return Path(__file__).resolve().parent


def _foreign_files(out: Path, mark: dict) -> list[str]:
    known = set(mark.get("files") or []) | {MARKER}
    return sorted(
        str(p.relative_to(out))
        for p in out.rglob("*")
        if (p.is_file() or p.is_symlink()) and str(p.relative_to(out)) not in known
    )


def check_output_location(out: Path, *, reading: tuple = (), protected: tuple = ()) -> Path:
    """Refuse an output path inside one of ``protected`` or overlapping a path the command reads; returns it resolved.

    The part of :func:`check_output` that also holds for a folder of outputs (``import-table --out``
    writes one dataset folder per block into it, each checked by :func:`check_output`).
    """
    out = Path(out).resolve()
    for p in protected:
        p = Path(p).resolve()
        if out == p or p in out.parents:
            raise OutputExistsError(
                f"{out}: inside {p}, granmix's installed package (its code and shipped data); write your output "
                "elsewhere"
            )
    for r in reading:
        r = Path(r).resolve()
        if out == r or r in out.parents or out in r.parents:
            raise OutputExistsError(
                f"{out}: the output would replace {r}, which this command reads; choose another output"
            )
    return out


def check_output(out: Path, kind: str, *, force: bool = False, reading: tuple = (), protected: tuple = ()) -> None:
    """Refuse, before any work, an output folder granmix must not replace; nothing is changed.

    The rules, by construction (``--force`` never deletes or overwrites what granmix did not write):

    * ``out`` may not be (or be inside, or contain) a folder the command reads (``reading``), nor
      lie inside one of ``protected`` (the installed package, with its shipped datasets);
    * ``out`` may be missing, or an empty folder;
    * otherwise it must be a real folder (not a symlink) carrying granmix's marker of the same
      ``kind``, with the list of the files granmix wrote there. A folder without the marker (a
      repository, a home folder, ``docs/``), or with another kind's, is refused with or without
      ``force``;
    * files in it that granmix did not write (a user's notes in a results folder) are refused
      without ``force``; with ``force`` the replacement keeps them as they are
      (:func:`replace_folder` carries them over) and replaces only granmix's own files. A legacy
      marker without a file list is replaced only with ``force``.
    """
    out_given = Path(out)
    out = check_output_location(out_given, reading=reading, protected=protected)
    if out_given.is_symlink():
        raise OutputExistsError(f"{out_given}: is a symbolic link (to {out}); granmix writes only into real folders")
    if not out.exists():
        return
    if not out.is_dir():
        raise OutputExistsError(f"{out}: exists and is not a folder; choose another output path")
    if not any(out.iterdir()):
        return
    mark = marker_of(out)
    if mark is None:
        first = sorted(p.name for p in out.iterdir())[0]
        raise OutputExistsError(
            f"{out}: the folder exists and was not written by granmix (no {MARKER}; it holds {first!r} among "
            "others); nothing was changed, with or without --force. Choose a new or empty output folder"
        )
    if mark.get("kind") not in (None, kind):
        raise OutputExistsError(
            f"{out}: the folder holds granmix's {mark.get('kind')}, not a {kind}; nothing was changed, with or "
            "without --force. Choose another output folder"
        )
    if mark.get("files") is None:
        if not force:
            raise OutputExistsError(
                f"{out}: granmix's older output without a list of its files; nothing was changed. Pass --force to "
                "replace it, or choose another output folder"
            )
        return
    foreign = _foreign_files(out, mark)
    if foreign and not force:
        shown = ", ".join(foreign[:5]) + (f" and {len(foreign) - 5} more" if len(foreign) > 5 else "")
        raise OutputExistsError(
            f"{out}: holds files granmix did not write there ({shown}); nothing was changed. Move them, choose "
            "another output folder, or pass --force to replace granmix's own files and keep these"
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
    mark = marker_of(out)
    if mark is not None and mark.get("files") is not None:  # --force: the user's files stay as they are
        keep = _foreign_files(out, mark)
        clash = [name for name in keep if (tmp / name).exists() or (tmp / name).is_symlink()]
        if clash:
            raise OutputExistsError(
                f"{out / clash[0]}: a file granmix did not write, where the new {kind} has one of that name; "
                "nothing was changed. Move it, or choose another output folder"
            )
        for name in keep:
            (tmp / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(out / name, tmp / name, follow_symlinks=False)
    elif any(out.iterdir()) and mark is None:  # an empty folder is the only unmarked one replaced
        raise OutputExistsError(f"{out}: was not written by granmix; nothing was changed")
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
