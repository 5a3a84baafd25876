"""Small LAMMPS checks of the liquid's representation (the saturated reference's first part).

Each check runs a LAMMPS job of a few particles (or a short sheared box) and returns what it
measured, so that a test can compare it with a stated law:

* :func:`two_sphere_forces`: two spheres at a set gap, one moving at a set velocity (and spin);
  the force and torque on each from ``pair lubricate/poly`` (as a protocol sets it up, the split
  of :func:`~granmix.dem.protocols.lubrication_pair_style` included), and the pair virial
  that ``compute pressure`` tallies;
* :func:`ball_melrose_squeeze_force`: the analytic squeeze force of Ball & Melrose (1997),
  ``F = 6 pi eta (a_i a_j / (a_i + a_j))^2 v_n / h``;
* :func:`stress_split`: a short sheared run of a protocol's state point that records the shear
  stress of the contacts and of each lubrication style apart (``compute pressure NULL
  pair/hybrid``), beside the total.

All run in a temporary folder that is removed afterwards; nothing is written elsewhere.
"""

from __future__ import annotations

import math
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from granmix._errors import GranmixError

from .deck import lubricated_pair_coeffs, write_input
from .lammps_build import SHEARED_STYLE
from .launch import lammps_binary
from .protocols import PROTOCOLS, Protocol, StatePoint, measurement_plan, splits_log_terms
from .reduce import read_series

__all__ = [
    "ball_melrose_squeeze_force",
    "two_sphere_forces",
    "TwoSphereForces",
    "sheared_two_sphere_forces",
    "ShearedPairForces",
    "stress_split",
    "stokes_drag_force",
    "sheared_box_run",
]


def _run_job(exe: str, text: str, read, *, prefix: str, timeout_s: float, needs_done: bool = False):
    """Run the input ``text`` with LAMMPS ``exe`` in a temporary folder and return ``read(folder, log)``.

    The folder is removed afterwards, whatever happens. A non-zero exit (or, with ``needs_done``, a
    log without ``GRANMIX_DONE``) raises ``RuntimeError`` with LAMMPS's last ``ERROR`` line.
    """
    with tempfile.TemporaryDirectory(prefix=prefix) as tmp:
        Path(tmp, "in.lmp").write_text(text)
        proc = subprocess.run(
            [exe, "-in", "in.lmp", "-log", "log.lammps", "-screen", "none", "-nocite"],
            cwd=tmp,
            capture_output=True,
            text=True,
            timeout=timeout_s,
        )
        log = Path(tmp, "log.lammps").read_text() if Path(tmp, "log.lammps").exists() else proc.stdout
        if proc.returncode != 0 or (needs_done and "GRANMIX_DONE" not in log):
            err = [ln for ln in (log + proc.stdout).splitlines() if "ERROR" in ln]
            raise RuntimeError(err[-1] if err else f"LAMMPS exited with status {proc.returncode}")
        return read(Path(tmp), log)


def _forces(folder: Path) -> np.ndarray:
    """The rows of ``forces.txt`` (``write_dump ... id fx fy fz tqx tqy tqz``), sorted by id, without the id."""
    rows = (folder / "forces.txt").read_text().splitlines()[9:]
    return np.array([[float(x) for x in row.split()[1:]] for row in rows])


def _series(folder: Path) -> tuple[list[str], np.ndarray]:
    """The header and the rows of every ``series.<k>.txt`` of a run, in segment order."""
    files = sorted(folder.glob("series.*.txt"), key=lambda f: int(f.suffixes[0][1:]))
    parts = [read_series(f) for f in files]
    return parts[0][0], np.vstack([a for _, a in parts])


def ball_melrose_squeeze_force(a_i: float, a_j: float, eta: float, gap: float, v_n: float) -> float:
    """Magnitude of the leading (``1/h``) squeeze force between spheres of radii ``a_i``, ``a_j``.

    ``F = 6 pi eta (a_i a_j / (a_i + a_j))^2 v_n / h`` (Ball & Melrose 1997; for equal spheres
    ``(3/2) pi eta a^2 v_n / h``), ``v_n`` the approach speed and ``h`` the surface gap.
    """
    return 6.0 * math.pi * eta * (a_i * a_j / (a_i + a_j)) ** 2 * v_n / gap


