"""Campaigns run again at a later protocol version, and the results that supersede the originals.

A result file's name is the point's key, and the key does not hold the protocol version: a
re-run at version 6 of a version 2 point would overwrite its result. So a re-run is a campaign of
its own, ``<campaign>-v<version>``, beside the original, with the same points at the new version.
:func:`plan_rerun` writes it, and records the link in both plans: the re-run's ``rerun_of`` and
the original's ``superseded_by`` (each the other folder's name, both folders in one parent).

:func:`granmix.dem.plan.campaign_status` follows ``superseded_by``: a point of the original
whose re-run has finished is reported with the re-run's result, and every other point with the
original's. So the shipped datasets are rebuilt from the newest result of each state, point by
point as the re-run progresses, and each row says which rule gave its errors (``sem_method``).
:func:`rerun_comparison` compares the two runs of each re-run state.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import pandas as pd

from granmix._errors import GranmixError

from .checks import compare_reruns
from .plan import campaign_status, load_plan, plan_campaign, write_json_atomic
from .protocols import StatePoint
from .records import point_to_record

__all__ = [
    "RERUN_VERSION",
    "plan_rerun",
    "plan_correction",
    "adopt_correction",
    "correction_comparison",
    "rerun_comparison",
    "rerun_folder",
]

#: the protocol version a re-run plans its points at (errors by ``emcee.autocorr.integrated_time``,
#: the drift fix, overlaps and the stress by channel recorded, series kept)
RERUN_VERSION = 6


def rerun_folder(source: str | Path, version: int = RERUN_VERSION) -> Path:
    """Where the re-run of campaign ``source`` at ``version`` lives: ``<source>-v<version>`` beside it."""
    source = Path(source)
    return source.with_name(f"{source.name}-v{version}")


def plan_rerun(source: str | Path, version: int = RERUN_VERSION) -> Path:
    """Plan every point of campaign ``source`` again at protocol ``version``; returns the re-run's plan.

    The re-run keeps each point's state (concentration, rate, seed, size, strains, time step),
    the original's ``run_first`` order and per-job time limit. Planning again adds nothing already
    planned. A point of the original planned at ``version`` or later already is not re-run.
    The original's plan gains ``superseded_by`` (nothing else of it changes).
    """
    source = Path(source)
    plan = load_plan(source)
    if plan.get("rerun_of"):
        raise GranmixError(f"{source}: is itself a re-run (of {plan['rerun_of']!r}); re-run the original")
    folder = rerun_folder(source, version)
    if plan.get("superseded_by") not in (None, folder.name):
        raise GranmixError(
            f"{source / 'campaign.json'}: already superseded by {plan['superseded_by']!r}, not {folder.name!r}"
        )
    if (folder / "campaign.json").exists():
        other = load_plan(folder).get("rerun_of")
        if other != source.name:
            raise GranmixError(
                f"{folder / 'campaign.json'}: a campaign that is not the re-run of {source.name!r} "
                f"(its rerun_of is {other!r}); it is left as it is"
            )
    points = [
        replace(pt, protocol_version=version)
        for pt in (StatePoint(**p) for p in plan["points"])
        if pt.protocol_version < version
    ]
    if not points:
        raise GranmixError(f"{source}: every point is planned at version {version} or later; nothing to re-run")
    path = plan_campaign(folder, points, name=folder.name, time_limit_s=plan.get("time_limit_s"))
    rerun = load_plan(folder)
    keys = {pt.key for pt in points}
    rerun["rerun_of"] = source.name
    rerun["run_first"] = [k for k in plan.get("run_first", []) if k in keys]
    write_json_atomic(path, rerun)
    if plan.get("superseded_by") != folder.name:
        plan["superseded_by"] = folder.name
        write_json_atomic(source / "campaign.json", plan)
    return path


def rerun_comparison(source: str | Path, keys: set[str] | None = None) -> dict | None:
    """The re-run states of campaign ``source`` against their original runs (``None`` without a re-run).

    :func:`granmix.dem.checks.compare_reruns` on the records of both runs of each state the
    re-run has finished (of the points ``keys`` only, if given: one dataset's), with how many
    points are re-run so far (``n_rerun``) of how many (``n_points``).
    """
    source = Path(source)
    plan = load_plan(source)
    if not plan.get("superseded_by"):
        return None
    folder = source.with_name(plan["superseded_by"])
    keep = (lambda k: True) if keys is None else (lambda k: k in keys)  # noqa: E731
    new = [r for r in campaign_status(folder, follow_rerun=False)["done"] if keep(r["key"])]
    old = [r for r in campaign_status(source, follow_rerun=False)["done"] if keep(r["key"])]
    n_points = sum(keep(StatePoint(**p).key) for p in plan["points"])
    out = {"rerun": folder.name, "n_rerun": len(new), "n_points": n_points}
    if not new:
        return out
    table = lambda results: pd.DataFrame([dict(point_to_record(r), key=r["key"]) for r in results])  # noqa: E731
    comp = compare_reruns(table(new), table(old), on=["key"]) if old else {"states": [], "n": 0}
    return dict(comp, **out)


def plan_correction(
    source: str | Path,
    select: Callable[[StatePoint], bool],
    *,
    version: int,
    reason: str,
    keys: list[str] | None = None,
    folder: str | Path | None = None,
) -> Path:
    """Plan the points of campaign ``source`` that ``select(point)`` picks again at ``version``, beside it.

    A correction is a re-run of some points only (those a fault touched), in
    ``<source>-v<version>``; its plan records ``corrects`` (the source's name) and ``reason``.
    Unlike :func:`plan_rerun` it does not mark the source ``superseded_by``: the source's results
    stay what the shipped datasets read until the correction is complete and every product that
    depends on it is rebuilt at once (a dataset of half corrected, half faulty rows would be
    neither). ``keys`` restricts the points further to those keys. ``folder``: where to plan it
    (default ``<source>-v<version>``). Planning again adds nothing already planned.
    """
    source = Path(source)
    plan = load_plan(source)
    folder = Path(folder) if folder is not None else rerun_folder(source, version)
    if (folder / "campaign.json").exists():
        other = load_plan(folder).get("corrects")
        if other != source.name:
            raise GranmixError(
                f"{folder / 'campaign.json'}: a campaign that does not correct {source.name!r} "
                f"(its corrects is {other!r}); it is left as it is"
            )
    points = [
        replace(pt, protocol_version=version)
        for pt in (StatePoint(**p) for p in plan["points"])
        if pt.protocol_version < version and select(pt) and (keys is None or pt.key in keys)
    ]
    if not points:
        raise GranmixError(f"{source}: no point to correct at version {version}")
    path = plan_campaign(folder, points, name=folder.name, time_limit_s=plan.get("time_limit_s"))
    fixed = load_plan(folder)
    fixed["corrects"] = source.name
    fixed["reason"] = reason
    write_json_atomic(path, fixed)
    return path


def correction_comparison(folder: str | Path) -> dict:
    """The finished points of correction campaign ``folder`` against the faulty runs they correct.

    :func:`granmix.dem.checks.compare_reruns` on the two runs of each finished state (matched on
    the key), plus per state the lubrication channel's share of ``tau*`` in each run, and a summary:
    how many points are finished of how many, the mean and RMS shift of ``tau*`` in combined
    standard errors, how many moved by more than 2, and how many had a negative lubrication
    channel before and after. The shifts are not noise around zero: the correction changes the
    physics, so the distribution is the measurement of the fault's size, point by point.
    """
    folder = Path(folder)
    plan = load_plan(folder)
    if not plan.get("corrects"):
        raise GranmixError(f"{folder / 'campaign.json'}: not a correction campaign (no 'corrects')")
    source = folder.with_name(str(plan["corrects"]))
    old_by_key = {r["key"]: r for r in campaign_status(source, follow_rerun=False)["done"]}
    new = [r for r in campaign_status(folder, follow_rerun=False)["done"] if r["key"] in old_by_key]
    out: dict = {"corrects": source.name, "n_points": len(plan["points"]), "n_done": len(new)}
    if not new:
        return out
    table = lambda results: pd.DataFrame([dict(point_to_record(r), key=r["key"]) for r in results])  # noqa: E731
    comp = compare_reruns(table(new), table([old_by_key[r["key"]] for r in new]), on=["key"])
    share = {}
    for r in new:
        o = old_by_key[r["key"]]
        share[r["key"]] = {
            w: (res.get("tau_star_lubrication", float("nan")) / res["tau_star"]) for w, res in (("new", r), ("old", o))
        }
    for row in comp["states"]:
        row["lubrication_share_new"] = share[row["key"]]["new"]
        row["lubrication_share_old"] = share[row["key"]]["old"]
        row["protocol"] = next(r["point"]["protocol"] for r in new if r["key"] == row["key"])
    z = [row["tau_star_shift_z"] for row in comp["states"]]
    out.update(
        comp,
        mean_shift_z_tau=float(sum(z) / len(z)),
        n_moved_over_2se_tau=int(sum(abs(v) > 2 for v in z)),
        n_negative_lubrication_old=int(sum(s["old"] < 0 for s in share.values())),
        n_negative_lubrication_new=int(sum(s["new"] < 0 for s in share.values())),
        note="shift_z: (corrected - faulty) / hypot(sem_corrected, sem_faulty) of tau* and p*; "
        "lubrication_share: the lubrication channel's tau* (pair forces less contacts, as LAMMPS books "
        "the xy virial) over the total",
    )
    return out


def adopt_correction(folder: str | Path) -> Path:
    """Make the shipped datasets read correction campaign ``folder``: its source plan gains ``corrected_by``.

    Refused (nothing changed) unless every planned point of the correction is done: a dataset of
    half corrected, half faulty rows would be neither. From then on
    :func:`granmix.dem.plan.campaign_status` of the source (or of the original it re-runs) reports
    each corrected point with the correction's result. Returns the source's plan path.
    """
    folder = Path(folder)
    plan = load_plan(folder)
    if not plan.get("corrects"):
        raise GranmixError(f"{folder / 'campaign.json'}: not a correction campaign (no 'corrects')")
    st = campaign_status(folder, follow_rerun=False)
    if st["pending"] or st["failed"]:
        raise GranmixError(
            f"{folder}: {len(st['pending'])} point(s) pending and {len(st['failed'])} failed of "
            f"{len(st['points'])}; a correction is adopted whole, when every point is done"
        )
    source = folder.with_name(str(plan["corrects"]))
    src = load_plan(source)
    if src.get("corrected_by") not in (None, folder.name):
        raise GranmixError(f"{source / 'campaign.json'}: already corrected by {src['corrected_by']!r}")
    src["corrected_by"] = folder.name
    write_json_atomic(source / "campaign.json", src)
    return source / "campaign.json"
