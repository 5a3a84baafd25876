"""Starting LAMMPS: the binary, its version, MPI launchers, and a child that dies with its parent."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
from functools import partial
from pathlib import Path

from granmix._errors import GranmixError

from .plan import (
    write_text_atomic,
)

__all__ = [
    "LammpsNotFound",
    "lammps_binary",
    "lammps_version",
    "lammps_patch",
    "refuse_uncorrected_lammps",
    "launch_command",
    "run_lammps",
    "die_with_parent",
    "INSTALL_HINT",
    "LAUNCHERS",
]


INSTALL_HINT = (
    "install LAMMPS with: apt-get update && apt-get install -y lammps liblammps-dev (Debian), "
    "then granmix dem install-lammps (the corrected lubrication)"
)


class LammpsNotFound(GranmixError, RuntimeError):
    """No LAMMPS binary: the message says how to install one (``apt-get install -y lammps``)."""

    pass


def lammps_binary(explicit: str | None = None) -> str:
    """The LAMMPS binary to run.

    ``explicit``, else ``$GRANMIX_LMP``, else the project's ``lmp_granmix`` for the current patch
    (:func:`granmix.dem.lammps_build.built_binary`, built by ``granmix dem install-lammps``), else
    ``lmp`` on the PATH (which cannot run the lubricated protocols of version 7).
    """
    from .lammps_build import built_binary

    built = built_binary()
    exe = (
        explicit
        or os.environ.get("GRANMIX_LMP")
        or (str(built) if built.is_file() else None)
        or shutil.which("lmp")
        or shutil.which("lmp_serial")
    )
    if not exe or not shutil.which(exe):
        raise LammpsNotFound(f"LAMMPS binary not found ({explicit or 'lmp'}); {INSTALL_HINT}")
    return exe


def lammps_patch(exe: str) -> str | None:
    """The lubrication patch ``exe`` was built with (``lubricate/poly/sheared <id>``), or None for a stock LAMMPS.

    ``lmp_granmix --granmix-patch`` prints it; a stock LAMMPS refuses the flag.
    """
    try:
        proc = subprocess.run([exe, "--granmix-patch"], capture_output=True, text=True, timeout=20, errors="replace")
    except (subprocess.TimeoutExpired, OSError):
        return None
    line = proc.stdout.strip()
    return line if proc.returncode == 0 and line.startswith("lubricate/poly/sheared ") else None


def refuse_uncorrected_lammps(exe: str) -> str:
    """Return ``exe``'s patch line, or raise a one-line error if it lacks the current sheared-lubrication patch."""
    from .lammps_build import BUILD_HINT, patch_id

    have = lammps_patch(exe)
    if have is None or have.split()[-1] != patch_id():
        what = "a stock LAMMPS" if have is None else f"built with patch {have.split()[-1]}"
        raise LammpsNotFound(
            f"{exe} is {what}: the lubricated decks of protocol version 7 need lmp_granmix with the "
            f"sheared-lubrication patch {patch_id()}; {BUILD_HINT}"
        )
    return have


def lammps_version(exe: str) -> str:
    """The version line LAMMPS prints (``LAMMPS 29 Sep 2021 - Update 2``), recorded with every result."""
    try:
        out = subprocess.run([exe, "-h"], capture_output=True, text=True, timeout=60, errors="replace").stdout
    except subprocess.TimeoutExpired:
        raise LammpsNotFound(f"{exe} -h did not answer within 60 s: not a working LAMMPS; {INSTALL_HINT}") from None
    except OSError as exc:
        raise LammpsNotFound(f"{exe} cannot be run ({exc.strerror}); {INSTALL_HINT}") from None
    for line in out.splitlines():
        if "Large-scale Atomic/Molecular" in line:
            return "LAMMPS " + line.split(" - ", 1)[1].strip()
    return "unknown"


#: how each MPI launcher is told the number of ranks; ``{n}`` is replaced (a custom template may be given)
LAUNCHERS = {"mpirun": "mpirun -np {n}", "mpiexec": "mpiexec -n {n}", "srun": "srun --ntasks {n}"}


