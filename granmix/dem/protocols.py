"""LAMMPS inputs for the two reference protocols (after Chialvo et al. 2012 and Ness & Sun 2015).

Units ``lj`` with ``d = rho_p = k_n = 1`` (small-particle diameter ``d``), so
``tau* = -P_xy`` and ``gammadot* = erate`` directly (data-plan.md).

Each run:

1. inserts ``N`` spheres at random in a cubic periodic box at concentration 0.15,
   relaxes overlaps with frictionless, damped contacts;
2. compresses the box isotropically to the target ``nu`` (frictionless,
   viscous damping on), relaxes;
3. switches to the protocol's contacts (and lubrication), shears at constant
   volume with ``fix deform xy erate R remap v`` (Lees-Edwards-like periodic
   simple shear) through a transient strain, then measures over a strain window.

Measured, every ``sample_every`` steps, averaged over ``block_steps`` steps by
``fix ave/time``: ``P_xy``, ``P_xx``, ``P_yy``, ``P_zz`` (``compute pressure``
with ``temp/deform``, kinetic part with the velocity relative to the streaming
flow included), and the granular temperature ``T = <|v - u(y)|^2> / 3`` with
``u(y) = R (y - ylo) e_x``, the paper's eq (12) definition (unweighted by mass).

Provenance choices that are ours, not the authors' (stated in every dataset):

* ``dry``: diameters uniform in ``[1 - p, 1 + p]`` with ``p = 0.05`` by default
  (Chialvo et al. were mono-disperse; the spread prevents crystallisation in
  N = 1000 boxes); linear spring-dashpot ``k_n = 1``, ``k_t = 2/7 k_n``,
  ``gamma_t = gamma_n / 2``, ``mu = 0.5``, ``e_n = 0.7`` for the mean pair.
* ``lubricated``: bidisperse, diameters 1 and 1.4, equal numbers, two atom
  types; ``mu = 1``; squeeze-mode lubrication only (``pair lubricate`` with
  ``flaglog = flagfld = 0``: ``F = (3/2) pi eta a^2 / h v_n``),
  ``eta0* = 2.15e-4``; minimum gap ``h_min = 0.001 d_ij`` and outer cutoff
  ``h_c = 0.05 d_ij`` per type pair (``d_ij`` the mean diameter of the pair).

The protocols and state points are here; the LAMMPS input they make is :mod:`granmix.dem.deck`.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import asdict, dataclass, field, replace
from typing import NamedTuple

from granmix._errors import GranmixError

__all__ = [
    "Protocol",
    "custom_protocol",
    "register_protocol",
    "StatePoint",
    "contact_constants",
    "MeasurementPlan",
    "measurement_plan",
    "transient_segments",
    "splits_log_terms",
    "lubrication_damping_per_step",
    "point_squeeze_damping",
    "stable_dt_fraction",
    "refuse_withdrawn",
    "input_hash",
    "PROTOCOLS",
    "BASE_NAMES",
    "WITHDRAWN_VERSIONS",
    "SHEARED_LUBRICATION_VERSION",
    "CURRENT_PROTOCOL_VERSION",
    "needs_sheared_style",
    "SEGMENT_STEPS",
    "PREPARATION_STEPS",
    "MAX_DAMPING_PER_STEP",
    "MAX_SEED",
    "MAX_PARTICLES",
    "MAX_STRAIN",
    "MAX_STEPS_PER_POINT",
]


@dataclass(frozen=True)
class Protocol:
    """A DEM protocol's micro-parameters: contacts, sizes, liquid (``eta0*``, lubrication gaps, modes)."""

    name: str
    mu: float
    e_n: float
    eta0_star: float  #: 0 for dry
    diameters: tuple  #: per atom type (bidisperse) or (mean,) with polydispersity
    polydispersity: float  #: half-width of the uniform diameter spread (dry), 0 for discrete types
    h_min: float = 0.001  #: lubrication minimum gap / d_ij
    h_cut: float = 0.05  #: lubrication outer cutoff gap / d_ij
    reference: str = ""
    #: 1: lubrication with the logarithmic shear and pump modes too (``lubricate/poly`` flaglog); on
    #: pairs of unequal spheres LAMMPS's log terms are not equal and opposite (see
    #: :func:`lubrication_pair_styles`), so there they are left out and only the squeeze term acts
    flaglog: int = 0
    #: 1: the one-body Fast Lubrication Dynamics terms of ``lubricate/poly`` (flagfld): a Stokes drag
    #: ``-6 pi eta0 a (v - u)`` on each sphere relative to the imposed shear flow, a rotational drag
    #: ``-8 pi eta0 a^3 (omega - Omega)`` and the isotropic (Einstein) stresslet ``-(20/3) pi eta0 a^3 E``
    flagfld: int = 0

    def as_dict(self) -> dict:
        """The protocol as a plain dict (what plans and results store)."""
        return asdict(self)


