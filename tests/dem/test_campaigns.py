"""DEM: block statistics, one tiny real LAMMPS job through the pipeline, physics checks on shipped data."""

import json
import shutil

import numpy as np
import pandas as pd
import pytest

import granmix.data as gd
from granmix.dem.collect import collect_dataset
from granmix.dem.plan import campaign_status, plan_campaign
from granmix.dem.protocols import StatePoint
from granmix.dem.reduce import block_statistics, integrated_autocorrelation_time
from granmix.dem.runner import run_campaign


def _ar1(rng, a, n, burn=500):
    e = rng.standard_normal(n + burn)
    x = np.empty(n + burn)
    x[0] = 0
    for i in range(1, n + burn):
        x[i] = a * x[i - 1] + e[i]
    return x[burn:]


def test_autocorrelation_time_of_ar1_series_matches_its_closed_form():
    """AR(1) ``x_t = a x_{t-1} + e``: ``tau = (1 + a) / (1 - a)`` (emcee's convention, 19 at a = 0.9), and
    the variance of the mean ``var tau / n`` with ``var = 1 / (1 - a^2)``."""
    a, n = 0.9, 200_000
    x = _ar1(np.random.default_rng(0), a, n)
    tau = integrated_autocorrelation_time(x)
    assert tau == pytest.approx((1 + a) / (1 - a), rel=0.1)
    mean, sem, blen, nb = block_statistics(x, tau)
    assert sem == pytest.approx(np.sqrt((1 + a) / (1 - a) / (1 - a * a) / n), rel=0.1)
    assert blen >= 5 * tau and nb >= 8


def test_standard_errors_match_the_scatter_of_independent_series_as_long_as_a_dem_run():
    """300 AR(1) series (a = 0.9, tau = 19) of 3000 rows, about as many autocorrelation times as a DEM
    series has: the scatter of their means is what their standard errors say (within 10 %). The old
    rule (blocks of one autocorrelation time) gave 0.77 of it."""
    rng = np.random.default_rng(1)
    means, sems = [], []
    for _ in range(300):
        x = _ar1(rng, 0.9, 3000)
        m, s, _, _ = block_statistics(x, integrated_autocorrelation_time(x))
        means.append(m)
        sems.append(s)
    ratio = np.sqrt(np.mean(np.square(sems))) / np.std(means, ddof=1)
    assert ratio == pytest.approx(1.0, abs=0.1)


def test_state_point_outside_physical_range_is_refused():
    with pytest.raises(ValueError, match="nu = 0.9"):
        StatePoint("dry", 0.9, 1e-3)
    with pytest.raises(ValueError, match="unknown DEM protocol"):
        StatePoint("wet", 0.5, 1e-3)


@pytest.mark.lammps
def test_tiny_real_lammps_job_runs_through_plan_run_collect(tmp_path):
    pts = [
        StatePoint("dry", 0.6, 1e-1, n_particles=200, transient_strain=1, measure_strain=3),
        StatePoint("dry", 0.7, 1e-1, n_particles=200, transient_strain=1, measure_strain=3, extra={}),
    ]
    pts = pts[:1]
    plan_campaign(tmp_path / "c", pts)
    st = run_campaign(tmp_path / "c", jobs=1, progress=False)
    assert len(st["done"]) == 1, st["failed"]
    r = st["done"][0]
    assert r["tau_star"] > 0 and r["tau_star_sem"] > 0 and 0.2 < r["stress_ratio"] < 1.0
    # the finished point's series is kept beside its result, and is the one it was reduced from
    from granmix.dem.series_archive import archive_path, read_series_archive

    meta, cols, arr = read_series_archive(archive_path(tmp_path / "c", pts[0].key))
    assert arr.shape[0] == r["steps_measured"] // int(meta["block"])
    assert -arr[:, cols.index("c_ptens[4]")].mean() == pytest.approx(r["tau_star"], rel=1e-12)
    # resumable: a second run finds nothing to do and leaves the result as it was
    before = (tmp_path / "c" / "points" / f"{pts[0].key}.json").read_bytes()
    st2 = run_campaign(tmp_path / "c", jobs=1, progress=False)
    assert not st2["pending"] and len(st2["done"]) == 1
    assert (tmp_path / "c" / "points" / f"{pts[0].key}.json").read_bytes() == before
    out = collect_dataset(tmp_path / "c", dataset_id="tiny-dem", out_root=tmp_path / "ds")
    d = gd.read_dataset(out)
    assert d.kind == "simulated" and d.n_points == 1 and "LAMMPS" in d.metadata["provenance"]["engine"]


def test_corrupted_result_file_is_reported_and_rerun(tmp_path, caplog):
    pt = StatePoint("dry", 0.6, 1e-1, n_particles=200)
    plan_campaign(tmp_path / "c", [pt])
    (tmp_path / "c" / "points").mkdir()
    (tmp_path / "c" / "points" / f"{pt.key}.json").write_text("{not json")
    st = campaign_status(tmp_path / "c")
    assert len(st["pending"]) == 1
    assert "corrupted" in caplog.text and caplog.records[-1].levelname == "WARNING"


def _shipped(did):
    return gd.load(did)  # shipped with the package: missing is a failure, not a skip


#: the default grids: (nu values, shear rates), and the extra lowest rate of the lubricated one
ISSUE_4_GRIDS = {
    "granmix-dem-dry": [((0.50, 0.54, 0.56, 0.57, 0.58, 0.59, 0.60, 0.61, 0.62, 0.64), (1e-4, 1e-3, 1e-2, 1e-1, 1.0))],
    "granmix-dem-lubricated": [
        ((0.50, 0.55, 0.57, 0.58, 0.59, 0.60, 0.62), (1e-4, 1e-3, 1e-2, 1e-1)),
        ((0.50, 0.55, 0.58), (1e-5,)),
    ],
}


