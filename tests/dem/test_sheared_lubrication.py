"""The lubrication of a sheared box, through the campaigns' code path (``fix deform ... remap v``, ``run 1``).

LAMMPS's ``lubricate/poly`` subtracts the spin of the streaming flow as ``0.5 h_rate[5]``, the tilt
*velocity* ``gammadot L_y``, where the vorticity is ``0.5 h_rate[5] / L_y`` (the same block divides
the strain rate ``Ef`` by ``L_y``). ``lmp_granmix``'s ``lubricate/poly/sheared`` divides it.

The expected values are not computed by the style under test: they come from the same pair at
rest in a fluid at rest (no ``fix deform``: the shearing branch does not run), moving as the sheared
flow would carry it. For a pair whose line of centres lies along the flow ``x``, the relative
surface velocity is the same in both frames, ``-(omega x) r = E r`` (see
:func:`granmix.dem.lubrication_checks.sheared_two_sphere_forces`), so the pair forces must agree
exactly, and must not depend on the box.
"""

from __future__ import annotations

import numpy as np
import pytest

from granmix._errors import GranmixError
from granmix.dem.lammps_build import SHEARED_STYLE, built_binary, patch_id
from granmix.dem.launch import LammpsNotFound, lammps_patch, refuse_uncorrected_lammps
from granmix.dem.lubrication_checks import sheared_two_sphere_forces
from granmix.dem.protocols import PROTOCOLS, StatePoint, refuse_withdrawn

pytestmark = pytest.mark.lammps

RTOL = 1e-6


@pytest.fixture(scope="module")
def lmp_granmix() -> str:
    exe = built_binary()
    if not exe.is_file():
        pytest.fail(f"{exe} is missing: build it with 'granmix dem install-lammps' (.ci/run does)")
    return str(exe)


def _close(a: np.ndarray, b: np.ndarray) -> bool:
    scale = np.max(np.abs(b))
    return scale > 0 and bool(np.all(np.abs(a - b) <= RTOL * scale))


def test_corrected_pair_force_and_torque_do_not_depend_on_the_box_and_equal_the_rest_frame(lmp_granmix):
    p = PROTOCOLS["ns2015"]  # squeeze, shear and pump on like pairs
    rest = sheared_two_sphere_forces(p, box_length=10, deform=False, style="lubricate/poly", lmp="lmp").as_array()
    assert np.max(np.abs(rest)) > 0  # the shear mode acts on a pair that spins with the flow
    for L in (5.0, 20.0):
        sheared = sheared_two_sphere_forces(p, box_length=L, style=SHEARED_STYLE, lmp=lmp_granmix).as_array()
        assert _close(sheared, rest), (L, sheared, rest)


def test_stock_lubricate_poly_fails_the_same_check_by_the_spin_error_its_tilt_rate_predicts():
    """The stock fluid spins at ``-gammadot L_y / 2`` instead of ``-gammadot / 2``: the sphere's spin
    relative to the fluid is off by ``gammadot (L_y - 1) / 2``, and the pair's tangential force, linear
    in that spin, is off by a term proportional to ``L_y - 1``.
    """
    p = PROTOCOLS["ns2015"]
    rest = sheared_two_sphere_forces(p, box_length=10, deform=False, style="lubricate/poly", lmp="lmp")
    stock = {L: sheared_two_sphere_forces(p, box_length=L, style="lubricate/poly", lmp="lmp") for L in (5.0, 20.0)}
    err5 = stock[5.0].force_1[1] - rest.force_1[1]
    err20 = stock[20.0].force_1[1] - rest.force_1[1]
    assert abs(err5) > 1.0 * abs(rest.force_1[1])  # fails the check by more than the force itself
    assert err20 / err5 == pytest.approx((20.0 - 1.0) / (5.0 - 1.0), rel=RTOL)


