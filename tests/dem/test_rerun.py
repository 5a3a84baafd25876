"""A campaign re-run at protocol version 6 supersedes its original point by point (granmix.dem.rerun)."""

import json

import numpy as np
import pytest

import granmix.data as gd
from granmix._errors import GranmixError
from granmix.dem.collect import collect_dataset
from granmix.dem.paired import pair_results
from granmix.dem.plan import campaign_status, load_plan, plan_campaign, result_path, write_json_atomic
from granmix.dem.protocols import StatePoint
from granmix.dem.rerun import plan_rerun, rerun_comparison, rerun_folder


def _write_result(folder, pt, tau, sem, *, acf):
    res = {
        "point": pt.as_dict(),
        "key": pt.key,
        "status": "done",
        "input_sha256_16": f"v{pt.protocol_version}",
        "lammps_version": "x",
        "host": "h",
        "platform": "p",
        "protocol": {},
        "wall_time_s": 100.0,
        "strain_window": [2, 12],
        "dt": 0.03,
        "steps_measured": 10,
        "warnings": [],
    }
    for q, v, e in (("tau_star", tau, sem), ("p_star", 10 * tau, 10 * sem), ("stress_ratio", 0.1, 1e-3)):
        res.update({q: v, f"{q}_sem": e, f"{q}_tau_int_strain": 0.1, f"{q}_n_blocks": 20})
    res.update(T_star=1e-5, T_star_sem=1e-7, T_star_tau_int_strain=0.1, T_star_n_blocks=20)
    if acf:  # a version 6 result names its rule
        res["sem_method"] = "sqrt(var tau / n), tau = 1 + 2 sum rho (emcee.autocorr.integrated_time)"
    write_json_atomic(result_path(folder, pt), res)


@pytest.fixture
def original(tmp_path):
    """A finished campaign of three dry points at version 2 (the old error rule)."""
    pts = [StatePoint("dry", nu, 1e-3, n_particles=200, protocol_version=2) for nu in (0.55, 0.58, 0.60)]
    folder = tmp_path / "dry"
    plan_campaign(folder, pts)
    for pt, tau in zip(pts, (1.0e-3, 2.0e-3, 4.0e-3)):
        _write_result(folder, pt, tau, 0.01 * tau, acf=False)
    return folder, pts


def test_a_rerun_plans_every_point_again_at_version_6_and_links_both_plans(original):
    folder, pts = original
    path = plan_rerun(folder)
    assert path.parent == rerun_folder(folder) == folder.with_name("dry-v6")
    rerun = load_plan(path.parent)
    assert [StatePoint(**p) for p in rerun["points"]] == [
        StatePoint("dry", pt.nu, 1e-3, n_particles=200, protocol_version=6) for pt in pts
    ]
    assert rerun["rerun_of"] == "dry" and load_plan(folder)["superseded_by"] == "dry-v6"
    before = path.read_text()
    plan_rerun(folder)  # planning again adds nothing
    assert path.read_text() == before


def test_until_a_rerun_point_finishes_the_original_result_is_shipped(original):
    folder, pts = original
    plan_rerun(folder)
    st = campaign_status(folder)
    assert st["superseded"] == [] and [r["point"]["protocol_version"] for r in st["done"]] == [2, 2, 2]


def test_a_finished_rerun_point_replaces_the_original_row_and_says_its_error_rule(original, tmp_path):
    folder, pts = original
    v6 = plan_rerun(folder).parent
    new = StatePoint("dry", 0.58, 1e-3, n_particles=200, protocol_version=6)
    _write_result(v6, new, 2.05e-3, 0.025 * 2.0e-3, acf=True)  # errors 2.5 times the old ones
    st = campaign_status(folder)
    assert st["superseded"] == [new.key]
    assert [r["point"]["protocol_version"] for r in st["done"]] == [2, 6, 2]
    assert campaign_status(folder, follow_rerun=False)["done"][1]["point"]["protocol_version"] == 2
    d = gd.read_dataset(collect_dataset(folder, dataset_id="x", out_root=tmp_path / "ds"))
    t = d.table.sort_values("nu")
    assert t["sem_method"].tolist() == ["blocks-1tau", "acf", "blocks-1tau"]
    assert t["tau_star"].tolist() == pytest.approx([1.0e-3, 2.05e-3, 4.0e-3])
    rerun = d.metadata["provenance"]["rerun"]
    assert rerun["rows_by_rerun"] == 1 and rerun["n_points"] == 3
    assert rerun["median_sem_ratio"]["tau_star"] == pytest.approx(2.5)
    assert "by row" in d.metadata["uncertainty"]["tau_star"]["source"]  # two rules in one table, said so