def stokes_drag_force(a: float, eta: float, v: float) -> float:
    """Stokes drag ``6 pi eta a v`` on an isolated sphere of radius ``a`` (the model's eq (26) damping)."""
    return 6.0 * math.pi * eta * a * v


@dataclass(frozen=True)
class TwoSphereForces:
    """Forces (3-vectors) and torques on sphere 1 (moving) and sphere 2 (at rest), and the pair virial."""

    force_1: np.ndarray
    force_2: np.ndarray
    torque_1: np.ndarray
    torque_2: np.ndarray
    #: ``sum_i r_i . F_i`` tensor of the pair styles (``compute pressure NULL virial`` times the
    #: volume), components xx, yy, zz, xy, xz, yz
    virial: np.ndarray


def two_sphere_forces(
    protocol: Protocol,
    *,
    diameters: tuple[float, float] = (1.0, 1.4),
    gap: float = 0.01,
    velocity: tuple[float, float, float] = (1.0, 0.0, 0.0),
    omega: tuple[float, float, float] = (0.0, 0.0, 0.0),
    split_log_terms: bool | None = None,
    lmp: str | None = None,
) -> TwoSphereForces:
    """Lubrication forces between two spheres of ``protocol`` (its liquid, cutoffs and split).

    Sphere 1 (type 1) sits at the origin and moves with ``velocity`` and spin ``omega``; sphere 2
    (type 2 if the diameters differ, else type 1) sits at rest on the x axis at surface gap
    ``gap``. Contacts are left out (the spheres do not touch). One ``run 0`` evaluates the forces.
    ``diameters`` must be among the protocol's (the cutoffs are per type pair).
    ``split_log_terms=False`` puts the log terms on every pair (one ``lubricate/poly`` style), to
    show why the protocols do not (default: as the protocol does).
    """
    if protocol.eta0_star <= 0:
        raise GranmixError(f"protocol {protocol.name!r} has no liquid")
    types = list(dict.fromkeys(protocol.diameters))
    t1, t2 = (types.index(d) + 1 for d in diameters)
    r = 0.5 * (diameters[0] + diameters[1]) + gap
    split = splits_log_terms(protocol) if split_log_terms is None else split_log_terms
    coeffs = [ln for ln in lubricated_pair_coeffs(protocol) if "gran/hooke" not in ln]
    if not split:
        coeffs = [
            ln.replace("lubricate/poly 1 ", "lubricate/poly ").replace("lubricate/poly 2 ", "lubricate/poly ")
            for ln in coeffs
        ]
    lub = (
        f"lubricate/poly {protocol.eta0_star:.10g} {protocol.flaglog} {protocol.flagfld} "
        f"{protocol.h_min:.6g} {protocol.h_cut:.6g} 1 0"
    )
    if split:
        style = (
            f"pair_style hybrid/overlay {lub} lubricate/poly {protocol.eta0_star:.10g} 0 0 "
            f"{protocol.h_min:.6g} {protocol.h_cut:.6g} 1 0"
        )
    else:
        style = f"pair_style hybrid/overlay {lub}"
    lines = [
        "units lj",
        "atom_style sphere",
        "atom_modify map array",
        "boundary p p p",
        "newton off",
        "comm_modify vel yes",
        "region box block -6 6 -6 6 -6 6 units box",
        f"create_box {len(types)} box",
        f"create_atoms {t1} single 0 0 0 units box",
        f"create_atoms {t2} single {r:.12g} 0 0 units box",
        f"set atom 1 diameter {diameters[0]}",
        f"set atom 2 diameter {diameters[1]}",
        "set group all density 1.0",
        style,
        *coeffs,
        "velocity all set 0 0 0",
        "set atom 1 vx {:.12g} vy {:.12g} vz {:.12g}".format(*velocity),
        "set atom 1 omega {:.12g} {:.12g} {:.12g}".format(*omega),
        "compute pv all pressure NULL virial",
        "thermo_style custom step " + " ".join(f"c_pv[{k}]" for k in range(1, 7)) + " vol",
        "thermo_modify format float %.12g",
        "run 0",
        "write_dump all custom forces.txt id fx fy fz tqx tqy tqz modify sort id format float %.12g",
    ]
    exe = lammps_binary(lmp)

    def read(folder, log):
        head = [i for i, ln in enumerate(log.splitlines()) if ln.split()[:1] == ["Step"]][-1]
        return _forces(folder), [float(x) for x in log.splitlines()[head + 1].split()]

    vals, thermo = _run_job(exe, "\n".join(lines) + "\n", read, prefix="granmix-lub-", timeout_s=120)
    virial = np.array(thermo[1:7]) * thermo[7]
    return TwoSphereForces(vals[0, :3], vals[1, :3], vals[0, 3:], vals[1, 3:], virial)


