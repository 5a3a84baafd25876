"""Contact overlaps of a DEM point, from the position snapshots of protocol version 6.

The grains are soft (``k_n = 1`` in units ``d = rho_p = k_n = 1``): under a stress ``p*`` a contact
overlaps by about ``pi p* / (nu Z)`` diameters (``Z`` contacts per grain). A lubricated contact
meets the squeeze resistance of its minimum gap ``h_min`` (``lubricate/poly`` holds the gap at
``h_min`` once the surfaces are closer), so whether the liquid's stress is that of rigid grains
in a suspension or that of a saturated dashpot depends on ``delta / h_min``: well below 1 the
lubrication acts between grains that are effectively hard; above 1 every load-bearing contact
sits on the ``h_min`` dashpot. This module measures ``delta`` directly, from the positions and
radii the measurement writes (``snap.<step>.txt``, ``dump custom ... id type radius x y z``).
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from granmix._errors import GranmixError

__all__ = ["Snapshot", "read_snapshot", "contact_overlaps", "overlap_statistics", "OVERLAP_KEYS"]

#: the keys :func:`overlap_statistics` adds to a point's result
OVERLAP_KEYS = (
    "overlap_mean",
    "overlap_mean_sem",
    "overlap_max",
    "overlap_over_hmin_mean",
    "overlap_over_hmin_max",
    "contacts_per_particle",
    "overlap_snapshots",
)


class Snapshot(NamedTuple):
    """One ``dump custom`` frame: the triclinic box and the spheres."""

    step: int
    lengths: np.ndarray  #: ``(Lx, Ly, Lz)``
    tilts: np.ndarray  #: ``(xy, xz, yz)``
    radius: np.ndarray  #: ``(N,)``
    position: np.ndarray  #: ``(N, 3)``


def read_snapshot(path: str | Path) -> Snapshot:
    """Read a LAMMPS ``dump custom`` file with columns ``id type radius x y z`` (one frame).

    Raises :class:`GranmixError` naming the file for anything else.
    """
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise GranmixError(f"{path}: cannot read the snapshot ({exc})") from None
    try:
        step = int(lines[1])
        n = int(lines[3])
        head = lines[4].split()
        bounds = np.array([[float(v) for v in ln.split()] for ln in lines[5:8]])
        cols = lines[8].split()[2:]
        data = np.array([[float(v) for v in ln.split()] for ln in lines[9 : 9 + n]])
    except (IndexError, ValueError):
        raise GranmixError(f"{path}: not a LAMMPS dump frame (TIMESTEP, NUMBER OF ATOMS, BOX BOUNDS, ATOMS)") from None
    if data.shape != (n, len(cols)) or not {"radius", "x", "y", "z"} <= set(cols):
        raise GranmixError(f"{path}: expected {n} rows of id type radius x y z, got columns {cols}")
    if "xy" in head:  # triclinic: the bounds are of the bounding box, corrected by the tilts
        xy, xz, yz = bounds[:, 2]
        xlo = bounds[0, 0] - min(0.0, xy, xz, xy + xz)
        xhi = bounds[0, 1] - max(0.0, xy, xz, xy + xz)
        ylo, yhi = bounds[1, 0] - min(0.0, yz), bounds[1, 1] - max(0.0, yz)
        zlo, zhi = bounds[2, 0], bounds[2, 1]
    else:
        xy = xz = yz = 0.0
        (xlo, xhi), (ylo, yhi), (zlo, zhi) = bounds[:, 0:2]
    c = {name: i for i, name in enumerate(cols)}
    return Snapshot(
        step,
        np.array([xhi - xlo, yhi - ylo, zhi - zlo]),
        np.array([xy, xz, yz]),
        data[:, c["radius"]],
        data[:, [c["x"], c["y"], c["z"]]],
    )


def contact_overlaps(snap: Snapshot) -> tuple[np.ndarray, np.ndarray]:
    """Overlaps ``delta_ij = a_i + a_j - r_ij > 0`` of the touching pairs, and their mean diameters.

    Distances use the minimum image of the sheared periodic box (wrap ``z``, then ``y`` with the
    ``xy`` tilt, then ``x``: exact for pairs closer than half the box, as every contact is).
    """
    lx, ly, lz = snap.lengths
    xy, xz, yz = snap.tilts
    i, j = np.triu_indices(snap.radius.size, k=1)
    d = snap.position[j] - snap.position[i]
    nz = np.round(d[:, 2] / lz)
    d[:, 2] -= nz * lz
    d[:, 1] -= nz * yz
    d[:, 0] -= nz * xz
    ny = np.round(d[:, 1] / ly)
    d[:, 1] -= ny * ly
    d[:, 0] -= ny * xy
    d[:, 0] -= np.round(d[:, 0] / lx) * lx
    r = np.sqrt(np.einsum("ij,ij->i", d, d))
    reach = snap.radius[i] + snap.radius[j]
    touching = r < reach
    return reach[touching] - r[touching], reach[touching]


def overlap_statistics(work: str | Path, h_min: float | None = None) -> dict:
    """Contact overlaps of a point over its snapshots ``work/snap.*.txt``.

    Parameters
    ----------
    work : path
        The point's work folder.
    h_min : float, optional
        The liquid's minimum gap in units of the pair's mean diameter (``Protocol.h_min``); without
        it (a dry point) the ratios are ``None``.

    Returns
    -------
    dict
        ``overlap_mean`` (mean over contacts and snapshots, in units of the small diameter),
        ``overlap_mean_sem`` (scatter of the snapshot means over ``sqrt(n)``; the snapshots are
        half a strain or more apart), ``overlap_max`` (largest over all), ``overlap_over_hmin_mean``
        and ``overlap_over_hmin_max`` (``delta_ij / (h_min d_ij)``), ``contacts_per_particle``
        (``Z``) and ``overlap_snapshots``.
    """
    files = sorted(Path(work).glob("snap.*.txt"), key=lambda f: int(f.name.split(".")[1]))
    if not files:
        raise GranmixError(f"{work}: no overlap snapshots (snap.*.txt) written")
    means, ratios, maxima, zs, ratio_max = [], [], [], [], []
    for f in files:
        snap = read_snapshot(f)
        delta, reach = contact_overlaps(snap)
        zs.append(2.0 * delta.size / snap.radius.size)
        if delta.size == 0:
            continue
        means.append(delta.mean())
        maxima.append(delta.max())
        if h_min:
            rr = delta / (h_min * reach)
            ratios.append(rr.mean())
            ratio_max.append(rr.max())
    n = len(files)
    out = {
        "overlap_mean": float(np.mean(means)) if means else 0.0,
        "overlap_mean_sem": float(np.std(means, ddof=1) / np.sqrt(len(means))) if len(means) > 1 else float("nan"),
        "overlap_max": float(np.max(maxima)) if maxima else 0.0,
        "overlap_over_hmin_mean": (float(np.mean(ratios)) if ratios else 0.0) if h_min else None,
        "overlap_over_hmin_max": (float(np.max(ratio_max)) if ratio_max else 0.0) if h_min else None,
        "contacts_per_particle": float(np.mean(zs)),
        "overlap_snapshots": n,
    }
    return out