# the saturated references: the suspension references. Gaps in units of the mean radius a_ij = d_ij / 2 of the pair,
# as Ness & Sun state them: h_min = 0.001 a_ij, outer cutoff 0.05 a_ij
_NS2015 = Protocol(
    name="ns2015",
    mu=1.0,
    e_n=0.7,
    eta0_star=2.15e-4,
    diameters=(1.0, 1.4),
    polydispersity=0.0,
    h_min=0.0005,
    h_cut=0.025,
    flaglog=1,
    flagfld=0,
    reference="after Ness & Sun 2015, Phys. Rev. E 91, 012201: squeeze, shear and pump lubrication",
)


PROTOCOLS = {
    "dry": Protocol(
        name="dry",
        mu=0.5,
        e_n=0.7,
        eta0_star=0.0,
        diameters=(1.0,),
        polydispersity=0.05,
        reference="after Chialvo, Sun & Sundaresan 2012, Phys. Rev. E 85, 021305",
    ),
    "lubricated": Protocol(
        name="lubricated",
        mu=1.0,
        e_n=0.7,
        eta0_star=2.15e-4,
        diameters=(1.0, 1.4),
        polydispersity=0.0,
        reference="after Ness & Sun 2015, Phys. Rev. E 91, 012201",
    ),
    "ns2015": _NS2015,
    "ns2015-drag": replace(
        _NS2015,
        name="ns2015-drag",
        flagfld=1,
        reference="ns2015 plus a one-body Stokes drag relative to the imposed shear flow (the model's eq (26) damping)",
    ),
    "bidisperse-dry": Protocol(
        name="bidisperse-dry",
        mu=1.0,
        e_n=0.7,
        eta0_star=0.0,
        diameters=(1.0, 1.4),
        polydispersity=0.0,
        reference="dry partner of the ns2015 runs: the same packing, contacts and seed, no liquid",
    ),
}