def test_a_version_6_column_that_only_the_rerun_rows_recorded_is_left_out_and_said_so(original, tmp_path):
    folder, _ = original
    v6 = plan_rerun(folder).parent
    new = StatePoint("dry", 0.58, 1e-3, n_particles=200, protocol_version=6)
    _write_result(v6, new, 2.0e-3, 5e-5, acf=True)
    res = json.loads(result_path(v6, new).read_text())
    write_json_atomic(result_path(v6, new), dict(res, contacts_per_particle=4.1))
    d = gd.read_dataset(collect_dataset(folder, dataset_id="x", out_root=tmp_path / "ds"))
    assert "contacts_per_particle" not in d.table  # never an empty cell for the two original rows
    assert "1 of 3 rows" in d.metadata["provenance"]["columns_left_out"]["contacts_per_particle"]


def test_the_rerun_comparison_gives_the_error_ratio_and_the_shift_in_combined_errors(original):
    folder, _ = original
    v6 = plan_rerun(folder).parent
    assert rerun_comparison(folder)["n_rerun"] == 0
    # the old run: 2.0e-3 +- 2e-5; the new: +- 5e-5, shifted by one combined error hypot(5e-5, 2e-5)
    shift = float(np.hypot(5e-5, 2e-5))
    new = StatePoint("dry", 0.58, 1e-3, n_particles=200, protocol_version=6)
    _write_result(v6, new, 2.0e-3 + shift, 5e-5, acf=True)
    c = rerun_comparison(folder)
    assert c["n_rerun"] == 1 and c["n_points"] == 3 and c["rerun"] == "dry-v6"
    assert c["median_sem_ratio"]["tau_star"] == pytest.approx(2.5)
    assert c["rms_shift_z"]["tau_star"] == pytest.approx(1.0)
    assert c["states"][0]["nu"] == pytest.approx(0.58)


def test_a_campaign_without_a_rerun_has_no_comparison(original):
    folder, _ = original
    assert rerun_comparison(folder) is None


def test_a_rerun_of_a_rerun_and_a_foreign_folder_are_refused(original):
    folder, _ = original
    v6 = plan_rerun(folder).parent
    with pytest.raises(GranmixError, match="is itself a re-run"):
        plan_rerun(v6)
    other = folder.with_name("mine")
    plan_campaign(other, [StatePoint("dry", 0.5, 1e-2, n_particles=200)])
    plan = json.loads((other / "campaign.json").read_text())
    (folder.with_name("mine-v6")).mkdir()
    write_json_atomic(folder.with_name("mine-v6") / "campaign.json", dict(plan, name="mine-v6"))
    with pytest.raises(GranmixError, match="not the re-run of 'mine'"):
        plan_rerun(other)


def test_a_superseded_by_that_names_a_folder_which_is_not_its_rerun_is_an_error(original):
    folder, _ = original
    plan_rerun(folder)
    plan = json.loads((folder / "campaign.json").read_text())
    write_json_atomic(folder / "campaign.json", dict(plan, superseded_by="dry"))  # itself: not a re-run
    with pytest.raises(GranmixError, match="not its re-run"):
        campaign_status(folder)


def test_a_pair_is_formed_by_one_deck_the_original_pair_until_both_partners_are_rerun(tmp_path):
    lub = StatePoint("lubricated", 0.58, 1e-3, n_particles=200, protocol_version=4)  # squeeze only: v4 is allowed
    dry = StatePoint("bidisperse-dry", 0.58, 1e-3, n_particles=200, protocol_version=4)
    folder = tmp_path / "susp"
    plan_campaign(folder, [lub, dry])
    _write_result(folder, lub, 3.0e-3, 3e-5, acf=False)
    _write_result(folder, dry, 2.0e-3, 2e-5, acf=False)
    v6 = plan_rerun(folder).parent
    _write_result(v6, StatePoint(**dict(lub.as_dict(), protocol_version=6)), 3.1e-3, 4e-5, acf=True)
    (pair,) = pair_results(folder, "lubricated", "bidisperse-dry")
    assert [r["point"]["protocol_version"] for r in pair] == [4, 4]  # the dry partner is not re-run yet
    _write_result(v6, StatePoint(**dict(dry.as_dict(), protocol_version=6)), 2.1e-3, 3e-5, acf=True)
    (pair,) = pair_results(folder, "lubricated", "bidisperse-dry")
    assert [r["point"]["protocol_version"] for r in pair] == [6, 6]
    assert pair[0]["tau_star"] - pair[1]["tau_star"] == pytest.approx(1.0e-3)


