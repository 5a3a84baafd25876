"""The drift of the DEM box at checkpoints (protocol version 5) and the flag on results that carry it.

Found 2026-12-13 in the friction series: with LAMMPS 29 Sep 2021 and ``newton off``, a
``write_restart`` between two runs gave the box a net vertical velocity ``V_y`` (0.034 for
``mu = 1``, ``nu = 0.602``, ``gammadot* = 1e-3``); Lees-Edwards remapping turned it into an ``x``
drift ``U_x = -gammadot* V_y t``, and the kinetic cross term ``nu U_x V_y`` raised ``-P_xy`` by 80 %
over the measurement. ``docs/dem.md``, "The drift at segment boundaries", has the runs.
"""

import json
import math
import shutil

import numpy as np
import pandas as pd
import pytest

from granmix.data.dataset import flagged
from granmix.dem.deck import write_input, write_resume_input
from granmix.dem.protocols import StatePoint
from granmix.dem.records import DRIFT_LIMIT, drift_flags, drift_stress_fraction, point_to_record


def _lines(text):
    return [ln.strip() for ln in text.splitlines() if ln.strip()]


def test_from_version_5_every_checkpoint_follows_a_run_0_that_rebuilds_the_neighbour_list():
    for pt in (StatePoint("dry", 0.6, 1e-3, protocol_version=5), StatePoint("dry", 0.6, 1e-4, protocol_version=5)):
        for text in (write_input(pt), write_resume_input(pt, 0, from_transient_segment=1)):
            lines = _lines(text)
            idx = [i for i, ln in enumerate(lines) if ln.startswith("write_restart")]
            assert idx, "a segmented run writes checkpoints"
            assert all(lines[i - 1] == "run 0 post no" for i in idx)
    v4 = _lines(write_input(StatePoint("dry", 0.6, 1e-3, protocol_version=4)))
    assert "run 0 post no" not in v4  # version 4 inputs stay as they were run (their hashes are recorded)


def _result(nu=0.6, p_star=0.02, drift=None, warnings=()):
    r = {
        "point": StatePoint("dry", nu, 1e-3, protocol_version=4).as_dict(),
        "key": "k",
        "status": "done",
        "input_sha256_16": "0",
        "wall_time_s": 1.0,
        "strain_window": [2, 22],
        "warnings": list(warnings),
    }
    for q, v in (("tau_star", 0.008), ("p_star", p_star), ("stress_ratio", 0.4), ("T_star", 1e-5)):
        r.update({q: v, f"{q}_sem": 0.01 * v, f"{q}_tau_int_strain": 0.1, f"{q}_n_blocks": 20})
    if drift is not None:
        r["drift_speed_mean"] = drift
    return r


def test_the_drift_fraction_is_the_kinetic_stress_nu_u2_over_3_of_the_mean_drift_speed():
    # rho_p = 1: a drift U of every grain adds rho_p nu U_x^2 to P_xx, at least nu U^2 / 3 to p*
    r = _result(nu=0.6, p_star=0.02, drift=0.05)
    assert drift_stress_fraction(r) == pytest.approx(0.6 * 0.05**2 / 3 / 0.02)
    assert drift_stress_fraction(_result()) is None  # version 1 results record no drift


def test_a_point_whose_drift_carries_one_percent_of_p_is_flagged_and_left_out_like_a_non_stationary_one():
    u_limit = math.sqrt(3 * DRIFT_LIMIT * 0.02 / 0.6)  # the drift speed at the limit
    below, above = _result(drift=0.9 * u_limit), _result(drift=1.1 * u_limit)
    assert drift_flags(below) == [] and drift_flags(_result()) == []
    assert set(drift_flags(above)) == {"tau_star drift-biased", "p_star drift-biased", "stress_ratio drift-biased"}
    rows = pd.DataFrame([point_to_record(r) for r in (below, above, _result(warnings=["tau_star non-stationary: x"]))])
    assert float(rows["drift_stress_fraction"].iloc[1]) == pytest.approx(1.21 * DRIFT_LIMIT, rel=1e-2)
    assert rows["drift_stress_fraction"].iloc[2] == "not recorded"  # never a made-up number
    assert flagged(rows, "tau_star").tolist() == [False, True, True]
    assert flagged(rows, "T_star").tolist() == [False, False, False]  # T is measured about the drift


def test_every_drifting_point_the_campaigns_ran_is_flagged_and_no_shipped_row_carries_one_unflagged():
    from pathlib import Path

    from granmix.data import list_datasets, load

    # the drifting results themselves: the version 4 friction campaign keeps them (30 of its 117
    # points); the version 6 re-run replaced them in the shipped datasets one by one
    root = Path(__file__).resolve().parents[2]
    done = [json.loads(p.read_text()) for p in sorted((root / "campaigns/friction/points").glob("*.json"))]
    rows = pd.DataFrame([point_to_record(r) for r in done if r.get("status") == "done"])
    big = pd.to_numeric(rows["drift_stress_fraction"], errors="coerce").fillna(0) >= DRIFT_LIMIT
    assert big.sum() >= 10, "the version 4 friction campaign is the record of the drift; it must keep its points"
    for q in ("tau_star", "p_star", "stress_ratio"):
        assert np.all(flagged(rows, q)[big.to_numpy()]), q
    # and every shipped DEM dataset (whichever still has such a row) leaves it out
    for did in (d["id"] for d in list_datasets() if d["id"].startswith("granmix-dem-")):
        t = load(did).table
        if "drift_stress_fraction" not in t:
            continue
        big = pd.to_numeric(t["drift_stress_fraction"], errors="coerce").fillna(0) >= DRIFT_LIMIT
        assert np.all(flagged(t, "tau_star")[big.to_numpy()]), did


@pytest.mark.slow
@pytest.mark.lammps
def test_version_4_checkpoint_gives_the_box_a_drift_and_version_5_does_not(tmp_path):
    """The state where the drift was found, with a one-strain measurement: version 4 drifts (its
    mean drift speed over the strain is ~gammadot* V_y t ~ 0.02), version 5 keeps it at the noise
    level (~1e-5). About two minutes of LAMMPS; run with --run-slow."""
    from granmix.dem.launch import lammps_binary
    from granmix.dem.plan import plan_campaign
    from granmix.dem.protocols import custom_protocol
    from granmix.dem.runner import run_campaign

    if shutil.which("lmp") is None:
        pytest.skip("LAMMPS not installed")
    lammps_binary(None)
    proto = custom_protocol("dry", name="dry-mu1", mu=1.0).name
    drift = {}
    for version in (4, 5):
        folder = tmp_path / f"v{version}"
        pt = StatePoint(proto, 0.602, 1e-3, measure_strain=1.0, protocol_version=version)
        plan_campaign(folder, [pt])
        run_campaign(folder, jobs=1, progress=False)
        res = json.loads((folder / "points" / f"{pt.key}.json").read_text())
        drift[version] = res["drift_speed_mean"]
    assert drift[4] > 1e-3 and drift[5] < 1e-4 and drift[4] > 100 * drift[5], drift