def custom_protocol(
    base: str,
    *,
    name: str | None = None,
    mu: float | None = None,
    e_n: float | None = None,
    eta0_star: float | None = None,
    h_min: float | None = None,
) -> Protocol:
    """A protocol for the user's own material: ``base`` (``dry`` or ``lubricated``) with changed micro-parameters.

    Registered in :data:`PROTOCOLS` under ``name`` (default: derived from the changes), so that
    state points can refer to it; campaign plans store its definition and register it on load.
    ``h_min`` (a liquid's minimum gap, in units of the pair's mean diameter) must stay below
    the outer cutoff ``h_cut``.
    """
    if base not in BASE_NAMES:
        raise GranmixError(f"base protocol must be one of {', '.join(BASE_NAMES)}, got {base!r}")
    b = PROTOCOLS[base]
    mu = b.mu if mu is None else float(mu)
    e_n = b.e_n if e_n is None else float(e_n)
    eta0_star = b.eta0_star if eta0_star is None else float(eta0_star)
    if not (0 <= mu < 10):
        raise GranmixError(f"friction mu = {mu} outside [0, 10)")
    if not (0 < e_n <= 1):
        raise GranmixError(f"restitution e_n = {e_n} outside (0, 1]")
    wet = b.eta0_star > 0
    if not math.isfinite(eta0_star) or eta0_star < 0 or (not wet and eta0_star > 0) or (wet and eta0_star == 0):
        raise GranmixError(f"eta0* = {eta0_star} does not fit the base protocol {base!r}")
    h_min = b.h_min if h_min is None else h_min
    if isinstance(h_min, bool) or not isinstance(h_min, (int, float)) or not (0 < h_min < b.h_cut):
        raise GranmixError(f"minimum gap h_min = {h_min!r} must be a number in (0, h_cut = {b.h_cut:g})")
    if h_min != b.h_min and not wet:
        raise GranmixError(f"h_min = {h_min:g} is a lubrication cutoff; the base protocol {base!r} has no liquid")
    name = name or f"{base}-mu{mu:g}-e{e_n:g}" + (f"-eta{eta0_star:g}" if wet else "")
    proto = Protocol(
        name=name,
        mu=mu,
        e_n=e_n,
        eta0_star=eta0_star,
        diameters=b.diameters,
        polydispersity=b.polydispersity,
        h_min=float(h_min),
        h_cut=b.h_cut,
        flaglog=b.flaglog,
        flagfld=b.flagfld,
        reference=f"{b.reference}; micro-parameters changed by the user (base '{base}')",
    )
    register_protocol(proto, base)
    return proto


#: the built-in protocols a custom one can start from
BASE_NAMES = ("dry", "lubricated", "ns2015", "ns2015-drag", "bidisperse-dry")


BASES: dict = {b: b for b in BASE_NAMES}


def register_protocol(proto: Protocol, base: str) -> None:
    """Make ``proto`` known by name (an existing different definition under that name is an error).

    The name becomes part of every point's file names, so it must be a plain name
    (:func:`granmix._names.plain_name`).
    """
    from granmix._names import plain_name

    plain_name(proto.name, "protocol name")
    if proto.name in PROTOCOLS and PROTOCOLS[proto.name] != proto:
        raise GranmixError(f"protocol name {proto.name!r} is already defined differently")
    PROTOCOLS[proto.name] = proto
    BASES[proto.name] = base


#: protocol versions whose results are not valid, with the reason; they are refused for new runs
WITHDRAWN_VERSIONS = {
    3: "its later measurement segments ran as 'run N pre no post no', and without the set-up LAMMPS "
    "stops tallying the virial: the stresses of those segments are stale copies, not measurements "
    "(found 2026-12-12: runs of identical P_xy rows, and a collapse of the stress at a segment boundary)",
}


#: limits of one state point, with their reasons in the refusals
MAX_SEED = 20000
MAX_PARTICLES = 1_000_000
MAX_STRAIN = 1000.0
#: at most this many MD steps in one point (about two core-weeks at 1000 spheres)
MAX_STEPS_PER_POINT = 5_000_000_000


