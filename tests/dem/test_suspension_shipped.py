"""The saturated reference: physical claims checked on the shipped suspension-reference datasets (our DEM)."""

import numpy as np
import pytest

import granmix.data as gd
from granmix.analysis.suspension import suspension_frame
from granmix.data.dataset import flagged

PAIRED = "granmix-dem-paired-ns2015-eta0.00215"


def test_lubrication_adds_shear_stress_to_the_same_packing_above_nu_c():
    """A liquid only dissipates: the lubricated run of a pair carries more shear stress than its dry partner."""
    ds = gd.load(PAIRED)
    t = ds.table[(ds.table["nu"] > ds.material.nu_c) & ~flagged(ds.table, "tau_star")]
    assert len(t) >= 2
    assert (t["delta_tau_star"] > 2 * t["delta_tau_star_sem"]).all(), t[["nu", "delta_tau_star", "delta_tau_star_sem"]]


def test_the_one_body_drag_makes_the_suspension_more_viscous_than_lubrication_alone():
    """ns2015-drag adds a dissipation to ns2015 at the same state: eta_r must not fall (nu = 0.50, St = 0.465)."""
    base = suspension_frame([gd.load("granmix-dem-ns2015-eta0.00215")])
    drag = suspension_frame([gd.load("granmix-dem-ns2015-drag-eta0.00215")])
    pick = lambda f: f[np.isclose(f["nu"], 0.50) & np.isclose(f["shear_rate_star"], 1e-3)].iloc[0]  # noqa: E731
    a, b = pick(base), pick(drag)
    assert b["eta_r"] - a["eta_r"] > 3 * np.hypot(a["eta_r_sem"], b["eta_r_sem"])


def test_the_dry_partners_jam_where_table_1_puts_nu_c_for_mu_1():
    """Table 1: nu_c = 0.582 for mu = 1 (Ness & Sun's bidisperse packing); the fit of p* = a (nu - nu_J)^(2/3)
    to our dry partners (the same bidisperse packing, mu = 1) must land within 0.005 of it."""
    jam = gd.load("granmix-dem-bidisperse-dry").metadata["provenance"]["jamming_point"]
    assert jam["nu_J"] == pytest.approx(0.582, abs=0.005)
    assert jam["nu_J_low"] <= jam["nu_J"] <= jam["nu_J_high"]


@pytest.mark.parametrize("variant", ["ns2015", "ns2015-drag"])
def test_every_shipped_saturated_reference_carries_its_acceptance_checks(variant):
    ds = gd.load(f"granmix-dem-{variant}-eta0.00215")
    block = ds.metadata["suspension_reference"]
    assert block["variant"] == variant and block["role"]
    assert set(block["acceptance"]) == {"viscous_limit", "increases_with_nu", "boyer_factor_2"}
    # the agitation is a finding about the model (eq (26)), with the model's number beside the data's
    assert block["model_findings"]["agitation"]["points"][0]["model"] > 0
    assert all(c["text"] for c in block["acceptance"].values())


def test_the_superseded_squeeze_only_reference_says_what_replaces_it_and_why():
    meta = gd.load("granmix-dem-lubricated").metadata
    assert "granmix-dem-ns2015" in meta["superseded_by"] and "Boyer" in meta["superseded_because"]