@pytest.mark.parametrize("did", sorted(ISSUE_4_GRIDS))
def test_shipped_dem_has_every_grid_point_or_explains_each_missing_one(did):
    ds = _shipped(did)
    prov = ds.metadata["provenance"]
    explained = {
        (round(p["nu"], 3), p["shear_rate_star"]): p.get("reason", "unresolved: upper bound")
        for key in ("pending_points", "unresolved_points", "failed_points")
        for p in prov.get(key, [])
        if "nu" in p
    }
    t = ds.table
    missing = []
    for nus, rates in ISSUE_4_GRIDS[did]:
        for nu in nus:
            for rate in rates:
                if not (np.isclose(t["nu"], nu) & np.isclose(t["shear_rate_star"], rate)).any():
                    missing.append((nu, rate))
    unexplained = [m for m in missing if not any(np.isclose(m[0], k[0]) and np.isclose(m[1], k[1]) for k in explained)]
    assert not unexplained, f"{did}: grid points neither shipped nor explained in the provenance: {unexplained}"


def _lowest_two_rate_slope(t, nu):
    g = t[np.isclose(t["nu"], nu)].sort_values("shear_rate_star").iloc[:2]
    assert len(g) == 2, f"nu = {nu}: fewer than two rates shipped"
    return float(np.diff(np.log(g["tau_star"]))[0] / np.diff(np.log(g["shear_rate_star"]))[0]), g


def _steady(t, q):
    """Rows whose series of ``q`` is steady and long enough (no reducer flag for it)."""
    flags = t["flags"].fillna("")
    return ~flags.str.contains(f"{q} non-stationary", regex=False) & ~flags.str.contains(f"{q} few blocks", regex=False)


def test_shipped_dry_dem_above_jamming_stress_ratio_is_close_to_table_1_friction():
    t = _shipped("granmix-dem-dry").table
    dense = t[(t["nu"] >= 0.60) & (t["shear_rate_star"] <= 1e-3) & _steady(t, "stress_ratio")]
    assert len(dense) >= 3
    assert np.all(np.abs(dense["stress_ratio"] - 0.386) < 0.03)  # Table 1, mu = 0.5


def test_shipped_dry_dem_below_jamming_at_low_rate_scales_close_to_bagnold():
    t = _shipped("granmix-dem-dry").table
    slope, g = _lowest_two_rate_slope(t, 0.50)
    assert g["shear_rate_star"].max() <= 1e-2
    assert 1.8 < slope < 2.2


def test_shipped_dry_dem_above_jamming_at_low_rate_is_rate_independent():
    t = _shipped("granmix-dem-dry").table
    for nu in (0.62, 0.64):
        slope, g = _lowest_two_rate_slope(t, nu)
        assert g["shear_rate_star"].max() <= 1e-2
        assert abs(slope) < 0.1


def test_shipped_lubricated_dem_at_low_rate_grows_more_slowly_than_rate_squared():
    # The viscous (Newtonian) signature needs St = gammadot* / eta0* of order 1 or below, i.e.
    # gammadot* <= 1e-4 at eta0* = 2.15e-4 (data-plan.md); at 1e-3..1e-2 (St = 4.6..46) the shipped
    # data are still Bagnoldian (slope 2.2), which is a finding, not a failure. Checked at every
    # nu well below nu_c = 0.582 whose lowest shipped rate is 1e-5 (St = 0.047). A series flagged
    # "few blocks" is stationary: its mean is a measurement, only its error bar is unreliable, and a
    # slope between rates ten times apart does not need it (the version 6 re-run of nu = 0.50 at
    # 1e-5 is such a series: 3 strains hold too few autocorrelation times for the error rule).
    t = _shipped("granmix-dem-lubricated").table
    t = t[~t["flags"].fillna("").str.contains("tau_star non-stationary", regex=False)]
    nus = [nu for nu in (0.50, 0.55) if np.isclose(t.loc[np.isclose(t["nu"], nu), "shear_rate_star"].min(), 1e-5)]
    assert nus == [0.50, 0.55]
    for nu in nus:
        slope, g = _lowest_two_rate_slope(t, nu)
        assert g["shear_rate_star"].max() <= 1e-4
        assert slope < 1.9, nu


def test_shipped_dem_relative_errors_are_below_10_percent_or_the_point_is_flagged():
    # relative standard error of tau* below 10 %, or say why not; a point that misses is
    # flagged by the reducer (too few blocks, or not a steady state) and needs more strain or seeds
    for did in ("granmix-dem-dry", "granmix-dem-lubricated"):
        t = _shipped(did).table
        rel = t["tau_star_sem"] / t["tau_star"]
        steady = _steady(t, "tau_star")
        assert np.all(rel[steady] < 0.10), did
        assert np.all(t.loc[steady, "tau_star_n_blocks"] >= 8), did
        assert np.all(steady | (t["flags"] != "")), did


@pytest.mark.lammps
def test_same_job_list_runs_on_a_local_dask_cluster(tmp_path):
    pytest.importorskip("distributed")
    pts = [StatePoint("dry", 0.55, 1e-1, n_particles=150, transient_strain=1, measure_strain=2, seed=s) for s in (1, 2)]
    plan_campaign(tmp_path / "c", pts)
    st = run_campaign(tmp_path / "c", jobs=2, executor="dask", progress=False)
    assert len(st["done"]) == 2 and not st["pending"], st["failed"]