@dataclass(frozen=True)
class ShearedPairForces:
    """Force and torque (3-vectors) on each sphere of a pair that moves with a simple shear flow."""

    force_1: np.ndarray
    force_2: np.ndarray
    torque_1: np.ndarray
    torque_2: np.ndarray
    #: the lubrication style that computed them, and the LAMMPS binary that ran it
    style: str
    lmp: str

    def as_array(self) -> np.ndarray:
        """The four vectors in one (4, 3) array: force 1, force 2, torque 1, torque 2."""
        return np.vstack([self.force_1, self.force_2, self.torque_1, self.torque_2])


def sheared_two_sphere_forces(
    protocol: Protocol,
    *,
    box_length: float,
    shear_rate: float = 0.01,
    diameters: tuple[float, float] = (1.0, 1.0),
    gap: float = 0.01,
    angle_deg: float = 0.0,
    deform: bool = True,
    style: str = "lubricate/poly/sheared",
    lmp: str | None = None,
) -> ShearedPairForces:
    """Lubrication of a pair carried by a simple shear flow, through the campaigns' code path.

    Two spheres of ``protocol`` (its liquid, cutoffs, log and one-body flags, the split of the log
    terms of :func:`~granmix.dem.deck.lubrication_pair_style`) sit at the middle height of a cubic
    box of side ``box_length``, their line of centres in the shear plane at ``angle_deg`` from the flow
    ``x`` (0: along it), at surface gap ``gap``.
    Each moves with the flow, ``v_x = shear_rate (y - y_lo)``, and spins with its vorticity,
    ``omega_z = -shear_rate / 2``. With ``deform`` the box is sheared as the campaigns shear it
    (``fix deform 1 xy erate ... remap v``) and ``run 1`` evaluates the forces, so the pair style's
    shearing branch runs. Without ``deform`` the fluid is at rest and the same motion is imposed
    (the reference: the pair terms depend on the relative motion only, which for a pair along ``x``
    is the same in both frames, ``omega x r = -E r``; the one-body terms do not, so the reference
    is meaningful for the pair terms alone).

    ``style`` names the lubrication style (``lubricate/poly`` for LAMMPS's own, to show its fault);
    ``lmp`` the binary (default :func:`~granmix.dem.launch.lammps_binary`).
    """
    if protocol.eta0_star <= 0:
        raise GranmixError(f"protocol {protocol.name!r} has no liquid")
    if not (box_length > 2 * (sum(diameters) + gap)):
        raise GranmixError(
            f"box_length = {box_length}: the pair and its periodic images need at least {2 * (sum(diameters) + gap):g}"
        )
    types = list(dict.fromkeys(protocol.diameters))
    t1, t2 = (types.index(d) + 1 for d in diameters)
    split = splits_log_terms(protocol)
    coeffs = [
        ln.replace("lubricate/poly", style, 1) for ln in lubricated_pair_coeffs(protocol) if "gran/hooke" not in ln
    ]
    lub = (
        f"{style} {protocol.eta0_star:.10g} {protocol.flaglog} {protocol.flagfld} {protocol.h_min:.6g} "
        f"{protocol.h_cut:.6g} 1 0"
    )
    squeeze = f" {style} {protocol.eta0_star:.10g} 0 0 {protocol.h_min:.6g} {protocol.h_cut:.6g} 1 0" if split else ""
    r = 0.5 * (diameters[0] + diameters[1]) + gap
    L = box_length
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    x1, y1, x2, y2, z = 0.5 * (L - r * c), 0.5 * (L - r * s), 0.5 * (L + r * c), 0.5 * (L + r * s), 0.5 * L
    lines = [
        "units lj",
        "atom_style sphere",
        "atom_modify map array",
        "boundary p p p",
        "newton off",
        "comm_modify vel yes",
        f"region box prism 0 {L:.12g} 0 {L:.12g} 0 {L:.12g} 0 0 0 units box",
        f"create_box {len(types)} box",
        f"create_atoms {t1} single {x1:.12g} {y1:.12g} {z:.12g} units box",
        f"create_atoms {t2} single {x2:.12g} {y2:.12g} {z:.12g} units box",
        f"set atom 1 diameter {diameters[0]}",
        f"set atom 2 diameter {diameters[1]}",
        "set group all density 1.0",
        f"pair_style hybrid/overlay {lub}{squeeze}",
        *coeffs,
        f"set atom 1 vx {shear_rate * y1:.12g} vy 0 vz 0",
        f"set atom 2 vx {shear_rate * y2:.12g} vy 0 vz 0",
        f"set group all omega 0 0 {-0.5 * shear_rate:.12g}",
        "timestep 1e-6",
        *([f"fix shear all deform 1 xy erate {shear_rate:.12g} remap v"] if deform else []),
        "thermo_modify format float %.12g",
        "run 1",
        "write_dump all custom forces.txt id fx fy fz tqx tqy tqz modify sort id format float %.15g",
    ]
    exe = lammps_binary(lmp)
    vals = _run_job(exe, "\n".join(lines) + "\n", lambda f, _: _forces(f), prefix="granmix-lubshear-", timeout_s=120)
    return ShearedPairForces(vals[0, :3], vals[1, :3], vals[0, 3:], vals[1, 3:], style, exe)