def launch_command(cmd: list, ranks: int, launcher: str | None = None) -> list:
    """``cmd`` (the LAMMPS command line) under an MPI launcher with ``ranks`` ranks; ``cmd`` itself for one rank.

    ``launcher``: ``mpirun`` (the default, or ``$GRANMIX_LAUNCHER``), ``mpiexec``, ``srun`` (inside a
    SLURM allocation), or a template with ``{n}``, e.g. ``"mpirun -np {n} --bind-to core"``. Open MPI's
    ``mpirun`` refuses to run as root without ``--allow-run-as-root``, which is added for root only.
    """
    import shlex

    if isinstance(ranks, bool) or not isinstance(ranks, int) or ranks < 1:
        raise GranmixError(f"MPI ranks = {ranks!r}: a whole number from 1")
    if ranks == 1:
        return list(cmd)
    launcher = launcher or os.environ.get("GRANMIX_LAUNCHER") or "mpirun"
    template = LAUNCHERS.get(launcher, launcher)
    if "{n}" not in template:
        raise GranmixError(
            f"launcher {launcher!r}: not one of {', '.join(LAUNCHERS)}, nor a template with {{n}} for the rank count"
        )
    words = shlex.split(template.replace("{n}", str(ranks)))
    if words[0] == "mpirun" and hasattr(os, "geteuid") and os.geteuid() == 0 and "--allow-run-as-root" not in words:
        words.insert(1, "--allow-run-as-root")
    return words + list(cmd)


def run_lammps(cmd: list, work: Path, timeout_s: float) -> subprocess.CompletedProcess:
    """``subprocess.run(cmd, cwd=work, capture_output=True, text=True, timeout=timeout_s)`` that
    also keeps the child's pid in ``work/.lmp_pid`` while it runs, for ``granmix dem stop``.
    """
    pid_file = work / ".lmp_pid"
    # LAMMPS (or mpirun and its ranks) runs in a process group of its own, and gets SIGTERM if its
    # runner dies, however it dies (Linux PR_SET_PDEATHSIG): a killed runner leaves no orphan that
    # a second runner would then duplicate. A time limit kills the whole group.
    with subprocess.Popen(
        cmd,
        cwd=work,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=partial(die_with_parent, os.getpid(), signal.SIGKILL),
    ) as proc:
        write_text_atomic(pid_file, str(proc.pid))
        try:
            out, err = proc.communicate(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            _kill_group(proc.pid, signal.SIGKILL)
            proc.communicate()
            raise
        except BaseException:  # the runner is being stopped (SIGINT, SIGTERM as an exception): take LAMMPS along
            _kill_group(proc.pid, signal.SIGTERM)
            try:
                proc.communicate(timeout=KILL_GRACE_S)
            except subprocess.TimeoutExpired:  # a LAMMPS that ignores SIGTERM does not outlive its runner
                _kill_group(proc.pid, signal.SIGKILL)
                proc.communicate()
            raise
        finally:
            pid_file.unlink(missing_ok=True)
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)


def die_with_parent(parent_pid: int | None = None, sig: int = signal.SIGTERM) -> None:  # pragma: no cover
    """Ask the kernel to send this process ``sig`` when its parent dies (Linux; elsewhere nothing).

    Used for LAMMPS (between fork and exec, with SIGKILL: a LAMMPS that ignores SIGTERM must not
    outlive its runner, and LAMMPS writes nothing on SIGTERM that SIGKILL would lose, its
    checkpoints being written at segment ends) and for the pool's worker processes (their
    initializer, with SIGTERM, so that they take their LAMMPS along), so that a killed runner takes
    its workers, and they their LAMMPS, along. A parent that died before the request took effect
    is caught by comparing ``parent_pid``: then exit. Runs in the child.
    """
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, int(sig))  # PR_SET_PDEATHSIG = 1
    except Exception:
        return
    if parent_pid is not None and os.getppid() != parent_pid:
        os._exit(1)


#: seconds a LAMMPS gets to end after SIGTERM before SIGKILL follows
KILL_GRACE_S = 10.0


def _kill_group(pgid: int, sig) -> None:
    try:
        os.killpg(pgid, sig)
    except (ProcessLookupError, PermissionError):
        pass