@pytest.mark.lammps
def test_a_campaign_runs_on_a_dask_cluster_object_as_a_slurm_cluster_would_be_passed(tmp_path):
    """The cluster route of docs/dem.md: run_campaign(scheduler=cluster), a LocalCluster in place of SLURMCluster."""
    distributed = pytest.importorskip("distributed")
    pts = [StatePoint("dry", 0.55, 1e-1, n_particles=150, transient_strain=1, measure_strain=2, seed=s) for s in (3, 4)]
    plan_campaign(tmp_path / "c", pts)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
        st = run_campaign(tmp_path / "c", executor="dask", scheduler=cl, progress=False)
    assert len(st["done"]) == 2 and not st["pending"] and not st["failed"]


def test_missing_lammps_says_how_to_install(tmp_path, monkeypatch):
    from granmix.dem.launch import LammpsNotFound, lammps_binary

    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.setenv("GRANMIX_LAMMPS_HOME", str(tmp_path / "no-build"))  # nor a built lmp_granmix
    monkeypatch.delenv("GRANMIX_LMP", raising=False)
    with pytest.raises(LammpsNotFound, match="apt-get install -y lammps"):
        lammps_binary()


def test_failed_lammps_run_is_marked_failed_and_the_campaign_goes_on(tmp_path):
    fake = tmp_path / "lmp"
    # (-h is the version query, run from the caller's folder: answer it without writing anything there)
    fake.write_text("#!/bin/sh\n[ \"$1\" = -h ] && exit 0\necho 'ERROR: simulated failure' > log.lammps\nexit 1\n")
    fake.chmod(0o755)
    pts = [StatePoint("dry", 0.55, 1e-1, n_particles=150, seed=s) for s in (1, 2)]
    plan_campaign(tmp_path / "c", pts)
    st = run_campaign(tmp_path / "c", jobs=1, progress=False, lmp=str(fake))
    assert len(st["failed"]) == 2 and all("simulated failure" in r["reason"] for r in st["failed"])


def test_per_job_time_limit_marks_the_point_failed(tmp_path):
    fake = tmp_path / "lmp"
    fake.write_text('#!/bin/sh\n[ "$1" = -h ] && exit 0\nsleep 30\n')
    fake.chmod(0o755)
    plan_campaign(tmp_path / "c", [StatePoint("dry", 0.55, 1e-1, n_particles=150)], time_limit_s=1.0)
    st = run_campaign(tmp_path / "c", jobs=1, progress=False, lmp=str(fake))
    assert "time limit of 1 s" in st["failed"][0]["reason"]


@pytest.mark.skipif(shutil.which("lmp") is None or shutil.which("mpirun") is None, reason="needs lmp and mpirun")
def test_one_job_can_use_two_mpi_ranks(tmp_path):
    plan_campaign(
        tmp_path / "c", [StatePoint("dry", 0.55, 1e-1, n_particles=150, transient_strain=1, measure_strain=2)]
    )
    st = run_campaign(tmp_path / "c", jobs=1, progress=False, mpi_ranks=2)
    assert len(st["done"]) == 1, st["failed"]
    assert st["done"][0]["mpi_ranks"] == 2


@pytest.mark.lammps
def test_point_stopped_after_a_segment_resumes_from_its_restart_file(tmp_path, monkeypatch):
    import subprocess

    from granmix.dem import deck, protocols
    from granmix.dem.launch import lammps_binary
    from granmix.dem.runner import run_point

    monkeypatch.setattr(protocols, "SEGMENT_STEPS", 300)
    pt = StatePoint("dry", 0.6, 1e-1, n_particles=150, transient_strain=1, measure_strain=3)
    *_, n_segments, _, _ = protocols.measurement_plan(pt)
    assert n_segments >= 3
    work = tmp_path / "c" / "work" / pt.key
    work.mkdir(parents=True)
    full = deck.write_input(pt)
    (work / "in.lmp").write_text(full)
    cut = full[: full.index("write_restart restart.1")] + "write_restart restart.1\n"  # a run stopped after segment 1
    (work / "in.partial").write_text(cut)
    subprocess.run(
        [lammps_binary(), "-in", "in.partial", "-log", "log.partial", "-screen", "none"], cwd=work, check=True
    )
    assert (work / "restart.1").exists()
    res = run_point(pt.as_dict(), str(tmp_path / "c"), lammps_binary(), 600)
    assert res["status"] == "done", res.get("reason")
    assert res["resumed_after_segment"] == 1
    rows = res["n_rows"]
    assert rows == res["steps_measured"] // protocols.measurement_plan(pt)[2]  # every block row, once
    assert not list(work.glob("restart.*"))


def test_a_run_killed_by_a_signal_stays_pending(tmp_path):
    fake = tmp_path / "lmp"
    fake.write_text('#!/bin/sh\n[ "$1" = -h ] && exit 0\nkill -TERM $$\n')
    fake.chmod(0o755)
    plan_campaign(tmp_path / "c", [StatePoint("dry", 0.55, 1e-1, n_particles=150)])
    st = run_campaign(tmp_path / "c", jobs=1, progress=False, lmp=str(fake))
    assert not st["failed"] and len(st["pending"]) == 1


