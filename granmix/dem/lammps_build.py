"""Building ``lmp_granmix``: the installed LAMMPS library with a corrected sheared lubrication.

LAMMPS's COLLOID lubrication styles add the spin of the streaming flow of a sheared box to every
particle's spin as ``0.5 * h_rate[5]``; ``h_rate[5]`` is the tilt rate ``gammadot * L_y``, a velocity,
so the fluid turns ``L_y`` times too fast (``docs/lammps-lubricate-shear.md``). granmix does not ship
LAMMPS code. :func:`build_lmp_granmix` fetches the Debian source package of the LAMMPS that is
installed (``liblammps-dev``, 29 Sep 2021 - Update 2), checks its sha256 against the one Debian's
``.dsc`` states, copies ``pair_lubricate_poly.cpp`` under a new name, applies the project's
``lubricate-shear.patch`` to it, and compiles it with the project's driver ``lmp_granmix.cpp``
against ``liblammps``. The result is a LAMMPS executable with one more pair style,
``lubricate/poly/sheared``, which the lubricated protocols of version 7 name in their decks.

Nothing is written inside the repository: the source archive and the build live under
:func:`lammps_home` (``$GRANMIX_LAMMPS_HOME``, else ``~/.cache/granmix/lammps``), each file written
whole or not at all.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import tarfile
import tempfile
import urllib.request
from collections.abc import Callable
from pathlib import Path

from granmix._errors import GranmixError

__all__ = [
    "SHEARED_STYLE",
    "DEBIAN_SOURCE",
    "patch_id",
    "lammps_home",
    "built_binary",
    "build_lmp_granmix",
    "BUILD_HINT",
]

#: the pair style the driver adds (the corrected copy of ``lubricate/poly``)
SHEARED_STYLE = "lubricate/poly/sheared"

#: the Debian source package of the installed LAMMPS: its original archive and the sha256 that
#: Debian's ``lammps_20220106.git7586adbb6a+ds1-2.dsc`` states for it
DEBIAN_SOURCE: dict[str, str] = {
    "version": "20220106.git7586adbb6a+ds1",
    "lammps_version": "LAMMPS 29 Sep 2021 - Update 2",
    "url": "http://deb.debian.org/debian/pool/main/l/lammps/lammps_20220106.git7586adbb6a+ds1.orig.tar.xz",
    "sha256": "65146c615ad24d8b8bc64f4e05e86226a7f1fdb45c0b5ea9416562b9f3863082",
    "size_bytes": "80348740",
}

BUILD_HINT = "build it with: granmix dem install-lammps (needs Debian's lammps and liblammps-dev, and mpicxx)"

_HERE = Path(__file__).with_name("lammps_patch")
_PATCH = _HERE / "lubricate-shear.patch"
_DRIVER = _HERE / "lmp_granmix.cpp"
_POLY = "src/COLLOID/pair_lubricate_poly"


def patch_id() -> str:
    """The first 16 hex digits of the sha256 of the patch and the driver: names a build and its results."""
    h = hashlib.sha256()
    for f in (_PATCH, _DRIVER):
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def lammps_home() -> Path:
    """Where the source archive and the builds are kept (``$GRANMIX_LAMMPS_HOME`` or ``~/.cache/granmix/lammps``)."""
    env = os.environ.get("GRANMIX_LAMMPS_HOME")
    return Path(env).expanduser() if env else Path.home() / ".cache" / "granmix" / "lammps"


def built_binary() -> Path:
    """The path of ``lmp_granmix`` for the current patch (it may not exist yet)."""
    return lammps_home() / patch_id() / "lmp_granmix"


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _source_archive(home: Path, log: Callable[[str], object]) -> Path:
    """The Debian source archive, downloaded once (to ``<name>.part``, renamed when its hash matches)."""
    archive = home / Path(DEBIAN_SOURCE["url"]).name
    if archive.is_file() and _sha256(archive) == DEBIAN_SOURCE["sha256"]:
        return archive
    home.mkdir(parents=True, exist_ok=True)
    part = archive.with_suffix(archive.suffix + ".part")
    log(f"downloading {DEBIAN_SOURCE['url']} ({int(DEBIAN_SOURCE['size_bytes']) / 1e6:.0f} MB)")
    try:
        with urllib.request.urlopen(DEBIAN_SOURCE["url"], timeout=120) as r, open(part, "wb") as f:
            shutil.copyfileobj(r, f, 1 << 20)
    except OSError as exc:
        part.unlink(missing_ok=True)
        raise GranmixError(f"cannot download the LAMMPS source {DEBIAN_SOURCE['url']}: {exc}") from None
    got = _sha256(part)
    if got != DEBIAN_SOURCE["sha256"]:
        part.unlink(missing_ok=True)
        raise GranmixError(
            f"LAMMPS source {archive.name}: sha256 {got[:16]}..., not Debian's {DEBIAN_SOURCE['sha256'][:16]}..."
        )
    os.replace(part, archive)
    return archive


def _extract_sources(archive: Path, dest: Path) -> None:
    """The top-level headers of ``src/`` and the COLLOID lubrication files, into ``dest/src``."""
    wanted = re.compile(r"^[^/]+/(src/(fmt/)?[^/]+\.h|src/COLLOID/pair_lubricate(_poly)?\.(h|cpp))$")
    with tarfile.open(archive, "r:xz") as tar:
        for member in tar:
            m = wanted.match(member.name)
            if not m or not member.isfile():
                continue
            target = dest / m.group(1)
            target.parent.mkdir(parents=True, exist_ok=True)
            src = tar.extractfile(member)
            assert src is not None
            target.write_bytes(src.read())


def _rename_style(text: str) -> str:
    """``lubricate/poly`` -> ``lubricate/poly/sheared``: class, header guard, include and style name."""
    text = re.sub(r"\bPairLubricatePoly\b", "PairLubricatePolySheared", text)
    text = text.replace('"pair_lubricate_poly.h"', '"pair_lubricate_poly_sheared.h"')
    text = text.replace("LMP_PAIR_LUBRICATE_POLY_H", "LMP_PAIR_LUBRICATE_POLY_SHEARED_H")
    return text.replace("PairStyle(lubricate/poly,", f"PairStyle({SHEARED_STYLE},")


def _need(tool: str, what: str) -> str:
    exe = shutil.which(tool)
    if not exe:
        raise GranmixError(f"{tool} not found ({what}); install it with: apt-get install -y lammps liblammps-dev")
    return exe


def build_lmp_granmix(*, force: bool = False, log: Callable[[str], object] = print) -> Path:
    """Build (or find) ``lmp_granmix`` for the current patch; returns its path.

    Parameters
    ----------
    force
        Build again even if the binary for this patch exists.
    log
        Called with one line per step.

    Raises
    ------
    GranmixError
        A compiler, the LAMMPS library or its headers are missing, the download fails or its
        hash is not Debian's, the patch does not apply, or the compiler fails (its last lines are
        in the message).
    """
    target = built_binary()
    if target.is_file() and not force:
        return target
    mpicxx = _need("mpicxx", "the MPI C++ compiler, from Debian's libopenmpi-dev")
    _need("patch", "Debian's patch")
    if not Path("/usr/include/lammps/lammps.h").is_file() and not os.environ.get("GRANMIX_LAMMPS_LIBDIR"):
        raise GranmixError("the LAMMPS library headers are missing; install them: apt-get install -y liblammps-dev")
    home = lammps_home()
    archive = _source_archive(home, log)
    target.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="granmix-lammps-", dir=target.parent) as tmp:
        work = Path(tmp)
        log(f"extracting the COLLOID sources from {archive.name}")
        _extract_sources(archive, work)
        proc = subprocess.run(
            ["patch", "-p1", "--forward", "--batch", "-i", str(_PATCH)], cwd=work, capture_output=True, text=True
        )
        if proc.returncode != 0:
            raise GranmixError(f"{_PATCH.name} does not apply to {archive.name}: {proc.stdout.strip()[-300:]}")
        for ext in ("cpp", "h"):
            original = work / f"{_POLY}.{ext}"
            (work / f"{_POLY}_sheared.{ext}").write_text(_rename_style(original.read_text()))
        out = work / "lmp_granmix"
        cmd = [
            mpicxx,
            "-O2",
            "-std=c++11",
            "-DLAMMPS_SMALLBIG",
            f'-DGRANMIX_PATCH_ID="{patch_id()}"',
            f"-I{work / 'src' / 'COLLOID'}",
            f"-I{work / 'src'}",
            str(_DRIVER),
            str(work / f"{_POLY}_sheared.cpp"),
            "-o",
            str(out),
        ]
        libdir = os.environ.get("GRANMIX_LAMMPS_LIBDIR")
        cmd += ([f"-L{libdir}", f"-Wl,-rpath,{libdir}"] if libdir else []) + ["-llammps"]
        log("compiling lmp_granmix (about 10 s)")
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            tail = " | ".join(proc.stderr.strip().splitlines()[-3:])
            raise GranmixError(f"compiling lmp_granmix failed: {tail}")
        os.replace(out, target)  # same folder's file system: the binary appears whole
    return target
