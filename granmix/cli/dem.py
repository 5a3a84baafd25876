"""``granmix dem plan|run|status|collect``."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from granmix._errors import GranmixError


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``dem`` subcommands (plan, run, stop, status, collect, collect-paired, reduce, archive) to ``sub``."""
    p = sub.add_parser("dem", help="reference DEM campaigns with LAMMPS")
    dsub = p.add_subparsers(dest="dem_command", required=True)
    q = dsub.add_parser("plan", help="write a campaign plan (the issue's grid by default)")
    q.add_argument("folder", help="the campaign folder (holds campaign.json)")
    q.add_argument(
        "--protocol",
        choices=["dry", "lubricated", "ns2015", "ns2015-drag", "bidisperse-dry"],
        required=True,
        help="dry: after Chialvo et al. 2012; lubricated: squeeze-only lubrication (superseded, kept "
        "for its shipped data); ns2015: Ness & Sun 2015 lubrication (squeeze, shear and pump); "
        "ns2015-drag: ns2015 plus a one-body Stokes drag; bidisperse-dry: the dry partner of ns2015",
    )
    q.add_argument("--nu", type=float, nargs="*", help="override the grid's concentrations")
    q.add_argument("--shear-rate-star", type=float, nargs="*", help="override the grid's rates")
    q.add_argument("--seeds", type=int, nargs="*", default=[1], help="random seeds of the packings (default 1)")
    q.add_argument("--n-particles", type=int, default=1000, help="spheres per box (default 1000)")
    q.add_argument("--transient-strain", type=float, default=None, help="strain discarded before measuring")
    q.add_argument("--measure-strain", type=float, default=None, help="strain measured after the transient")
    q.add_argument(
        "--time-limit",
        type=float,
        default=None,
        help="per-job limit in seconds (default: keep the plan's; 7200 for a new plan)",
    )
    q.add_argument("--mu", type=float, default=None, help="your material's friction (default: the protocol's)")
    q.add_argument("--e-n", type=float, default=None, help="your material's normal restitution")
    q.add_argument("--eta0-star", type=float, default=None, help="your liquid's eta0* (lubricated protocol)")
    q.add_argument("--protocol-name", default=None, help="name of the custom protocol")
    q.add_argument(
        "--dt-fraction",
        type=float,
        default=None,
        help="time step as a fraction of the contact time (default: 1/50, or less where the "
        "lubrication's squeeze damping needs it)",
    )
    q.set_defaults(func=cmd_plan)
    q = dsub.add_parser("run", help="run the pending points (resumable)")
    q.add_argument("folder", help="the campaign folder (holds campaign.json)")
    q.add_argument("--jobs", type=int, default=None, help="parallel jobs (default: one per core)")
    q.add_argument(
        "--executor", choices=["local", "dask"], default="local", help="local process pool or a Dask cluster"
    )
    q.add_argument("--scheduler", default=None, help="dask scheduler address (default: a local cluster)")
    q.add_argument("--mpi-ranks", type=int, default=1, help="MPI ranks per LAMMPS job (default 1: no launcher)")
    q.add_argument(
        "--launcher",
        default=None,
        help="MPI launcher for --mpi-ranks > 1: mpirun (default, or $GRANMIX_LAUNCHER), mpiexec, srun, "
        "or a template with {n}, e.g. 'mpirun -np {n} --bind-to core'",
    )
    q.add_argument("--retry-failed", action="store_true", help="run failed points again")
    q.add_argument("--lmp", default=None, help="LAMMPS binary (default: lmp on PATH or $GRANMIX_LMP)")
    q.add_argument("--json", action="store_true", help="print the final status (done, failed, pending keys) as JSON")
    q.set_defaults(func=cmd_run)
    q = dsub.add_parser("stop", help="stop a running campaign cleanly (points resume from their checkpoints)")
    q.add_argument("folder", help="the campaign folder (holds campaign.json)")
    q.set_defaults(func=cmd_stop)
    q = dsub.add_parser("status", help="progress of a campaign")
    q.add_argument("folder", help="the campaign folder (holds campaign.json)")
    q.add_argument("--json", action="store_true", help="print the status as JSON")
    q.set_defaults(func=cmd_status)
    q = dsub.add_parser("reduce", help="reduce the finished points again from their kept series")
    q.add_argument("folder", help="the campaign folder (holds campaign.json)")
    q.set_defaults(func=cmd_reduce)
    q = dsub.add_parser(
        "archive",
        help="keep each finished point's series in FOLDER/series (compressed, to commit), so that dem reduce "
        "works on a fresh clone",
    )
    q.add_argument("folder", help="the campaign folder (holds campaign.json)")
    q.set_defaults(func=cmd_archive)
    q = dsub.add_parser("collect", help="write the finished points as a dataset of kind 'simulated'")
    q.add_argument("folder", help="the campaign folder (holds campaign.json)")
    q.add_argument("--id", required=True, help="id of the dataset to write")
    q.add_argument("--out", required=True, help="folder of datasets to write into")
    q.add_argument("--protocol", default=None, help="the protocol to collect, in a campaign of several")
    q.set_defaults(func=cmd_collect)
    q = dsub.add_parser("collect-paired", help="write the lubricated-minus-dry differences of paired runs as a dataset")
    q.add_argument("folder", help="the campaign folder (holds campaign.json)")
    q.add_argument("--lubricated", required=True, help="protocol of the lubricated runs")
    q.add_argument("--dry", required=True, help="protocol of their dry partners")
    q.add_argument("--id", required=True, help="id of the dataset to write")
    q.add_argument("--out", required=True, help="folder of datasets to write into")
    q.set_defaults(func=cmd_collect_paired)
    q = dsub.add_parser(
        "install-lammps",
        help="build lmp_granmix: the installed LAMMPS library with the corrected sheared lubrication",
        description="Fetch Debian's LAMMPS source (sha256-checked), patch lubricate/poly's fluid vorticity "
        "into a new style lubricate/poly/sheared, and compile it with liblammps into lmp_granmix under "
        "$GRANMIX_LAMMPS_HOME (default ~/.cache/granmix/lammps). Prints the binary's path.",
    )
    q.add_argument("--force", action="store_true", help="build again even if this patch's binary exists")
    q.add_argument(
        "--apt", action="store_true", help="first install Debian's lammps, liblammps-dev and patch with apt-get"
    )
    q.set_defaults(func=cmd_install_lammps)


