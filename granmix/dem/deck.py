"""The LAMMPS input deck of a state point: preparation, shear, measurement, checkpoints, resumes."""

from __future__ import annotations

from granmix._errors import GranmixError

from .lammps_build import SHEARED_STYLE
from .protocols import (
    MAX_DAMPING_PER_STEP,
    PREPARATION_STEPS,
    PROTOCOLS,
    SHEARED_LUBRICATION_VERSION,
    Protocol,
    StatePoint,
    contact_constants,
    lubrication_damping_per_step,
    measurement_plan,
    refuse_withdrawn,
    splits_log_terms,
    transient_segments,
)

__all__ = [
    "channel_columns",
    "snapshot_every",
    "lubrication_pair_style",
    "lubrication_style_name",
    "lubricated_pair_coeffs",
    "write_resume_input",
    "write_input",
    "SNAPSHOTS_PER_MEASUREMENT",
]


def _shear_setup(point: StatePoint):
    rate = point.shear_rate_star
    return (
        [
            "compute tdef all temp/deform",
            "compute_modify tdef extra/dof 0",
            "compute ptens all pressure tdef",
            f"variable vpx atom vx-{rate:.12g}*(y-ylo)",
            "variable v2 atom (v_vpx*v_vpx+vy*vy+vz*vz)/3.0",
            "compute Tgran all reduce ave v_v2",
        ]
        + (
            [
                "compute vmean all reduce ave v_vpx vy vz",
                "variable Tvar equal c_Tgran-(c_vmean[1]^2+c_vmean[2]^2+c_vmean[3]^2)/3.0",
                "variable udrift equal sqrt(c_vmean[1]^2+c_vmean[2]^2+c_vmean[3]^2)",
            ]
            if point.protocol_version >= 2
            else []
        )
        + (_channel_computes(point) if point.protocol_version >= 6 else [])
        + [
            "thermo_style custom step c_ptens[4] c_ptens[1] c_Tgran",
            "thermo_modify flush yes",
        ]
    )


def _channel_computes(point: StatePoint) -> list[str]:
    """Version 6: the stress by channel. ``pkin`` is the kinetic part (velocities relative to the
    imposed flow), ``ppair`` all pair forces; with a liquid, ``pcont`` the contacts alone, so that
    the lubrication is ``ppair - pcont`` (this LAMMPS build cannot name one of two instances of
    ``lubricate/poly`` in ``compute pressure``; the difference is checked against the single style
    measured by name in ``tests/dem/test_lubrication.py``).
    """
    lines = ["compute pkin all pressure tdef ke", "compute ppair all pressure NULL pair"]
    if PROTOCOLS[point.protocol].eta0_star > 0:
        lines.append("compute pcont all pressure NULL pair/hybrid gran/hooke/history")
    return lines


def channel_columns(point: StatePoint) -> str:
    """The series values of :func:`_channel_computes` (shear component, then pressure, per channel)."""
    names = ["pkin", "ppair"] + (["pcont"] if PROTOCOLS[point.protocol].eta0_star > 0 else [])
    return " ".join(f"c_{n}[4] c_{n}" for n in names)


#: positions snapshots over the measurement of a version 6 point (and one at its start)
SNAPSHOTS_PER_MEASUREMENT = 20


