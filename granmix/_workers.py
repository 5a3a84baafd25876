"""Worker processes of granmix's own pools (figures, rheology fits): quiet on Ctrl-C, gone with their parent."""

from __future__ import annotations

import os
import signal

__all__ = ["quiet_pool_worker"]


def quiet_pool_worker(parent_pid: int) -> None:
    """A pool's initializer: leave Ctrl-C to the parent (which stops the pool and says so in one line), and
    end with the parent however it ends (Linux ``PR_SET_PDEATHSIG``), so that no orphan prints a
    ``BrokenPipeError`` into the terminal of a run that is over.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGTERM))  # PR_SET_PDEATHSIG = 1
    except Exception:  # not Linux: the worker ends when its task does
        return
    if os.getppid() != parent_pid:  # the parent died before the request took effect
        os._exit(1)