def cmd_install_lammps(args: argparse.Namespace) -> int:
    """Build ``lmp_granmix`` (:func:`granmix.dem.lammps_build.build_lmp_granmix`) and print its path."""
    import shutil
    import subprocess
    import sys

    from granmix.dem.lammps_build import build_lmp_granmix

    have = shutil.which("mpicxx") and shutil.which("patch") and shutil.which("lmp")
    if args.apt and not (have and Path("/usr/include/lammps/lammps.h").is_file()):
        env = {"DEBIAN_FRONTEND": "noninteractive", "PATH": "/usr/sbin:/usr/bin:/sbin:/bin"}
        install = ["apt-get", "install", "-y", "-qq", "lammps", "liblammps-dev", "patch"]
        for cmd in (["apt-get", "update", "-qq"], install):
            if subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL).returncode != 0:
                raise GranmixError(f"{' '.join(cmd)} failed (root and Debian's package sources are needed)")
    path = build_lmp_granmix(force=args.force, log=lambda m: print(m, file=sys.stderr))
    print(path)
    return 0


def cmd_plan(args: argparse.Namespace) -> int:
    """``granmix dem plan``: write or extend a campaign's plan (refused at plan time if a point is unstable)."""
    from dataclasses import replace

    from granmix.dem.plan import default_points, plan_campaign
    from granmix.dem.protocols import CURRENT_PROTOCOL_VERSION, StatePoint, custom_protocol

    pts = default_points(args.protocol, n_particles=args.n_particles, seeds=tuple(args.seeds))
    proto = args.protocol
    custom = args.mu is not None or args.e_n is not None or args.eta0_star is not None
    if args.protocol_name is not None and not custom:
        raise GranmixError(
            f"--protocol-name {args.protocol_name!r} names a custom protocol: give --mu, --e-n or --eta0-star with it "
            f"(without them the points use {args.protocol!r} as it is)"
        )
    if custom:
        proto = custom_protocol(
            args.protocol, name=args.protocol_name, mu=args.mu, e_n=args.e_n, eta0_star=args.eta0_star
        ).name
        pts = [replace(p, protocol=proto) for p in pts]
    if args.nu or args.shear_rate_star:
        nus = args.nu or sorted({p.nu for p in pts})
        rates = args.shear_rate_star or sorted({p.shear_rate_star for p in pts})
        pts = [
            StatePoint(proto, nu, r, seed=s, n_particles=args.n_particles, protocol_version=CURRENT_PROTOCOL_VERSION)
            for s in args.seeds
            for nu in nus
            for r in rates
        ]
    from granmix.dem.deck import write_input
    from granmix.dem.protocols import stable_dt_fraction

    dt = args.dt_fraction if args.dt_fraction is not None else stable_dt_fraction(proto)
    pts = [replace(p, dt_fraction=dt) for p in pts]

    for p in pts:  # refuse at plan time what LAMMPS could not run stably
        write_input(p)
    if args.transient_strain is not None or args.measure_strain is not None:
        pts = [
            replace(
                p,
                **{
                    k: v
                    for k, v in (("transient_strain", args.transient_strain), ("measure_strain", args.measure_strain))
                    if v is not None
                },
            )
            for p in pts
        ]
    limit = args.time_limit
    if limit is None and not (Path(args.folder) / "campaign.json").exists():
        limit = 7200.0
    path = plan_campaign(args.folder, pts, time_limit_s=limit)
    print(f"{path}: {len(pts)} points planned")
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    """``granmix dem run``: run a campaign's pending points, one job per core, resuming stopped ones."""
    from granmix.dem.runner import run_campaign

    if args.jobs is not None and not 1 <= args.jobs <= 4096:
        raise GranmixError(f"--jobs {args.jobs}: the number of parallel jobs is a whole number from 1 to 4096")
    st = run_campaign(
        args.folder,
        jobs=args.jobs,
        executor=args.executor,
        scheduler=args.scheduler,
        lmp=args.lmp,
        retry_failed=args.retry_failed,
        mpi_ranks=args.mpi_ranks,
        launcher=args.launcher,
    )
    if getattr(args, "json", False):
        import json

        keys = {k: [_key(p) for p in st[k]] for k in ("done", "failed", "pending")}
        print(json.dumps({"folder": str(args.folder), **keys}, indent=1))
    else:
        print(f"{len(st['done'])} done, {len(st['failed'])} failed, {len(st['pending'])} pending")
    return 0 if not st["failed"] else 1


