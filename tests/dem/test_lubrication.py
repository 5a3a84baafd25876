"""The saturated reference: what LAMMPS's lubrication does, checked on two spheres and a short sheared box.

Expected values come from stated laws: the Ball & Melrose squeeze force, the Jeffrey & Onishi
(1984) resistance X11A of two equal spheres (``1/(4 xi) + (9/40) ln(1/xi) + (3/112) xi ln(1/xi)``,
``xi = h / a``), Stokes drag ``6 pi eta a v``, and Newton's third law.
"""

import math
import shutil

import numpy as np
import pytest

from granmix.dem.deck import write_input
from granmix.dem.lubrication_checks import (
    ball_melrose_squeeze_force,
    stokes_drag_force,
    stress_split,
    two_sphere_forces,
)
from granmix.dem.protocols import (
    MAX_DAMPING_PER_STEP,
    PROTOCOLS,
    StatePoint,
    contact_constants,
    custom_protocol,
    lubrication_damping_per_step,
)

needs_lammps = pytest.mark.skipif(
    shutil.which("lmp") is None, reason="LAMMPS (lmp) not installed: apt-get install -y lammps"
)

ETA = PROTOCOLS["ns2015"].eta0_star


@needs_lammps
@pytest.mark.lammps
@pytest.mark.parametrize("diameters", [(1.0, 1.0), (1.0, 1.4), (1.4, 1.4)])
def test_squeeze_only_force_between_two_spheres_is_ball_melrose_and_equal_and_opposite(diameters):
    f = two_sphere_forces(PROTOCOLS["lubricated"], diameters=diameters, gap=0.01, velocity=(1.0, 0, 0))
    expected = ball_melrose_squeeze_force(
        diameters[0] / 2, diameters[1] / 2, PROTOCOLS["lubricated"].eta0_star, 0.01, 1.0
    )
    assert f.force_1[0] == pytest.approx(-expected, rel=1e-8)
    assert f.force_2[0] == pytest.approx(expected, rel=1e-8)


@needs_lammps
@pytest.mark.lammps
def test_log_terms_of_equal_spheres_follow_jeffrey_onishi_x11a():
    a, gap = 0.5, 0.01
    xi = gap / a
    x11a = 1 / (4 * xi) + 9 / 40 * math.log(1 / xi) + 3 / 112 * xi * math.log(1 / xi)
    f = two_sphere_forces(PROTOCOLS["ns2015"], diameters=(1.0, 1.0), gap=gap, velocity=(1.0, 0, 0))
    assert f.force_2[0] == pytest.approx(6 * math.pi * ETA * a * x11a, rel=1e-8)
    assert f.force_1[0] == pytest.approx(-f.force_2[0], rel=1e-12)


@needs_lammps
@pytest.mark.lammps
@pytest.mark.parametrize("velocity", [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0)])
def test_lammps_log_terms_are_not_reciprocal_for_unequal_spheres(velocity):
    """The finding behind the split: lubricate/poly with flaglog = 1, radii 0.5 and 0.7, computed
    from each sphere's side, gives forces that are not equal and opposite (momentum is lost)."""
    f = two_sphere_forces(PROTOCOLS["ns2015"], diameters=(1.0, 1.4), gap=0.01, velocity=velocity, split_log_terms=False)
    k = int(np.argmax(np.abs(velocity)))
    net = abs(f.force_1[k] + f.force_2[k]) / abs(f.force_2[k])
    assert net > 0.03  # measured: 4.6 % (squeeze), 8.6 % (shear)


@needs_lammps
@pytest.mark.lammps
@pytest.mark.parametrize("name", ["ns2015", "ns2015-drag"])
@pytest.mark.parametrize(
    "velocity,omega", [((1.0, 0, 0), (0, 0, 0)), ((0, 1.0, 0), (0, 0, 0)), ((0, 0, 0), (0, 0, 1.0))]
)
def test_protocol_lubrication_between_unequal_spheres_conserves_momentum(name, velocity, omega):
    """With the split (log terms on like pairs only) the pair forces are equal and opposite."""
    p = PROTOCOLS[name]
    f = two_sphere_forces(p, diameters=(1.0, 1.4), gap=0.01, velocity=velocity, omega=omega)
    drag = stokes_drag_force(0.5, ETA, 1.0) if p.flagfld and any(velocity) else 0.0
    k = int(np.argmax(np.abs(velocity))) if any(velocity) else 1
    # the one-body drag acts on sphere 1 only (sphere 2 is at rest): take it out of the balance
    lub_1 = f.force_1[k] + (drag if any(velocity) else 0.0)
    assert lub_1 == pytest.approx(-f.force_2[k], rel=1e-9, abs=1e-12)