@pytest.mark.lammps
def test_user_material_protocol_runs_and_collects_with_its_own_material(tmp_path, capsys):
    from granmix.cli import main

    rc = main(
        [
            "dem",
            "plan",
            str(tmp_path / "c"),
            "--protocol",
            "dry",
            "--mu",
            "0.3",
            "--e-n",
            "0.8",
            "--nu",
            "0.55",
            "--shear-rate-star",
            "0.1",
            "--n-particles",
            "150",
            "--transient-strain",
            "1",
            "--measure-strain",
            "2",
        ]
    )
    assert rc == 0
    plan = json.loads((tmp_path / "c" / "campaign.json").read_text())
    assert plan["protocols"]["dry-mu0.3-e0.8"]["mu"] == 0.3
    st = run_campaign(tmp_path / "c", jobs=1, progress=False)
    assert len(st["done"]) == 1 and st["done"][0]["protocol"]["mu"] == 0.3
    d = gd.read_dataset(collect_dataset(tmp_path / "c", dataset_id="my-dem", out_root=tmp_path / "ds"))
    m = d.material
    assert m.mu == 0.3 and m.e_n == 0.8
    assert m.nu_c == pytest.approx(0.582 + 0.058 * np.exp(-1.5), rel=1e-12)  # eq (1)


def test_drifting_series_is_flagged_non_stationary_and_a_steady_one_is_not():
    from granmix.dem.reduce import stationarity

    rng = np.random.default_rng(1)
    steady = 1.0 + 0.05 * rng.standard_normal(2000)
    drifting = steady + np.linspace(0.0, 1.0, 2000)
    assert stationarity(steady, integrated_autocorrelation_time(steady)) is None
    assert "first half" in stationarity(drifting, integrated_autocorrelation_time(drifting))
    jumped = steady.copy()
    jumped[1500:] *= 100.0  # a sudden drift of the whole box, as seen in protocol version 1
    assert "jump" in stationarity(jumped, integrated_autocorrelation_time(jumped))


def test_flagged_rows_are_left_out_of_the_fit(tmp_path):
    import pandas as pd

    from granmix.data.dataset import write_dataset
    from granmix.fitting import problem_from_config

    df = pd.DataFrame(
        {
            "nu": [0.6, 0.61, 0.62],
            "shear_rate_star": [1e-3] * 3,
            "tau_star": [4e-3, 6e-3, 8e-3],
            "tau_star_sem": [1e-4] * 3,
            "flags": ["", "tau_star non-stationary", ""],
        }
    )
    meta = {
        "id": "flagged-dem",
        "title": "t",
        "kind": "simulated",
        "citation": {"authors": "t", "year": 1},
        "source": "t",
        "material": "chialvo-2012-dry",
        "columns": {c: {"unit": "text" if c == "flags" else "-"} for c in df.columns},
        "dimensionless": {},
        "uncertainty": {"tau_star": {"column": "tau_star_sem", "source": "t"}},
        "licence": "CC0",
        "provenance": {},
    }
    write_dataset(tmp_path / "flagged-dem", meta, df)
    gd.add_path(tmp_path)
    cfg = {
        "datasets": [{"id": "flagged-dem", "parameters": {"a0": "a0"}, "discrepancy": "s"}],
        "parameters": {"a0": {"value": 0.2, "min": 0.01, "max": 2}, "s": {"value": 0.1, "min": 1e-3, "max": 1}},
    }
    prob = problem_from_config(cfg).prepare()
    np.testing.assert_allclose(prob.terms[0].nu, [0.6, 0.62])


@pytest.mark.lammps
def test_protocol_version_2_measures_temperature_about_the_mean_velocity(tmp_path):
    pt = StatePoint("dry", 0.55, 1e-1, n_particles=150, transient_strain=1, measure_strain=2, protocol_version=2)
    plan_campaign(tmp_path / "c", [pt])
    st = run_campaign(tmp_path / "c", jobs=1, progress=False)
    r = st["done"][0]
    assert "drift removed" in r["T_definition"]
    series = (tmp_path / "c" / "work" / pt.key / "series.1.txt").read_text()
    assert "v_Tvar v_udrift" in series
    # the reported drift is the series' own mean of |U| (an independent read of the file)
    lines = [ln for ln in series.splitlines() if ln.strip() and not ln.startswith("#")]
    header = [ln for ln in series.splitlines() if ln.startswith("# TimeStep")][0].split()[1:]
    col = header.index("v_udrift")
    drift = np.array([float(ln.split()[col]) for ln in lines])
    assert r["drift_speed_mean"] == pytest.approx(drift[drift.size - r["n_rows"] :].mean(), rel=1e-9)


def test_withdrawn_protocol_version_3_is_refused_with_its_reason(tmp_path):
    from granmix.dem import deck

    with pytest.raises(ValueError, match="dry_nu0.600.*version 3 is withdrawn"):
        plan_campaign(tmp_path / "c", [StatePoint("dry", 0.6, 1e-4, protocol_version=3)])
    assert not (tmp_path / "c" / "campaign.json").exists()

    with pytest.raises(ValueError, match="version 3 is withdrawn.*virial"):
        deck.write_input(StatePoint("dry", 0.6, 1e-4, protocol_version=3))
    with pytest.raises(ValueError, match="withdrawn"):
        deck.write_resume_input(StatePoint("dry", 0.6, 1e-4, protocol_version=3), 1)
    assert "pre no" not in deck.write_input(StatePoint("dry", 0.6, 1e-4, protocol_version=2))