def _key(entry: object) -> str:
    """The point key of a status entry (a ``StatePoint`` or a result dict)."""
    return entry["key"] if isinstance(entry, dict) else entry.key


def cmd_stop(args: argparse.Namespace) -> int:
    """``granmix dem stop``: stop a running campaign cleanly (each point resumes from its checkpoint)."""
    from granmix.dem.runner import stop_campaign

    keys = stop_campaign(args.folder)
    print(
        f"{args.folder}: no new points will start; stopped {len(keys)} running point(s)"
        + (": " + ", ".join(keys) if keys else "")
        + ". Resume with: granmix dem run "
        + str(args.folder)
    )
    return 0


def cmd_status(args: argparse.Namespace) -> int:
    """``granmix dem status``: points done, failed and pending, and the machine time still to run."""
    from granmix.dem.plan import campaign_status

    st = campaign_status(args.folder)
    from granmix.dem.collect import estimated_cost_s, measured_speeds
    from granmix.dem.logs import point_progress
    from granmix.dem.protocols import measurement_plan, transient_segments
    from granmix.dem.records import machine_time_s

    lines = []
    progress = []
    for pt in st["pending"]:
        work = Path(args.folder) / "work" / pt.key
        k, kt = point_progress(work) if work.exists() else (0, 0)
        if k:
            lines.append(
                f"  in progress {pt.key}: segment {k} of {measurement_plan(pt).n_segments} done (resumes from there)"
            )
            progress.append({"key": pt.key, "stage": "measurement", "done": k, "of": measurement_plan(pt).n_segments})
        elif kt:
            lines.append(
                f"  in progress {pt.key}: transient segment {kt} of {len(transient_segments(pt))} done "
                "(resumes from there)"
            )
            progress.append({"key": pt.key, "stage": "transient", "done": kt, "of": len(transient_segments(pt))})
    speeds = measured_speeds(st["done"])
    left = sum(estimated_cost_s(pt, Path(args.folder) / "work" / pt.key, speeds) for pt in st["pending"]) / 3600
    hours = sum(machine_time_s(r) for r in st["done"] + st["failed"]) / 3600
    from granmix.dem.series_archive import archive_path

    own = [r for r in st["done"] if r["key"] not in set(st["superseded"])]  # this folder's own results
    archived = sum(archive_path(args.folder, r["key"]).exists() for r in own)
    if getattr(args, "json", False):
        print(
            json.dumps(
                {
                    "folder": str(args.folder),
                    "points": len(st["points"]),
                    "done": len(st["done"]),
                    "failed": [{"key": r["key"], "reason": r.get("reason")} for r in st["failed"]],
                    "pending": len(st["pending"]),
                    "done_by_rerun": len(st["superseded"]),
                    "rerun": st["plan"].get("superseded_by"),
                    "in_progress": progress,
                    "series_archived": archived,
                    "machine_time_core_hours": round(hours, 3),
                    "remaining_core_hours_estimate": round(left, 2),
                },
                indent=1,
            )
        )
        return 0
    print(
        f"{args.folder}: {len(st['done'])} done, {len(st['failed'])} failed, {len(st['pending'])} pending "
        f"of {len(st['points'])}"
        + (
            f" ({len(st['superseded'])} of the done are the re-run's results, {st['plan']['superseded_by']})"
            if st["plan"].get("superseded_by")
            else ""
        )
    )
    for r in st["failed"]:
        print(f"  failed {r['key']}: {r.get('reason')}")
    for ln in lines:
        print(ln)
    if own:
        print(
            f"series kept in {Path(args.folder) / 'series'}: {archived} of {len(own)} finished points"
            + ("" if archived == len(own) else " (granmix dem archive keeps those this machine still has)")
        )
    print(
        f"machine time so far: {hours:.2f} core-hours; still to run: about {left:.1f} core-hours"
        + (" (speed measured on this campaign's finished points)" if speeds else "")
    )
    return 0