def test_one_body_drag_vanishes_on_a_sphere_that_moves_and_spins_with_the_flow(lmp_granmix):
    """``ns2015-drag`` adds ``-6 pi eta a (v - u)`` and ``-8 pi eta a^3 (omega - Omega)``: zero for an
    affine sphere, so its forces are the pair terms of ``ns2015`` alone; the stock style leaves a torque.
    """
    pair_only = sheared_two_sphere_forces(
        PROTOCOLS["ns2015"], box_length=10, deform=False, style="lubricate/poly", lmp="lmp"
    ).as_array()
    drag = PROTOCOLS["ns2015-drag"]
    for L in (5.0, 20.0):
        got = sheared_two_sphere_forces(drag, box_length=L, style=SHEARED_STYLE, lmp=lmp_granmix).as_array()
        assert _close(got, pair_only), (L, got, pair_only)
    unlike = sheared_two_sphere_forces(drag, box_length=5.0, diameters=(1.0, 1.4), style="lubricate/poly", lmp="lmp")
    assert abs(unlike.torque_1[2]) > 0  # squeeze-only unlike pair: the stock torque is the drag's alone
    fixed = sheared_two_sphere_forces(drag, box_length=5.0, diameters=(1.0, 1.4), style=SHEARED_STYLE, lmp=lmp_granmix)
    assert np.max(np.abs(fixed.as_array())) == 0.0


def test_squeeze_only_lubrication_is_the_same_in_the_stock_and_the_corrected_style(lmp_granmix):
    """The squeeze acts along the line of centres, to which ``omega x r`` is normal: the ``lubricated``
    protocol (squeeze only) is not touched by the fault. A pair at 45 degrees is squeezed by the flow.
    """
    p = PROTOCOLS["lubricated"]
    for L in (5.0, 20.0):
        stock = sheared_two_sphere_forces(p, box_length=L, angle_deg=45, style="lubricate/poly", lmp=lmp_granmix)
        fixed = sheared_two_sphere_forces(p, box_length=L, angle_deg=45, style=SHEARED_STYLE, lmp=lmp_granmix)
        assert np.linalg.norm(fixed.force_1) > 0
        assert _close(stock.as_array(), fixed.as_array())


def test_lmp_granmix_reports_its_patch_and_the_stock_binary_none(lmp_granmix):
    assert lammps_patch(lmp_granmix) == f"{SHEARED_STYLE} {patch_id()}"
    assert lammps_patch("lmp") is None
    assert refuse_uncorrected_lammps(lmp_granmix).endswith(patch_id())
    with pytest.raises(LammpsNotFound, match="stock LAMMPS.*granmix dem install-lammps") as exc:
        refuse_uncorrected_lammps("lmp")
    assert "\n" not in str(exc.value)


def test_version_6_decks_of_tangential_lubrication_are_refused_and_version_7_names_the_corrected_style():
    with pytest.raises(GranmixError, match="protocol_version=7"):
        refuse_withdrawn(StatePoint("ns2015", 0.5, 1e-3, n_particles=100, protocol_version=6))
    refuse_withdrawn(StatePoint("lubricated", 0.5, 1e-3, n_particles=100, protocol_version=6))  # squeeze only
    from granmix.dem.deck import write_input

    text = write_input(StatePoint("ns2015", 0.5, 1e-3, n_particles=100, protocol_version=7))
    assert f"{SHEARED_STYLE} 0.000215 1 0" in text
    assert "lubricate/poly 0" not in text  # no stock instance left in the deck


def test_the_box_shape_run_of_a_cube_repeats_the_campaign_run_and_measures_the_spin(lmp_granmix, tmp_path):
    """``sheared_box_run`` changes the box and adds the mean spin to the series, nothing else: in the
    point's own cube it repeats the campaign's trajectory (the same ``tau*`` to the last digit)."""
    from granmix.dem.lubrication_checks import sheared_box_run
    from granmix.dem.plan import plan_campaign
    from granmix.dem.protocols import measurement_plan
    from granmix.dem.runner import run_campaign

    pt = StatePoint(
        "ns2015",
        0.5,
        1e-2,
        n_particles=100,
        transient_strain=0.2,
        measure_strain=0.4,
        protocol_version=7,
        dt_fraction=0.016,
    )
    plan_campaign(tmp_path / "c", [pt])
    (done,) = run_campaign(tmp_path / "c", jobs=1, progress=False)["done"]
    L = measurement_plan(pt).box_length
    cube = sheared_box_run(pt, (L, L, L), lmp=lmp_granmix)
    assert cube["tau_star"] == done["tau_star"] and cube["p_star"] == done["p_star"]
    assert np.isfinite(cube["spin_ratio"]) and cube["spin_ratio_sem"] > 0
    with pytest.raises(GranmixError, match="is not the point's"):
        sheared_box_run(pt, (L, L, 2 * L), lmp=lmp_granmix)