@pytest.mark.lammps
def test_stress_is_measured_afresh_in_every_measurement_segment(tmp_path, monkeypatch):
    # Regression for the withdrawn version 3: after 'run N pre no' LAMMPS no longer tallied the
    # virial, and P_xy in later segments was a stale copy whose block-to-block changes collapsed.
    # In a steady flow the row-to-row fluctuation of P_xy is the same in every segment.
    from granmix.dem import protocols

    monkeypatch.setattr(protocols, "SEGMENT_STEPS", 300)
    pt = StatePoint("dry", 0.6, 1e-1, n_particles=150, transient_strain=1, measure_strain=3, protocol_version=2)
    n_segments = protocols.measurement_plan(pt)[5]
    assert n_segments >= 3
    plan_campaign(tmp_path / "c", [pt])
    assert run_campaign(tmp_path / "c", jobs=1, progress=False)["done"]
    pxy = np.loadtxt(tmp_path / "c" / "work" / pt.key / "series.1.txt")[:, 1]
    spread = [np.std(np.diff(seg)) for seg in np.array_split(pxy, n_segments)]
    assert min(spread[1:]) > 0.3 * spread[0], spread  # version 3 gave 0.05 in the last segment


def test_a_point_locked_by_a_live_runner_is_left_alone(tmp_path):
    import os

    from granmix.dem.runner import run_point

    pt = StatePoint("dry", 0.55, 1e-1, n_particles=150)
    work = tmp_path / "c" / "work" / pt.key
    work.mkdir(parents=True)
    (work / ".lock").write_text(str(os.getpid()))  # this very process: alive
    res = run_point(pt.as_dict(), str(tmp_path / "c"), "/bin/false", 10)
    assert res["status"] == "busy" and (work / ".lock").exists()
    (work / ".lock").write_text("999999999")  # a runner that is gone: stale, taken over
    res = run_point(pt.as_dict(), str(tmp_path / "c"), "/bin/false", 10)
    assert res["status"] == "failed" and not (work / ".lock").exists()


def test_a_stress_within_two_errors_of_zero_is_an_upper_bound_not_a_point(tmp_path):
    from granmix.dem.plan import result_path, write_json_atomic

    pts = [StatePoint("dry", 0.55, 1e-1, n_particles=150, seed=s) for s in (1, 2)]
    plan_campaign(tmp_path / "c", pts)
    for pt, tau in zip(pts, (2e-3, -1e-8)):
        res = {
            "point": pt.as_dict(),
            "key": pt.key,
            "status": "done",
            "input_sha256_16": "0",
            "lammps_version": "x",
            "host": "h",
            "platform": "p",
            "protocol": {},
            "wall_time_s": 1.0,
            "strain_window": [1, 2],
            "dt": 0.03,
            "steps_measured": 10,
            "warnings": [],
        }
        for q, v in (("tau_star", tau), ("p_star", 5e-3), ("stress_ratio", 0.4), ("T_star", 1e-5)):
            res.update(
                {
                    q: v,
                    f"{q}_sem": 2e-8 if q == "tau_star" and tau < 0 else abs(v) * 0.01,
                    f"{q}_tau_int_strain": 0.1,
                    f"{q}_n_blocks": 20,
                }
            )
        write_json_atomic(result_path(tmp_path / "c", pt), res)
    d = gd.read_dataset(collect_dataset(tmp_path / "c", dataset_id="ub", out_root=tmp_path / "ds"))
    assert d.n_points == 1
    (ub,) = d.metadata["provenance"]["unresolved_points"]
    assert ub["tau_star_upper_bound_2se"] == pytest.approx(4e-8)


def test_two_seeds_scatter_is_reported_as_reduced_chi2_with_each_seeds_flags(tmp_path):
    # two independent packings, x1 +- e1 and x2 +- e2: the weighted-mean reduced chi2 is
    # (x1 - x2)^2 / (e1^2 + e2^2) (one degree of freedom)
    from granmix.dem.plan import result_path, write_json_atomic

    pts = [StatePoint("dry", 0.55, 1e-1, n_particles=150, seed=s) for s in (1, 2)]
    plan_campaign(tmp_path / "c", pts)
    for pt, tau, sem, warn in zip(pts, (2.0e-3, 2.6e-3), (1e-4, 2e-4), ([], ["tau_star non-stationary: halves"])):
        res = {
            "point": pt.as_dict(),
            "key": pt.key,
            "status": "done",
            "input_sha256_16": "0",
            "lammps_version": "x",
            "host": "h",
            "platform": "p",
            "protocol": {},
            "wall_time_s": 1.0,
            "strain_window": [1, 2],
            "dt": 0.03,
            "steps_measured": 10,
            "warnings": warn,
        }
        for q, v in (("tau_star", tau), ("p_star", 5e-3), ("stress_ratio", 0.4), ("T_star", 1e-5)):
            res.update(
                {
                    q: v,
                    f"{q}_sem": sem if q == "tau_star" else abs(v) * 0.01,
                    f"{q}_tau_int_strain": 0.1,
                    f"{q}_n_blocks": 20,
                }
            )
        write_json_atomic(result_path(tmp_path / "c", pt), res)
    d = gd.read_dataset(collect_dataset(tmp_path / "c", dataset_id="two-seeds", out_root=tmp_path / "ds"))
    (sc,) = d.metadata["provenance"]["seed_consistency"]
    assert sc["seeds"] == [1, 2]
    assert sc["reduced_chi2"] == pytest.approx((0.6e-3) ** 2 / (1e-4**2 + 2e-4**2))
    assert sc["flags"][0] == "" and "non-stationary" in sc["flags"][1]


