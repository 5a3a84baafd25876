"""A point's lock: one runner per point, and a lock whose runner is gone (or whose pid was reused) is stale."""

from __future__ import annotations

import os
import time
from pathlib import Path

from granmix._atomic import pid_alive

__all__ = ["acquire", "lock_holder_alive"]


def _start_time(pid: int):
    """The start time of process ``pid`` (clock ticks since boot, Linux ``/proc``), or ``None``."""
    try:
        return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[19])
    except (OSError, IndexError, ValueError):
        return None


def _is_zombie(pid: int) -> bool:
    """Whether ``pid`` has exited and waits to be reaped (state Z or X in Linux ``/proc``)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] in ("Z", "X")
    except (OSError, IndexError):
        return False


def lock_holder_alive(lock: Path) -> bool:
    """Whether the runner named in ``lock`` (``pid start_time``) still runs.

    A pid whose process started at another time is a reused pid: the lock is stale. An empty or
    unreadable lock is stale once it is older than 10 s (a runner writes its pid right after
    creating the file).
    """
    try:
        text = lock.read_text().split()
    except FileNotFoundError:
        return False
    try:
        pid = int(text[0])
        start = int(text[1]) if len(text) > 1 else None
    except (IndexError, ValueError):
        try:
            return time.time() - lock.stat().st_mtime < 10.0
        except FileNotFoundError:
            return False
    if not pid_alive(pid) or _is_zombie(pid):  # a killed runner's worker not yet reaped holds nothing
        return False
    now = _start_time(pid)
    return start is None or now is None or now == start


def acquire(work: Path) -> Path | None:
    """Create ``work/.lock`` with our pid and start time, atomically; ``None`` if a live runner holds it."""
    lock = work / ".lock"
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            if lock_holder_alive(lock):
                return None
            lock.unlink(missing_ok=True)  # stale: its runner is gone (or the pid was reused)
            continue
        with os.fdopen(fd, "w") as fh:
            fh.write(f"{os.getpid()} {_start_time(os.getpid()) or ''}".strip())
        return lock
    return None