def cmd_collect(args: argparse.Namespace) -> int:
    """``granmix dem collect``: a campaign's finished points as a dataset of kind ``simulated``."""
    from granmix.dem.collect import collect_dataset

    out = collect_dataset(args.folder, dataset_id=args.id, out_root=Path(args.out), protocol=args.protocol)
    print(f"wrote {out}")
    return 0


def cmd_collect_paired(args: argparse.Namespace) -> int:
    """``granmix dem collect-paired``: the paired differences of two protocols as a dataset."""
    from granmix.dem.paired import collect_paired_dataset
    from granmix.dem.plan import load_plan

    load_plan(args.folder)  # registers the plan's custom protocols
    out = collect_paired_dataset(
        args.folder, lubricated=args.lubricated, dry=args.dry, dataset_id=args.id, out_root=Path(args.out)
    )
    print(f"wrote {out}")
    return 0


def cmd_archive(args: argparse.Namespace) -> int:
    """``granmix dem archive``: keep the series of every finished point (``FOLDER/series/<key>.txt.xz``)."""
    from granmix.dem.series_archive import archive_campaign

    out = archive_campaign(args.folder)
    print(
        f"{len(out['written'])} series archived, {len(out['kept'])} archived before, "
        f"{len(out['no_series'])} finished points without a series on this machine"
    )
    return 0


def cmd_reduce(args: argparse.Namespace) -> int:
    """``granmix dem reduce``: reduce every finished point again from its kept series."""
    from granmix.dem.runner import rereduce_campaign

    keys = rereduce_campaign(args.folder)
    print(f"{len(keys)} points reduced again")
    return 0