def test_cost_still_to_run_uses_the_nearest_finished_points_speed_and_skips_checkpointed_steps(tmp_path):
    from granmix.dem.collect import estimated_cost_s, measured_speeds
    from granmix.dem.plan import result_path, write_json_atomic
    from granmix.dem.protocols import measurement_plan, transient_segments

    def pt(rate, seed):
        return StatePoint("lubricated", 0.55, rate, seed=seed, protocol_version=4)

    done = [pt(1e-4, 1), pt(1e-2, 1)]
    plan_campaign(tmp_path / "c", done + [pt(1e-4, 2)])
    for p_, wall in zip(done, (1000.0, 50.0)):
        write_json_atomic(
            result_path(tmp_path / "c", p_),
            {"point": p_.as_dict(), "key": p_.key, "status": "done", "wall_time_s": wall},
        )
    speeds = measured_speeds(campaign_status(tmp_path / "c")["done"])
    new = pt(1e-4, 2)  # the same state and length as the finished seed 1: the same cost
    work = tmp_path / "c" / "work" / new.key
    assert estimated_cost_s(new, work, speeds) == pytest.approx(1000.0)
    # steps of the plan: 27000 preparation (2000 + 20000 + 5000), transient segments, measurement
    segs = transient_segments(new)
    n_measure, seg_steps = measurement_plan(new)[1], measurement_plan(new)[4]
    total = 27000 + sum(segs) + n_measure
    assert len(segs) >= 2
    work.mkdir(parents=True)
    (work / "restart.t1").write_text("")
    assert estimated_cost_s(new, work, speeds) == pytest.approx(1000.0 * (total - 27000 - segs[0]) / total)
    for f in [f"restart.t{k}" for k in range(2, len(segs) + 1)] + ["restart.1", "restart.2", "restart.3"]:
        (work / f).write_text("")
    assert estimated_cost_s(new, work, speeds) == pytest.approx(1000.0 * (n_measure - 3 * seg_steps) / total)
    # without finished points of the protocol, the development-machine speed (1500 steps/s at N = 1000)
    assert estimated_cost_s(new) == pytest.approx(total / 1500.0)


def test_machine_time_of_a_point_is_never_less_than_its_lammps_loop_times(tmp_path):
    # a runner killed before its LAMMPS child loses the wall time of the runs before the stop;
    # the loop times of the finished segments stay in the result and bound it from below
    from granmix.dem.plan import result_path, write_json_atomic

    pt = StatePoint("dry", 0.55, 1e-1, n_particles=150)
    plan_campaign(tmp_path / "c", [pt])
    res = {
        "point": pt.as_dict(),
        "key": pt.key,
        "status": "done",
        "input_sha256_16": "0",
        "lammps_version": "x",
        "host": "h",
        "platform": "p",
        "protocol": {},
        "wall_time_s": 1872.0,
        "lammps_loop_time_s": 3946.0,
        "strain_window": [1, 2],
        "dt": 0.03,
        "steps_measured": 10,
        "warnings": [],
    }
    for q, v in (("tau_star", 2e-3), ("p_star", 5e-3), ("stress_ratio", 0.4), ("T_star", 1e-5)):
        res.update({q: v, f"{q}_sem": v * 0.01, f"{q}_tau_int_strain": 0.1, f"{q}_n_blocks": 20})
    write_json_atomic(result_path(tmp_path / "c", pt), res)
    d = gd.read_dataset(collect_dataset(tmp_path / "c", dataset_id="mt", out_root=tmp_path / "ds"))
    assert d.table["wall_time_s"].iloc[0] == pytest.approx(3946.0)
    assert d.metadata["provenance"]["machine_time_core_hours"] == pytest.approx(3946.0 / 3600, abs=1e-3)


def test_run_first_points_are_queued_in_the_listed_order_before_the_rest(tmp_path):
    from granmix.dem.runner import _queue

    pts = [StatePoint("dry", nu, 1e-1, n_particles=150, measure_strain=1) for nu in (0.5, 0.55, 0.6)]
    plan_campaign(tmp_path / "c", pts)
    plan = json.loads((tmp_path / "c" / "campaign.json").read_text())
    plan["run_first"] = [pts[0].key, pts[1].key]  # listed sparsest first; the default order is densest first
    (tmp_path / "c" / "campaign.json").write_text(json.dumps(plan))
    todo, _ = _queue(tmp_path / "c", exclude=set(), retry_failed=False)
    assert [p.key for p in todo] == [pts[0].key, pts[1].key, pts[2].key]


@pytest.mark.lammps
def test_version_4_point_stopped_in_its_transient_resumes_from_the_transient_checkpoint(tmp_path, monkeypatch):
    import subprocess

    from granmix.dem import deck, protocols
    from granmix.dem.launch import lammps_binary
    from granmix.dem.runner import run_point

    monkeypatch.setattr(protocols, "SEGMENT_STEPS", 150)
    pt = StatePoint("dry", 0.6, 1e-1, n_particles=150, transient_strain=1, measure_strain=1, protocol_version=4)
    segs = protocols.transient_segments(pt)
    assert len(segs) >= 2 and sum(segs) == protocols.measurement_plan(pt)[0]  # the whole transient, in pieces
    assert protocols.transient_segments(StatePoint("dry", 0.6, 1e-1, protocol_version=2)) == [
        protocols.measurement_plan(StatePoint("dry", 0.6, 1e-1, protocol_version=2))[0]
    ]  # earlier versions: one run
    work = tmp_path / "c" / "work" / pt.key
    work.mkdir(parents=True)
    full = deck.write_input(pt)
    (work / "in.lmp").write_text(full)
    cut = full[: full.index("write_restart restart.t1")] + "write_restart restart.t1\n"  # stopped in the transient
    (work / "in.partial").write_text(cut)
    subprocess.run(
        [lammps_binary(), "-in", "in.partial", "-log", "log.partial", "-screen", "none"], cwd=work, check=True
    )
    res = run_point(pt.as_dict(), str(tmp_path / "c"), lammps_binary(), 600)
    assert res["status"] == "done", res.get("reason")
    assert res["resumed_after_transient_segment"] == 1 and res["resumed_after_segment"] == 0
    assert res["n_rows"] == res["steps_measured"] // protocols.measurement_plan(pt)[2]
    resumed = (work / "in.resume.t1.lmp").read_text()
    assert "read_restart restart.t1" in resumed and "write_restart restart.t1" not in resumed
    rest = resumed[: resumed.index("reset_timestep 0")]
    assert sum(int(ln.split()[1]) for ln in rest.splitlines() if ln.startswith("run ")) == sum(segs[1:])
    assert not list(work.glob("restart.*"))