@dataclass(frozen=True)
class StatePoint:
    """One DEM job: protocol, concentration, dimensionless shear rate, seed, size and strains."""

    protocol: str
    nu: float
    shear_rate_star: float
    seed: int = 1
    n_particles: int = 1000
    transient_strain: float = 2.0
    measure_strain: float = 10.0
    samples_per_strain: int = 50  #: block-averaged output rows per unit strain
    dt_fraction: float = 0.02  #: time step as a fraction of the contact time t_c (1/50)
    #: 1: T as the mean of |v - u(y)|^2 / 3; 2: also the mean peculiar velocity (centre-of-mass drift),
    #: with T as the variance about it (a drift of the whole box is not agitation); 3: WITHDRAWN, as 2
    #: but with the later segments run as ``run N pre no post no``, which stops LAMMPS from tallying
    #: the virial, so the stresses of those segments are stale (see :data:`WITHDRAWN_VERSIONS`);
    #: 4: as 2, and the transient is checkpointed too (restart files ``restart.t<k>``), so that a
    #: long low-rate point stopped before its measurement resumes where it stopped;
    #: 5: as 4, with a ``run 0 post no`` before every ``write_restart``. In LAMMPS 29 Sep 2021 (the
    #: Debian build) ``write_restart`` re-maps the atoms and rebuilds the ghosts without rebuilding the
    #: neighbour list, so ``fix neigh/history`` packs the contact histories of the ghost pairs against
    #: stale indices (LAMMPS issue 3022). With ``newton off`` the two copies of a pair across the box
    #: boundary then disagree, their forces are no longer equal and opposite, and the box gains a net
    #: vertical velocity ``V_y`` at that step; Lees-Edwards remapping turns it into an ``x`` drift that
    #: grows as ``gammadot V_y t``, whose kinetic cross term ``rho nu U_x V_y`` inflates ``P_xy`` (and
    #: ``rho nu U_x^2`` inflates ``P_xx``). The set-up of ``run 0`` rebuilds the list first, so the
    #: restart finds the ghosts as they are (see ``docs/dem.md``, "The drift at segment boundaries");
    #: 6: as 5, and the series also records the stress by channel (kinetic, contacts, and for a
    #: liquid the lubrication as the pair total less the contacts), and the measurement writes
    #: :data:`SNAPSHOTS_PER_MEASUREMENT` snapshots of the positions and radii, from which the contact
    #: overlaps are measured (:mod:`granmix.dem.overlaps`); the physics is that of version 5;
    #: 7: as 6, with the lubrication of ``lubricate/poly/sheared`` (``lmp_granmix``,
    #: :mod:`granmix.dem.lammps_build`): LAMMPS's ``lubricate/poly`` adds the spin of the sheared flow
    #: as ``0.5 h_rate[5]``, a tilt *velocity*, so that its fluid turns ``L_y`` times too fast; the
    #: corrected style divides by the box length (``docs/lammps-lubricate-shear.md``). Versions up to 6
    #: of a protocol whose lubrication has tangential terms (:func:`needs_sheared_style`) are refused
    #: for new runs; dry and squeeze-only protocols are the same physics at 6 and 7
    protocol_version: int = 1
    extra: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        if not isinstance(self.protocol, str):
            raise GranmixError(f"DEM protocol {self.protocol!r} is not a name")
        for name in ("nu", "shear_rate_star", "transient_strain", "measure_strain", "dt_fraction"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise GranmixError(f"DEM state point {name} = {v!r} is not a number")
        for name in ("seed", "n_particles", "samples_per_strain", "protocol_version"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int):
                raise GranmixError(f"DEM state point {name} = {v!r} is not a whole number")
        if not (1 <= self.seed <= MAX_SEED):  # LAMMPS's random seeds are positive 32-bit integers
            raise GranmixError(
                f"DEM seed {self.seed}: seeds are whole numbers from 1 to {MAX_SEED} (the input derives LAMMPS "
                "seeds as seed * 104729 + 11, which must stay below 2^31)"
            )
        if self.samples_per_strain < 1:
            raise GranmixError(f"samples_per_strain = {self.samples_per_strain}: at least 1 per unit strain")
        if self.protocol not in PROTOCOLS:
            raise GranmixError(f"unknown DEM protocol {self.protocol!r}; known: {', '.join(PROTOCOLS)}")
        if not (0.05 <= self.nu <= 0.70):
            raise GranmixError(f"DEM state point nu = {self.nu} is outside the range 0.05..0.70 this protocol supports")
        if not (0 < self.shear_rate_star <= 10 and math.isfinite(self.shear_rate_star)):
            raise GranmixError(f"DEM shear rate gammadot* = {self.shear_rate_star} must be in (0, 10]")
        if not (50 <= self.n_particles <= MAX_PARTICLES):
            raise GranmixError(
                f"n_particles = {self.n_particles}: from 50 to {MAX_PARTICLES} (one job of this protocol; larger "
                "boxes need MPI ranks and a plan of their own)"
            )
        if self.protocol_version not in (1, 2, 3, 4, 5, 6, 7):
            raise GranmixError(f"protocol_version {self.protocol_version} not 1, 2, 3, 4, 5, 6 or 7")
        if (
            not (math.isfinite(self.transient_strain) and math.isfinite(self.measure_strain))
            or self.transient_strain < 0
            or self.measure_strain <= 0
        ):
            raise GranmixError(
                f"strains must be finite, the transient >= 0 and the measurement > 0: got transient "
                f"{self.transient_strain}, measurement {self.measure_strain}"
            )
        if self.transient_strain + self.measure_strain > MAX_STRAIN:
            raise GranmixError(
                f"strains {self.transient_strain} + {self.measure_strain}: at most {MAX_STRAIN:g} in all (a steady "
                "state needs a few; more is a typing error or a job that never ends)"
            )
        if not (0 < self.dt_fraction <= 0.1 and math.isfinite(self.dt_fraction)):
            raise GranmixError(
                f"dt_fraction = {self.dt_fraction}: the time step must be a fraction in (0, 0.1] of the contact time"
            )

    @property
    def key(self) -> str:
        """Stable file-name key of the point."""
        # a time step other than the default is part of the key (paired runs differ by it only)
        dt = "" if self.dt_fraction == 0.02 else f"_dt{self.dt_fraction:g}"
        return (
            f"{self.protocol}_nu{self.nu:.3f}_g{self.shear_rate_star:.0e}_s{self.seed}_N{self.n_particles}"
            f"_e{self.measure_strain:g}{dt}"
        ).replace("+", "")

    def as_dict(self) -> dict:
        """The point as a plain dict, without ``extra`` (what plans store; ``StatePoint(**d)`` reads it back)."""
        d = asdict(self)
        d.pop("extra")
        return d


def contact_constants(p: Protocol, dt_fraction: float) -> tuple[float, float, float]:
    """``(gamma_n, dt, t_c)``: the normal damping (1/time, LAMMPS gran/hooke convention ``F = k delta -
    m_eff gamma_n v``), the time step and the contact time of the lightest pair.
    """
    d_small = min(p.diameters) * (1.0 - p.polydispersity)
    d_mean = sum(p.diameters) / len(p.diameters)
    m_mean = math.pi / 6.0 * d_mean**3
    m_eff = m_mean / 2.0
    ln_e = math.log(p.e_n)
    gamma_n = -2.0 * ln_e * math.sqrt(1.0 / m_eff) / math.sqrt(math.pi**2 + ln_e**2)
    # contact time of the lightest pair sets the time step
    m_eff_small = math.pi / 6.0 * d_small**3 / 2.0
    omega2 = 1.0 / m_eff_small - gamma_n**2 / 4.0
    t_c = math.pi / math.sqrt(omega2)
    return gamma_n, dt_fraction * t_c, t_c


#: at most this many steps between two restart files of the measurement
SEGMENT_STEPS = 400_000


#: steps of the packing preparation runs: relax the insertion, compress, settle
PREPARATION_STEPS = (2000, 20000, 5000)


class MeasurementPlan(NamedTuple):
    """How a point's run is cut: steps, block averages, restart segments, time step and box."""

    n_transient: int  #: transient steps
    n_measure: int  #: measured steps (whole segments of whole blocks)
    block: int  #: steps per block-averaged output row
    sample_every: int  #: steps between samples within a block
    segment_steps: int  #: measured steps between restart files
    n_segments: int  #: restart segments of the measurement
    dt: float  #: time step
    box_length: float  #: edge of the cubic box before shear


def measurement_plan(point: StatePoint) -> MeasurementPlan:
    """The :class:`MeasurementPlan` of a point (a named tuple: it also unpacks in that order)."""
    p = PROTOCOLS[point.protocol]
    _, dt, _ = contact_constants(p, point.dt_fraction)
    L_target = _box_length(point)
    steps_per_strain = 1.0 / (point.shear_rate_star * dt)
    total = steps_per_strain * (point.transient_strain + point.measure_strain)
    if total > MAX_STEPS_PER_POINT:
        raise GranmixError(
            f"{point.key}: gammadot* = {point.shear_rate_star:g} over strain "
            f"{point.transient_strain + point.measure_strain:g} is {total:.3g} MD steps at dt = {dt:.3g}, more "
            f"than {MAX_STEPS_PER_POINT:.0e} (about two core-weeks); choose a higher rate or a shorter strain"
        )
    n_transient = max(1, int(round(point.transient_strain * steps_per_strain)))
    n_measure = max(1, int(round(point.measure_strain * steps_per_strain)))
    block = max(1, int(round(steps_per_strain / point.samples_per_strain)))
    sample_every = max(1, block // 20)
    block = (block // sample_every) * sample_every
    n_measure = max(block, (n_measure // block) * block)
    blocks_per_seg = max(1, SEGMENT_STEPS // block)
    n_blocks = n_measure // block
    n_segments = -(-n_blocks // blocks_per_seg)
    blocks_per_seg = -(-n_blocks // n_segments)  # even segments
    n_measure = blocks_per_seg * n_segments * block
    return MeasurementPlan(
        n_transient, n_measure, block, sample_every, blocks_per_seg * block, n_segments, dt, L_target
    )


def _box_length(point: StatePoint) -> float:
    p = PROTOCOLS[point.protocol]
    N = point.n_particles
    ntypes = len(p.diameters)
    counts = [N // ntypes + (1 if i < N % ntypes else 0) for i in range(ntypes)]
    vol_p = sum(c * math.pi / 6.0 * d**3 for c, d in zip(counts, p.diameters))
    if p.polydispersity:  # E[d^3] for d uniform in [1-w, 1+w] times d^3
        w = p.polydispersity
        vol_p *= ((1 + w) ** 4 - (1 - w) ** 4) / (8 * w)
    return (vol_p / point.nu) ** (1.0 / 3.0)


def transient_segments(point: StatePoint) -> list:
    """Step counts of the transient's runs: one run up to version 3, segments of at most
    :data:`SEGMENT_STEPS` (as even as possible) from version 4.
    """
    n_transient = measurement_plan(point).n_transient
    if point.protocol_version < 4:
        return [n_transient]
    n = -(-n_transient // SEGMENT_STEPS)
    return [n_transient // n + (1 if k < n_transient % n else 0) for k in range(n)]


def splits_log_terms(p: Protocol) -> bool:
    """Whether the log terms act on like pairs only (a second, squeeze-only style on unlike pairs).

    LAMMPS's ``lubricate/poly`` computes the force of a pair from each sphere's side with that
    sphere's radius (``h / a_i``, ``beta = a_j / a_i``). The squeeze term ``1/h`` comes out the
    same from both sides, but its log correction and the log shear term do not: for radii 0.5 and
    0.7 at a gap of 0.01 the two spheres get forces that differ by 4.6 % (squeeze) and 8.6 %
    (shear), measured with two spheres (``tests/dem/test_lubrication.py``). The pair then pushes
    on the fluid it does not model, the box's momentum is not conserved and it drifts (the
    data-plan pilot). Like pairs are exact.
    """
    return bool(p.flaglog) and len(set(p.diameters)) > 1


def lubrication_damping_per_step(p: Protocol, dt: float) -> float:
    """Largest ``c dt / m_red`` over the type pairs: the squeeze resistance at the minimum gap,
    ``c = 6 pi eta0 (a_i a_j / (a_i + a_j))^2 / h_min``, times the time step over the pair's
    reduced mass. An explicit step of a damper is stable only while this is below 2; the
    inputs are refused above 0.5 (a smaller ``dt_fraction`` is needed: about ``eta0* > 3e-3``).
    """
    if p.eta0_star <= 0:
        return 0.0
    worst = 0.0
    for di in p.diameters:
        for dj in p.diameters:
            ai, aj = di / 2.0, dj / 2.0
            h = p.h_min * (di + dj) / 2.0
            c = 6.0 * math.pi * p.eta0_star * (ai * aj / (ai + aj)) ** 2 / h
            mi, mj = math.pi / 6.0 * di**3, math.pi / 6.0 * dj**3
            worst = max(worst, c * dt * (mi + mj) / (mi * mj))
    return worst


def point_squeeze_damping(point: StatePoint) -> float:
    """:func:`lubrication_damping_per_step` of a point's protocol at its own time step."""
    p = PROTOCOLS[point.protocol]
    return lubrication_damping_per_step(p, contact_constants(p, point.dt_fraction)[1])


#: largest :func:`lubrication_damping_per_step` an input may have
MAX_DAMPING_PER_STEP = 0.5


def stable_dt_fraction(
    protocol: str, candidates: tuple[float, ...] = (0.02, 0.016, 0.008, 0.004, 0.002, 0.001)
) -> float:
    """The largest time step (as a fraction of ``t_c``) of ``candidates`` that keeps the squeeze
    damping of ``protocol`` stable (:data:`MAX_DAMPING_PER_STEP`): ``t_c / 50`` when it allows.
    """
    p = PROTOCOLS[protocol]
    for frac in candidates:
        if lubrication_damping_per_step(p, contact_constants(p, frac)[1]) <= MAX_DAMPING_PER_STEP:
            return frac
    raise GranmixError(
        f"protocol {protocol!r}: eta0* = {p.eta0_star:g} needs a time step below t_c * {candidates[-1]:g}"
    )


#: the first protocol version whose lubrication is ``lubricate/poly/sheared``
SHEARED_LUBRICATION_VERSION = 7
#: the version new plans use
CURRENT_PROTOCOL_VERSION = 7


def needs_sheared_style(p: Protocol) -> bool:
    """True if ``p``'s lubrication has terms that the spin of the sheared flow enters.

    The stock fluid vorticity is wrong by the factor ``L_y`` (``docs/lammps-lubricate-shear.md``).
    It enters the particle spin relative to the fluid, which acts through the tangential (shear
    and pump, ``flaglog = 1``) pair terms and the one-body rotational drag (``flagfld = 1``). The
    squeeze term acts along the line of centres, to which ``omega x r`` is normal, so a
    squeeze-only liquid (``flaglog = flagfld = 0``, the ``lubricated`` protocol) is not affected;
    ``tests/dem/test_sheared_lubrication.py`` checks both statements in a sheared box.
    """
    return p.eta0_star > 0 and bool(p.flaglog or p.flagfld)


def refuse_withdrawn(point: StatePoint) -> None:
    """Raise :class:`GranmixError` naming the point and the reason if its protocol version is withdrawn.

    Besides :data:`WITHDRAWN_VERSIONS`, a version before :data:`SHEARED_LUBRICATION_VERSION` of a
    protocol that :func:`needs_sheared_style` is refused: its deck names LAMMPS's stock
    ``lubricate/poly``, whose sheared fluid spins ``L_y`` times too fast.
    """
    if point.protocol_version in WITHDRAWN_VERSIONS:
        raise GranmixError(
            f"{point.key}: DEM protocol version {point.protocol_version} is withdrawn: "
            f"{WITHDRAWN_VERSIONS[point.protocol_version]}; plan the point with "
            f"protocol_version={CURRENT_PROTOCOL_VERSION}"
        )
    p = PROTOCOLS[point.protocol]
    if point.protocol_version < SHEARED_LUBRICATION_VERSION and needs_sheared_style(p):
        raise GranmixError(
            f"{point.key}: protocol {p.name!r} at version {point.protocol_version} lubricates with LAMMPS's "
            "stock lubricate/poly, whose sheared fluid spins L_y times too fast "
            f"(docs/lammps-lubricate-shear.md); plan the point with protocol_version={SHEARED_LUBRICATION_VERSION}"
        )


def input_hash(text: str) -> str:
    """SHA-256 (16 hex digits) of a LAMMPS input: a resume continues only the same input."""
    return hashlib.sha256(text.encode()).hexdigest()[:16]