def stress_split(point: StatePoint, *, lmp: str | None = None, timeout_s: float = 7200.0) -> dict:
    """Shear stress of the contacts and of the lubrication apart, for ``point`` of a lubricated protocol.

    Runs the point's own input (:func:`~granmix.dem.protocols.write_input`: the same packing,
    transient and measurement) with ``compute pressure NULL pair/hybrid`` of each pair style added
    to the measured series. Returns the means over the measurement of ``tau_star`` (the total,
    kinetic part included), ``tau_contacts``, ``tau_lubrication`` (all pair styles less the
    contacts: lubrication and, with ``flagfld``, the one-body stresslet) and ``tau_kinetic`` (the
    rest: the velocity part of the stress), and each part's share of ``tau_star``. With a single
    lubrication style also ``tau_lubrication_direct``, that style measured by name.
    """
    p = PROTOCOLS[point.protocol]
    if p.eta0_star <= 0:
        raise GranmixError(f"{point.key}: protocol {p.name!r} has no liquid to split the stress with")
    # the contacts by their own style; the lubrication as all pair styles less the contacts
    # (this LAMMPS build cannot name one of two instances of a style in compute pressure: it never
    # reads the instance number of 'pair/hybrid lubricate/poly 1')
    text = write_input(point)
    extra = ["compute pcon all pressure NULL pair/hybrid gran/hooke/history", "compute ppair all pressure NULL pair"]
    direct = not splits_log_terms(p)  # one lubrication style: it can be measured by name too, as a check
    if direct:
        extra.append("compute plub all pressure NULL pair/hybrid lubricate/poly")
    text = text.replace(
        "compute ptens all pressure tdef\n", "compute ptens all pressure tdef\n" + "\n".join(extra) + "\n"
    )
    cols = "c_pcon[4] c_ppair[4]" + (" c_plub[4]" if direct else "")
    text = text.replace(" c_Tgran v_Tvar v_udrift file series.", f" c_Tgran v_Tvar v_udrift {cols} file series.")
    if cols not in text:
        raise RuntimeError("the measurement line of the input was not found (protocol version >= 2 is needed)")
    exe = lammps_binary(lmp)
    header, arr = _run_job(
        exe, text, lambda f, _: _series(f), prefix="granmix-split-", timeout_s=timeout_s, needs_done=True
    )
    col = {c: i for i, c in enumerate(header)}
    total = float(np.mean(-arr[:, col["c_ptens[4]"]]))
    con = float(np.mean(-arr[:, col["c_pcon[4]"]]))
    lub = float(np.mean(-arr[:, col["c_ppair[4]"]])) - con
    out = {
        "key": point.key,
        "tau_star": total,
        "tau_contacts": con,
        "tau_lubrication": lub,
        "tau_kinetic": total - con - lub,
        "n_rows": int(arr.shape[0]),
    }
    if direct:
        out["tau_lubrication_direct"] = float(np.mean(-arr[:, col["c_plub[4]"]]))
    for k in ("tau_contacts", "tau_lubrication", "tau_kinetic"):
        out[f"{k}_share"] = out[k] / total if total else float("nan")
    return out