@pytest.mark.lammps
def test_a_truncated_checkpoint_fails_once_and_the_retry_starts_before_it(tmp_path):
    from granmix.dem import deck

    pt = StatePoint("dry", 0.6, 1e-1, n_particles=150, transient_strain=1, measure_strain=1, protocol_version=4)
    plan_campaign(tmp_path / "c", [pt])
    work = tmp_path / "c" / "work" / pt.key
    work.mkdir(parents=True)
    (work / "in.lmp").write_text(deck.write_input(pt))
    (work / "restart.t1").write_bytes(b"LammpS RestartT" + bytes(40))  # as if killed while writing it
    st = run_campaign(tmp_path / "c", jobs=1, progress=False)
    assert st["failed"] and "restart.t1, now restart.t1.failed" in st["failed"][0]["reason"]
    assert not (work / "restart.t1").exists() and (work / "restart.t1.failed").exists()  # evidence kept
    st = run_campaign(tmp_path / "c", jobs=1, progress=False, retry_failed=True)
    assert st["done"] and st["done"][0]["resumed_after_segment"] == 0
    assert "resumed_after_transient_segment" not in st["done"][0]


@pytest.mark.lammps
def test_stop_interrupts_the_running_point_keeps_its_wall_time_and_starts_no_other(tmp_path):
    import subprocess
    import sys
    import time

    from granmix.dem.runner import STOP_FILE, _children, stop_campaign

    pts = [StatePoint("dry", 0.6, 1e-3, n_particles=150, transient_strain=1, measure_strain=6, seed=s) for s in (1, 2)]
    folder = tmp_path / "c"
    plan_campaign(folder, pts)
    runner = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys; from granmix.dem.runner import run_campaign; "
            "run_campaign(sys.argv[1], jobs=1, progress=False)",
            str(folder),
        ]
    )
    try:
        deadline = time.time() + 60
        locks = []
        while time.time() < deadline:
            locks = list((folder / "work").glob("*/.lock")) if (folder / "work").exists() else []
            try:  # wait for the LAMMPS run itself (a lock and a pid file that are fully written)
                if (
                    locks
                    and _children(int(locks[0].read_text().split()[0]))
                    and int((locks[0].parent / ".lmp_pid").read_text())
                ):
                    break
            except (OSError, ValueError):
                pass
            time.sleep(0.1)
        assert locks, "no point started within 60 s"
        running = locks[0].parent.name
        assert stop_campaign(folder) == [running]
        assert runner.wait(timeout=60) == 0
    finally:
        runner.kill()
    st = campaign_status(folder)
    assert len(st["pending"]) == 2 and not st["done"] and not st["failed"]
    assert float((folder / "work" / running / "wall_time_previous_s.txt").read_text()) > 0
    assert len(list((folder / "work").iterdir())) == 1  # the other point never started
    # a new run clears the stop and finishes both
    st = run_campaign(folder, jobs=1, progress=False)
    assert len(st["done"]) == 2 and not (folder / STOP_FILE).exists()


def test_a_queued_point_is_not_started_while_the_campaign_is_stopped(tmp_path):
    # a Dask task queued before 'granmix dem stop' must not start LAMMPS once it is stopped
    from granmix.dem.runner import STOP_FILE, run_point

    pt = StatePoint("dry", 0.55, 1e-1, n_particles=150)
    plan_campaign(tmp_path / "c", [pt])
    (tmp_path / "c" / STOP_FILE).write_text("")
    res = run_point(pt.as_dict(), str(tmp_path / "c"), "/nonexistent/lmp", 60)
    assert res["status"] == "stopped" and STOP_FILE in res["reason"]
    assert not (tmp_path / "c" / "work" / pt.key).exists()
    assert campaign_status(tmp_path / "c")["pending"] == [pt]


def test_extending_a_plan_keeps_its_time_limit_unless_a_new_one_is_given(tmp_path):
    from granmix.dem.plan import load_plan

    a, b, c = (StatePoint("dry", 0.55, 1e-1, n_particles=150, seed=s) for s in (1, 2, 3))
    plan_campaign(tmp_path / "c", [a], time_limit_s=14400.0)
    plan_campaign(tmp_path / "c", [b])
    assert load_plan(tmp_path / "c")["time_limit_s"] == 14400.0
    plan_campaign(tmp_path / "c", [c], time_limit_s=600.0)
    plan = load_plan(tmp_path / "c")
    assert plan["time_limit_s"] == 600.0 and len(plan["points"]) == 3