@needs_lammps
@pytest.mark.lammps
def test_one_body_drag_on_a_lone_sphere_is_stokes_drag_applied_once():
    # gap beyond every cutoff: no pair term, only the drag (the split has two styles: once, not twice)
    f = two_sphere_forces(PROTOCOLS["ns2015-drag"], diameters=(1.0, 1.4), gap=1.0, velocity=(0.3, 0, 0))
    assert f.force_1[0] == pytest.approx(-stokes_drag_force(0.5, ETA, 0.3), rel=1e-9)
    assert f.force_2[0] == 0.0
    f = two_sphere_forces(PROTOCOLS["ns2015"], diameters=(1.0, 1.4), gap=1.0, velocity=(0.3, 0, 0))
    assert f.force_1[0] == 0.0


@needs_lammps
@pytest.mark.lammps
@pytest.mark.parametrize("name", ["lubricated", "ns2015"])
def test_lubrication_virial_is_tallied_in_compute_pressure(name):
    gap = 0.01
    f = two_sphere_forces(PROTOCOLS[name], diameters=(1.0, 1.4), gap=gap, velocity=(1.0, 0, 0))
    r = 1.2 + gap  # sphere 2 on the x axis: W_xx = x_2 F_2x + x_1 F_1x with x_1 = 0
    assert f.virial[0] == pytest.approx(r * f.force_2[0], rel=1e-8)
    assert f.virial[0] > 0


def test_cutoffs_are_in_units_of_the_pair_mean_radius_as_ness_and_sun_state_them():
    p = PROTOCOLS["ns2015"]
    # h_min = 0.001 a_ij and h_c = 0.05 a_ij, a_ij = d_ij / 2: in units of d_ij half of that
    assert p.h_min == pytest.approx(0.001 / 2) and p.h_cut == pytest.approx(0.05 / 2)
    text = write_input(StatePoint("ns2015", 0.55, 1e-3, n_particles=100, protocol_version=7))
    # d_12 = 1.2: 1.2 (1 + 0.0005), 1.2 (1 + 0.025)
    assert "pair_coeff 1 2 lubricate/poly/sheared 2 1.2006 1.23" in text


def test_time_step_that_would_make_the_squeeze_damping_unstable_is_refused():
    p = custom_protocol("ns2015", name="ns2015-check-eta6.45e-3", eta0_star=6.45e-3)
    dt = contact_constants(p, 0.02)[1]
    # independent: 6 pi eta (a_i a_j/(a_i+a_j))^2 / h_min * dt / m_red for the 1-1 pair
    a, m = 0.5, math.pi / 6
    c = 6 * math.pi * 6.45e-3 * (a * a / (2 * a)) ** 2 / (0.0005 * 1.0)
    assert lubrication_damping_per_step(p, dt) >= c * dt / (m / 2) * (1 - 1e-12)
    with pytest.raises(ValueError, match="dt_fraction <="):
        write_input(StatePoint(p.name, 0.55, 1e-3, n_particles=100, protocol_version=7))
    ok = StatePoint(p.name, 0.55, 1e-3, n_particles=100, protocol_version=7, dt_fraction=0.005)
    assert lubrication_damping_per_step(p, contact_constants(p, 0.005)[1]) <= MAX_DAMPING_PER_STEP
    assert "lubricate/poly/sheared 0.00645 1 0" in write_input(ok)


@needs_lammps
@pytest.mark.lammps
def test_lubrication_stress_as_pair_total_less_contacts_equals_the_style_measured_by_name():
    """The split of the suspension protocols measures lubrication as (all pairs) - (contacts);
    where one lubrication style can be named (protocol 'lubricated') both must agree."""
    pt = StatePoint(
        "lubricated", 0.55, 1e-3, n_particles=100, transient_strain=0.2, measure_strain=0.4, protocol_version=4
    )
    s = stress_split(pt)
    assert s["n_rows"] > 5
    # the series holds 6 significant digits: the difference of two columns is good to about 1e-5 of them
    tol = 1e-5 * (abs(s["tau_contacts"]) + abs(s["tau_lubrication_direct"]))
    assert s["tau_lubrication"] == pytest.approx(s["tau_lubrication_direct"], abs=tol)
    assert s["tau_contacts"] != 0 and s["tau_lubrication_direct"] != 0