def sheared_box_run(
    point: StatePoint,
    box: tuple[float, float, float],
    *,
    stock_lubrication: bool = False,
    lmp: str | None = None,
    timeout_s: float = 7200.0,
) -> dict:
    """Run ``point``'s own deck in a box of sides ``box = (L_x, L_y, L_z)`` and reduce it, with the mean spin.

    The deck is :func:`~granmix.dem.deck.write_input`'s (packing, compression, transient and
    measurement), with the cube of side ``L`` replaced by ``box`` (same volume, so the same
    concentration; the product must equal ``L^3`` to 1e-9) and the series extended by the mean
    particle spin ``<omega_z>``. ``stock_lubrication`` swaps ``lubricate/poly/sheared`` for LAMMPS's
    own ``lubricate/poly`` (to measure the fault). Returns the reduction of
    :func:`~granmix.dem.reduce.reduce_series` plus ``spin_z``, its ``spin_z_sem`` and ``spin_ratio``,
    ``<omega_z> / (-gammadot / 2)`` (1 for spheres that turn with the mean flow's vorticity).
    """
    from .reduce import block_statistics, integrated_autocorrelation_time, reduce_series

    text = write_input(point)
    L = measurement_plan(point).box_length
    Lx, Ly, Lz = (float(v) for v in box)
    if not math.isclose(Lx * Ly * Lz, L**3, rel_tol=1e-9):
        raise GranmixError(f"box {box}: its volume {Lx * Ly * Lz:.6g} is not the point's {L**3:.6g}")
    L_start = L * (point.nu / 0.15) ** (1.0 / 3.0)
    s = L_start / L
    rate = point.shear_rate_star
    old_new = [
        (
            f"region box prism 0 {L_start:.10g} 0 {L_start:.10g} 0 {L_start:.10g} 0 0 0 units box",
            f"region box prism 0 {s * Lx:.10g} 0 {s * Ly:.10g} 0 {s * Lz:.10g} 0 0 0 units box",
        ),
        (
            f"fix squeeze all deform 1 x final 0 {L:.12g} y final 0 {L:.12g} z final 0 {L:.12g} remap x",
            f"fix squeeze all deform 1 x final 0 {Lx:.12g} y final 0 {Ly:.12g} z final 0 {Lz:.12g} remap x",
        ),
        (
            f"velocity all ramp vx 0 {rate * L:.12g} y 0 {L:.12g} sum no units box",
            f"velocity all ramp vx 0 {rate * Ly:.12g} y 0 {Ly:.12g} sum no units box",
        ),
        (
            "compute ptens all pressure tdef\n",
            "compute ptens all pressure tdef\ncompute om all property/atom omegaz\ncompute spin all reduce ave c_om\n",
        ),
        (" c_Tgran v_Tvar v_udrift", " c_Tgran v_Tvar v_udrift c_spin"),
    ]
    for old, new in old_new:
        if old not in text:
            raise RuntimeError(f"the deck of {point.key} has no line {old.strip()!r} to change")
        text = text.replace(old, new, 1 if old.startswith(" c_Tgran") else -1)
    if stock_lubrication:
        text = text.replace(f"{SHEARED_STYLE} ", "lubricate/poly ")
    exe = lammps_binary(lmp)
    header, arr = _run_job(
        exe, text, lambda f, _: _series(f), prefix="granmix-box-", timeout_s=timeout_s, needs_done=True
    )
    out = reduce_series(header, arr, point.samples_per_strain)
    spin = arr[:, header.index("c_spin")]
    mean, sem, _, _ = block_statistics(spin, integrated_autocorrelation_time(spin))
    out.update(spin_z=mean, spin_z_sem=sem, spin_ratio=mean / (-0.5 * rate), spin_ratio_sem=sem / (0.5 * rate))
    out.update(box=[Lx, Ly, Lz], key=point.key, stock_lubrication=stock_lubrication, lammps_binary=exe)
    return out