def test_running_a_superseded_campaign_is_refused_with_the_folder_to_run_instead(original, capsys):
    from granmix.cli import main

    folder, _ = original
    plan_rerun(folder)
    assert main(["dem", "run", str(folder)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "superseded by its re-run 'dry-v6'" in err[0] and str(folder.with_name("dry-v6")) in err[0]


def test_a_correction_reruns_only_the_selected_points_and_measures_each_shift_against_the_faulty_run(tmp_path):
    from dataclasses import replace

    from granmix.dem.rerun import correction_comparison, plan_correction

    pts = [StatePoint("lubricated", nu, 1e-3, n_particles=200, protocol_version=5) for nu in (0.55, 0.58, 0.62)]
    source = tmp_path / "susp"
    plan_campaign(source, pts)
    old = {0.55: (1.0e-3, -2e-4), 0.58: (2.0e-3, 1e-4), 0.62: (4.0e-3, 1e-4)}  # tau*, lubrication channel
    for pt in pts:
        _write_result(source, pt, old[pt.nu][0], 3e-5, acf=True)
        res = json.loads(result_path(source, pt).read_text())
        write_json_atomic(result_path(source, pt), dict(res, tau_star_lubrication=old[pt.nu][1]))
    fixed = plan_correction(source, lambda p: p.nu < 0.6, version=7, reason="a test", folder=tmp_path / "fix").parent
    plan = load_plan(fixed)
    assert plan["corrects"] == "susp" and plan["reason"] == "a test"
    assert sorted(p["nu"] for p in plan["points"]) == [0.55, 0.58]  # 0.62 is not selected
    assert "superseded_by" not in load_plan(source)  # the source stays what the datasets read
    assert correction_comparison(fixed)["n_done"] == 0
    new = replace(pts[0], protocol_version=7)
    _write_result(fixed, new, 1.09e-3, 4e-5, acf=True)
    res = json.loads(result_path(fixed, new).read_text())
    write_json_atomic(result_path(fixed, new), dict(res, tau_star_lubrication=5e-5))
    comp = correction_comparison(fixed)
    assert (comp["n_points"], comp["n_done"]) == (2, 1)
    (row,) = comp["states"]
    assert row["tau_star_shift_z"] == pytest.approx((1.09e-3 - 1.0e-3) / np.hypot(4e-5, 3e-5))  # = 1.8
    assert comp["n_moved_over_2se_tau"] == 0
    assert row["lubrication_share_old"] == pytest.approx(-0.2)
    assert row["lubrication_share_new"] == pytest.approx(5e-5 / 1.09e-3)
    assert (comp["n_negative_lubrication_old"], comp["n_negative_lubrication_new"]) == (1, 0)
    with pytest.raises(GranmixError, match="not a correction campaign"):
        correction_comparison(source)


def test_a_correction_is_adopted_whole_and_then_replaces_the_faulty_results_through_the_rerun_chain(original, tmp_path):
    from dataclasses import replace

    from granmix.dem.rerun import adopt_correction, plan_correction

    folder, pts = original  # dry at version 2, three points
    v6 = plan_rerun(folder).parent
    for pt, tau in zip(pts, (1.1e-3, 2.1e-3, 4.1e-3)):
        _write_result(v6, replace(pt, protocol_version=6), tau, 1e-5, acf=True)
    fix = plan_correction(v6, lambda p: p.nu < 0.6, version=7, reason="a test", folder=tmp_path / "dry-v7").parent
    _write_result(fix, replace(pts[0], protocol_version=7), 1.5e-3, 1e-5, acf=True)
    with pytest.raises(GranmixError, match="1 point\\(s\\) pending"):
        adopt_correction(fix)
    assert "corrected_by" not in load_plan(v6)
    _write_result(fix, replace(pts[1], protocol_version=7), 2.5e-3, 1e-5, acf=True)
    adopt_correction(fix)
    assert load_plan(v6)["corrected_by"] == "dry-v7"
    # the original reads its re-run, and the re-run's adopted correction on top
    by_nu = {r["point"]["nu"]: r for r in campaign_status(folder)["done"]}
    assert {nu: (r["point"]["protocol_version"], r["tau_star"]) for nu, r in by_nu.items()} == {
        0.55: (7, 1.5e-3),
        0.58: (7, 2.5e-3),
        0.60: (6, 4.1e-3),
    }
    assert {r["point"]["protocol_version"] for r in campaign_status(v6, follow_rerun=False)["done"]} == {6}


def test_a_corrected_lubricated_run_pairs_with_its_version_6_dry_partner_whose_deck_is_the_same(tmp_path):
    from dataclasses import replace

    from granmix.dem.deck import write_input
    from granmix.dem.rerun import adopt_correction, plan_correction

    dry6 = StatePoint("bidisperse-dry", 0.55, 1e-3, n_particles=200, protocol_version=6)
    assert write_input(dry6) == write_input(replace(dry6, protocol_version=7))  # one dry deck for 6 and 7
    lub = StatePoint("lubricated", 0.55, 1e-3, n_particles=200, protocol_version=6)
    folder = tmp_path / "susp"
    plan_campaign(folder, [lub, dry6])
    _write_result(folder, lub, 3.0e-3, 3e-5, acf=True)
    _write_result(folder, dry6, 2.0e-3, 2e-5, acf=True)
    fix = plan_correction(folder, lambda p: p.protocol == "lubricated", version=7, reason="t", folder=tmp_path / "f")
    _write_result(fix.parent, replace(lub, protocol_version=7), 3.4e-3, 3e-5, acf=True)
    adopt_correction(fix.parent)
    (pair,) = pair_results(folder, "lubricated", "bidisperse-dry")
    assert [r["point"]["protocol_version"] for r in pair] == [7, 6]
    assert pair[0]["tau_star"] - pair[1]["tau_star"] == pytest.approx(1.4e-3)