@pytest.mark.parametrize(
    "launcher, expected",
    [
        ("mpiexec", ["mpiexec", "-n", "4", "lmp", "-in", "x"]),
        ("srun", ["srun", "--ntasks", "4", "lmp", "-in", "x"]),
        ("mpirun -np {n} --bind-to core", ["mpirun", "-np", "4", "--bind-to", "core", "lmp", "-in", "x"]),
    ],
)
def test_the_mpi_launcher_is_configurable(launcher, expected, monkeypatch):
    from granmix.dem.launch import launch_command

    monkeypatch.setattr("os.geteuid", lambda: 1000)  # not root: no --allow-run-as-root
    assert launch_command(["lmp", "-in", "x"], 4, launcher) == expected
    assert launch_command(["lmp", "-in", "x"], 1, launcher) == ["lmp", "-in", "x"]  # one rank: no launcher


def test_mpirun_as_root_gets_allow_run_as_root_and_the_environment_names_the_default(monkeypatch):
    from granmix.dem.launch import launch_command

    monkeypatch.setattr("os.geteuid", lambda: 0)
    assert launch_command(["lmp"], 2) == ["mpirun", "--allow-run-as-root", "-np", "2", "lmp"]
    monkeypatch.setenv("GRANMIX_LAUNCHER", "srun")
    assert launch_command(["lmp"], 2) == ["srun", "--ntasks", "2", "lmp"]


@pytest.mark.parametrize(
    "launcher, ranks, match", [("qsub", 2, "qsub"), ("mpirun", 0, "ranks"), ("mpirun", 1.5, "ranks")]
)
def test_a_bad_launcher_or_rank_count_is_refused_by_name(launcher, ranks, match):
    from granmix.dem.launch import launch_command

    with pytest.raises(ValueError, match=match):
        launch_command(["lmp"], ranks, launcher)


@pytest.mark.lammps
def test_an_unreadable_result_is_kept_beside_the_new_one_not_overwritten(tmp_path):
    """Nothing the program did not write is overwritten: a damaged points/KEY.json is renamed, then the point runs."""
    pt = StatePoint("dry", 0.55, 1e-1, n_particles=150, transient_strain=1, measure_strain=2)
    plan_campaign(tmp_path / "c", [pt])
    f = tmp_path / "c" / "points" / f"{pt.key}.json"
    f.parent.mkdir()
    f.write_text("my notes, not a result")
    st = run_campaign(tmp_path / "c", jobs=1, progress=False)
    assert len(st["done"]) == 1
    kept = list(f.parent.glob(f"{pt.key}.json.unreadable-*"))
    assert len(kept) == 1 and kept[0].read_text() == "my notes, not a result"


def test_a_rerun_with_errors_twice_as_large_and_means_one_combined_error_apart_is_reported_as_such():
    from granmix.dem.checks import compare_reruns

    old = pd.DataFrame(
        {
            "nu": [0.5, 0.6, 0.6],
            "shear_rate_star": [1e-3, 1e-3, 1e-4],
            "seed": [1, 1, 1],
            "tau_star": [1.0, 2.0, 3.0],
            "tau_star_sem": [0.1, 0.2, 0.3],
            "p_star": [1.0, 1.0, 1.0],
            "p_star_sem": [0.1, 0.1, 0.1],
            "flags": ["", "", "tau_star non-stationary"],
        }
    )
    new = old.assign(
        tau_star=old["tau_star"] + np.hypot(2 * old["tau_star_sem"], old["tau_star_sem"]),  # z = +1 by construction
        tau_star_sem=2 * old["tau_star_sem"],
        p_star_sem=3 * old["p_star_sem"],
        flags="",
    )
    c = compare_reruns(new.iloc[:2], old)  # the third state was not re-run yet
    assert c["n"] == 2 and c["n_steady_in_both"] == 2
    assert c["median_sem_ratio"] == {"tau_star": pytest.approx(2.0), "p_star": pytest.approx(3.0)}
    assert c["rms_shift_z"]["tau_star"] == pytest.approx(1.0) and c["rms_shift_z"]["p_star"] == pytest.approx(0.0)
    flagged = compare_reruns(new, old)
    assert flagged["n"] == 3 and flagged["n_steady_in_both"] == 2  # listed, left out of the medians
    assert not flagged["states"][2]["steady_in_both"]


def test_a_rerun_that_repeats_the_trajectory_exactly_counts_in_the_error_ratio_but_not_in_the_shift():
    from granmix.dem.checks import compare_reruns

    old = pd.DataFrame(
        {
            "nu": [0.5, 0.6],
            "shear_rate_star": [1e-3, 1e-3],
            "seed": [1, 1],
            "tau_star": [1.0, 2.0],
            "tau_star_sem": [0.1, 0.2],
            "p_star": [1.0, 1.0],
            "p_star_sem": [0.1, 0.1],
            "flags": ["", ""],
        }
    )
    # state 1: the same series (same means), reduced by a rule giving 1.5 times the error; state 2: an
    # independent trajectory two combined errors away
    new = old.assign(tau_star_sem=1.5 * old["tau_star_sem"], p_star_sem=1.5 * old["p_star_sem"])
    new.loc[1, "tau_star"] = 2.0 + 2 * float(np.hypot(0.3, 0.2))
    c = compare_reruns(new, old)
    assert [s["same_trajectory"] for s in c["states"]] == [True, False]
    assert c["n_independent"] == 1 and c["rms_shift_z"]["tau_star"] == pytest.approx(2.0)
    assert c["median_sem_ratio"]["tau_star"] == pytest.approx(1.5)  # both states count here