def snapshot_every(point: StatePoint) -> int:
    """Steps between two overlap snapshots: a whole number of output blocks."""
    plan = measurement_plan(point)
    n_blocks = plan.n_measure // plan.block
    return max(1, n_blocks // SNAPSHOTS_PER_MEASUREMENT) * plan.block


def _measurement(point, block, sample_every, seg_steps, n_segments, first_segment, n_measure, dt, L):
    extra = " v_Tvar v_udrift" if point.protocol_version >= 2 else ""
    if point.protocol_version >= 6:
        extra += " " + channel_columns(point)
    lines = [
        f"fix series all ave/time {sample_every} {block // sample_every} {block} "
        f"c_ptens[4] c_ptens[1] c_ptens[2] c_ptens[3] c_Tgran{extra} file series.{first_segment}.txt"
    ]
    if point.protocol_version >= 6:  # positions and radii for the contact overlaps (granmix.dem.overlaps)
        lines += [
            f"dump snap all custom {snapshot_every(point)} snap.*.txt id type radius x y z",
            "dump_modify snap sort id format float %.15g",
        ]
    for k in range(first_segment, n_segments + 1):
        # every segment is a full 'run' with its set-up: skipping it ('pre no', the withdrawn
        # version 3) leaves the virial untallied; the drift kick at a checkpoint is removed at its
        # source from version 5 (see _checkpoint)
        lines += [f"run {seg_steps}", *_checkpoint(point, f"restart.{k}")]
        lines.append(f'print "GRANMIX_SEGMENT {k} of {n_segments}"')
    lines.append(f'print "GRANMIX_DONE steps={n_measure} block={block} dt={dt:.10g} L={L:.12g}"')
    return lines


def _checkpoint(point: StatePoint, name: str) -> list:
    """``write_restart name``; from version 5 after a ``run 0 post no``, whose set-up rebuilds the
    neighbour list so that the restart does not scramble the contact histories (LAMMPS issue 3022).
    """
    return (["run 0 post no"] if point.protocol_version >= 5 else []) + [f"write_restart {name}"]


def _transient(point: StatePoint, first_segment: int = 1) -> list:
    """The transient runs from ``first_segment`` on; from version 4 each ends with ``restart.t<k>``."""
    segs = transient_segments(point)
    if point.protocol_version < 4:
        return [f"run {segs[0]}", "reset_timestep 0"]
    lines = []
    for k in range(first_segment, len(segs) + 1):
        lines += [f"run {segs[k - 1]}", *_checkpoint(point, f"restart.t{k}")]
        lines.append(f'print "GRANMIX_TRANSIENT {k} of {len(segs)}"')
    return lines + ["reset_timestep 0"]


def lubrication_style_name(protocol_version: int) -> str:
    """``lubricate/poly/sheared`` (the corrected style of ``lmp_granmix``) from version 7, else the stock one."""
    return SHEARED_STYLE if protocol_version >= SHEARED_LUBRICATION_VERSION else "lubricate/poly"


def lubrication_pair_style(p: Protocol, kt: float, gamma_n: float, protocol_version: int = 6) -> str:
    """The ``pair_style`` line of a lubricated protocol: contacts overlaid with lubrication."""
    name = lubrication_style_name(protocol_version)
    contacts = f"gran/hooke/history 1.0 {kt:.10g} {gamma_n:.10g} {gamma_n / 2:.10g} {p.mu} 1"
    lub = f"{name} {p.eta0_star:.10g} {p.flaglog} {p.flagfld} {p.h_min:.6g} {p.h_cut:.6g} 1 0"
    if splits_log_terms(p):  # the one-body terms (flagfld) once, from the first style only
        squeeze = f"{name} {p.eta0_star:.10g} 0 0 {p.h_min:.6g} {p.h_cut:.6g} 1 0"
        return f"pair_style hybrid/overlay {contacts} {lub} {squeeze}"
    return f"pair_style hybrid/overlay {contacts} {lub}"


def lubricated_pair_coeffs(p: Protocol, protocol_version: int = 6) -> list[str]:
    """Contacts on all pairs; lubrication with inner and outer cutoffs per type pair (centre distances)."""
    name = lubrication_style_name(protocol_version)
    ntypes = len(p.diameters)
    split = splits_log_terms(p)
    lines = ["pair_coeff * * gran/hooke/history"]
    for i in range(1, ntypes + 1):
        for j in range(i, ntypes + 1):
            dij = 0.5 * (p.diameters[i - 1] + p.diameters[j - 1])
            style = (f"{name} 1" if p.diameters[i - 1] == p.diameters[j - 1] else f"{name} 2") if split else name
            lines.append(f"pair_coeff {i} {j} {style} {dij * (1 + p.h_min):.10g} {dij * (1 + p.h_cut):.10g}")
    return lines


def write_resume_input(point: StatePoint, from_segment: int, *, from_transient_segment: int = 0) -> str:
    """LAMMPS input that continues ``point`` from ``restart.<from_segment>`` (written by :func:`write_input`).

    Positions, velocities, box (tilt included), time step, pair styles and the
    contact history are in the restart file; fixes, computes and variables are
    defined again, and the series goes on in ``series.<from_segment + 1>.txt``.
    With ``from_segment = 0`` and ``from_transient_segment = k`` (version 4) the run
    continues from ``restart.t<k>``: the rest of the transient, then the whole measurement.
    """
    refuse_withdrawn(point)
    p = PROTOCOLS[point.protocol]
    n_transient, n_measure, block, sample_every, seg_steps, n_segments, dt, L = measurement_plan(point)
    d_max = max(p.diameters) * (1 + p.polydispersity)
    if from_segment:
        where, restart = f"after segment {from_segment} of {n_segments}", f"restart.{from_segment}"
    elif from_transient_segment:
        where = f"after transient segment {from_transient_segment} of {len(transient_segments(point))}"
        restart = f"restart.t{from_transient_segment}"
    else:
        raise GranmixError("nothing to resume from: give from_segment or from_transient_segment")
    lines = [
        f"# granmix DEM protocol '{p.name}': resume {point.key} {where}",
        "newton off",  # not stored in the restart file; lubricate/poly needs it
        # a checkpoint written just after the tilt passed L/2, before fix deform flipped the box, is
        # refused as "Triclinic box skew is too large" unless the check is relaxed before reading it
        "box tilt large",
        f"read_restart {restart}",  # pair styles and contact history come with it
    ]
    if p.eta0_star > 0:  # hybrid/overlay does not store its sub-styles' coefficients
        lines += lubricated_pair_coeffs(p, point.protocol_version)
    lines += [
        "comm_modify vel yes",
        f"neighbor {0.3 * d_max:.4g} bin",
        "neigh_modify delay 0 every 1 check yes",
        f"timestep {dt:.10g}",
        "fix integ all nve/sphere",
        f"fix shear all deform 1 xy erate {point.shear_rate_star:.12g} remap v",
    ]
    lines += _shear_setup(point)
    lines.append(f"thermo {max(1000, seg_steps // 20)}")
    if not from_segment:
        lines += _transient(point, from_transient_segment + 1)
    lines += _measurement(point, block, sample_every, seg_steps, n_segments, from_segment + 1, n_measure, dt, L)
    return "\n".join(lines) + "\n"


def write_input(point: StatePoint) -> str:
    """Return the LAMMPS input text for ``point`` (a fresh run; see :func:`write_resume_input`)."""
    refuse_withdrawn(point)
    p = PROTOCOLS[point.protocol]
    gamma_n, dt, t_c = contact_constants(p, point.dt_fraction)
    damping = lubrication_damping_per_step(p, dt)
    if damping > MAX_DAMPING_PER_STEP:
        raise GranmixError(
            f"{point.key}: time step t_c * {point.dt_fraction:g} is too long for the lubrication of "
            f"eta0* = {p.eta0_star:g} (squeeze damping {damping:.2f} per step at the minimum gap, "
            f"at most {MAX_DAMPING_PER_STEP}); use dt_fraction <= "
            f"{point.dt_fraction * MAX_DAMPING_PER_STEP / damping:.4g}"
        )
    N = point.n_particles
    ntypes = len(p.diameters)
    counts = [N // ntypes + (1 if i < N % ntypes else 0) for i in range(ntypes)]
    n_transient, n_measure, block, sample_every, seg_steps, n_segments, dt, L_target = measurement_plan(point)
    L_start = L_target * (point.nu / 0.15) ** (1.0 / 3.0)
    rate = point.shear_rate_star
    kt = 2.0 / 7.0
    d_max = max(p.diameters) * (1 + p.polydispersity)
    lines = [
        f"# granmix DEM protocol '{p.name}' ({p.reference})",
        f"# nu = {point.nu}, gammadot* = {rate}, seed = {point.seed}, N = {N}",
        f"# t_c = {t_c:.6g}, dt = {dt:.6g}, gamma_n = {gamma_n:.6g}",
        "units lj",
        "atom_style sphere",
        "dimension 3",
        "boundary p p p",
        "newton off",
        "comm_modify vel yes",
        f"neighbor {0.3 * d_max:.4g} bin",
        "neigh_modify delay 0 every 1 check yes",
        f"region box prism 0 {L_start:.10g} 0 {L_start:.10g} 0 {L_start:.10g} 0 0 0 units box",
        f"create_box {ntypes} box",
    ]
    for t, (c, d) in enumerate(zip(counts, p.diameters), start=1):
        lines.append(f"create_atoms {t} random {c} {point.seed * 7919 + t} NULL")
        lines.append(f"set type {t} diameter {d}")
    if p.polydispersity:
        w = p.polydispersity
        lines.append(f"variable dpoly atom {1 - w}+{2 * w}*random(0,1,{point.seed * 104729 + 11})")
        lines.append("set group all diameter v_dpoly")
    lines += [
        "set group all density 1.0",
        f"timestep {dt:.10g}",
        # 1. relax random insertion: frictionless, strongly damped, displacement-limited
        f"pair_style gran/hooke/history 1.0 {kt:.10g} {gamma_n:.10g} {gamma_n / 2:.10g} 0.0 1",
        "pair_coeff * *",
        "fix relax all nve/limit 0.01",
        "fix damp all viscous 0.5",
        f"run {PREPARATION_STEPS[0]}",
        "unfix relax",
        "fix integ all nve/sphere",
        # 2. isotropic compression to the target concentration
        f"fix squeeze all deform 1 x final 0 {L_target:.12g} y final 0 {L_target:.12g} "
        f"z final 0 {L_target:.12g} remap x",
        f"run {PREPARATION_STEPS[1]}",
        "unfix squeeze",
        f"run {PREPARATION_STEPS[2]}",
        "unfix damp",
        "velocity all set 0 0 0",
    ]
    # 3. the protocol's contacts, then shear
    if p.eta0_star > 0:
        lines.append(lubrication_pair_style(p, kt, gamma_n, point.protocol_version))
        lines += lubricated_pair_coeffs(p, point.protocol_version)
    else:
        lines.append(f"pair_style gran/hooke/history 1.0 {kt:.10g} {gamma_n:.10g} {gamma_n / 2:.10g} {p.mu} 1")
        lines.append("pair_coeff * *")
    lines += [
        f"velocity all ramp vx 0 {rate * L_target:.12g} y 0 {L_target:.12g} sum no units box",
        f"fix shear all deform 1 xy erate {rate:.12g} remap v",
    ]
    lines += _shear_setup(point)
    lines += [
        f"thermo {max(1000, n_transient // 20)}",
    ]
    lines += _transient(point)
    lines += _measurement(point, block, sample_every, seg_steps, n_segments, 1, n_measure, dt, L_target)
    return "\n".join(lines) + "\n"
