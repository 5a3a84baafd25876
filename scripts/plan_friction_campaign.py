"""Plan the dry friction campaign of the friction series (``campaigns/friction``), run from the repository root.

``python scripts/plan_friction_campaign.py``, then ``granmix dem run campaigns/friction``;
``python scripts/plan_friction_campaign.py --second-seeds`` adds, for every finished point whose
stress is flagged non-stationary, the same state with seed 2 (at the end of the queue);
``--drift-reruns`` re-runs the flagged frictional points with protocol version 5 (see :func:`drift_reruns`).
The protocol of ``granmix-dem-dry`` (diameters 1 +- 5 %, ``e_n = 0.7``, 1000 spheres) with the
friction changed: ``mu`` = 0, 0.1, 0.3, 0.7 and 1.0 (0.5 is ``granmix-dem-dry``). Per ``mu``, four
concentrations above the eq (1) estimate of ``nu_c`` (+0.005, +0.01, +0.02, +0.035) and two below
(-0.01, -0.03), each at ``gammadot*`` = 1e-4, 1e-3 and 1e-2, so that the low-rate stress pins
``nu_J`` from both sides. Re-running it adds nothing already planned.
"""

from __future__ import annotations

import json
from pathlib import Path

from granmix.dem.plan import measure_strain, plan_campaign, write_json_atomic
from granmix.dem.protocols import StatePoint, custom_protocol
from granmix.model import nu_c_from_friction

FOLDER = Path("campaigns/friction")
FRICTIONS = (0.0, 0.1, 0.3, 0.7, 1.0)
ABOVE = (0.005, 0.01, 0.02, 0.035)
BELOW = (-0.01, -0.03)
RATES = (1e-4, 1e-3, 1e-2)


def second_seeds() -> None:
    """Plan seed 2 of every finished point whose tau* or p* series is flagged non-stationary."""
    from dataclasses import replace

    from granmix.dem.plan import campaign_status

    st = campaign_status(FOLDER)
    keys = {p.key for p in st["points"]}
    flagged = [
        StatePoint(**r["point"])
        for r in st["done"]
        if r["point"]["seed"] == 1 and any("non-stationary" in w for w in r.get("warnings", []))
    ]
    new = [q for q in (replace(p, seed=2) for p in flagged) if q.key not in keys]
    if not new:
        print("no new second seeds to plan")
        return
    plan_campaign(FOLDER, new)
    plan = json.loads((FOLDER / "campaign.json").read_text())
    plan["run_first"] = plan.get("run_first", []) + [q.key for q in new]
    write_json_atomic(FOLDER / "campaign.json", plan)
    for q in new:
        print(f"planned {q.key}")


def drift_reruns() -> None:
    """Re-run with protocol version 5 (seed 3) every finished frictional point of version 4 whose stress
    is flagged: non-stationary, or biased by the box's drift (``granmix.dem.records.drift_flags``).

    Version 4's checkpoints gave the box a drift at high friction (LAMMPS issue 3022; ``docs/dem.md``,
    "The drift at segment boundaries"); most non-stationary series of ``mu >= 0.3`` are that drift.
    Seed 3 gives the re-runs their own keys beside the version 4 results, which stay as they are. The
    version 4 second seeds not yet run are taken out of the plan (they would drift the same way).
    The cheap rates run first.
    """
    from dataclasses import replace

    from granmix.dem.plan import campaign_status, load_plan
    from granmix.dem.records import drift_flags

    st = campaign_status(FOLDER)
    keys = {p.key for p in st["points"]}
    bad = [
        StatePoint(**r["point"])
        for r in st["done"]
        if r["point"]["protocol_version"] == 4
        and r["point"]["protocol"] != "dry-mu0"  # frictionless: no tangential history, no drift
        and (
            any("non-stationary" in w and w.split(" ")[0] in ("tau_star", "p_star") for w in r.get("warnings", []))
            or drift_flags(r)
        )
    ]
    states = {(p.protocol, p.nu, p.shear_rate_star): p for p in bad if p.seed == 1}
    states.update(
        {(p.protocol, p.nu, p.shear_rate_star): p for p in bad if (p.protocol, p.nu, p.shear_rate_star) not in states}
    )
    new = [replace(p, seed=3, protocol_version=5) for p in states.values()]
    new = sorted((q for q in new if q.key not in keys), key=lambda q: (-q.shear_rate_star, q.protocol, q.nu))
    plan = load_plan(FOLDER)
    done = {r["key"] for r in st["done"]}
    dropped = [
        p["protocol"] + f" nu={p['nu']} {p['shear_rate_star']:g} s{p['seed']}"
        for p in plan["points"]
        if p["seed"] == 2
        and p.get("protocol_version") == 4
        and StatePoint(**p).key not in done
        and p["protocol"] != "dry-mu0"
    ]
    plan["points"] = [
        p
        for p in plan["points"]
        if not (
            p["seed"] == 2
            and p.get("protocol_version") == 4
            and StatePoint(**p).key not in done
            and p["protocol"] != "dry-mu0"
        )
    ]
    write_json_atomic(FOLDER / "campaign.json", plan)
    if new:
        plan_campaign(FOLDER, new)
        plan = json.loads((FOLDER / "campaign.json").read_text())
        plan["run_first"] = [q.key for q in new] + [
            k for k in plan.get("run_first", []) if k not in {q.key for q in new}
        ]
        write_json_atomic(FOLDER / "campaign.json", plan)
    for d in dropped:
        print(f"dropped {d} (version 4, not run)")
    for q in new:
        print(f"planned {q.key} (version 5)")


def main(argv: list[str] | None = None):
    import argparse

    ap = argparse.ArgumentParser(description="plan the friction campaign (campaigns/friction)")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--second-seeds", action="store_true", help="add a second seed to the non-stationary points")
    g.add_argument("--drift-reruns", action="store_true", help="plan the version 5 re-runs of drift-biased points")
    args = ap.parse_args(argv)
    if args.second_seeds:
        return second_seeds()
    if args.drift_reruns:
        return drift_reruns()
    pts = []
    for mu in FRICTIONS:
        proto = custom_protocol("dry", name=f"dry-mu{mu:g}", mu=mu).name
        nu_c = nu_c_from_friction(mu)
        for dnu in BELOW + ABOVE:
            nu = round(min(nu_c + dnu, 0.70), 3)
            for r in RATES:
                pts.append(
                    StatePoint(
                        proto,
                        nu,
                        r,
                        n_particles=1000,
                        transient_strain=2.0 if r < 1e-2 else 5.0,
                        measure_strain=measure_strain(r),
                        protocol_version=4,
                    )
                )
    plan_campaign(FOLDER, pts, name="friction", time_limit_s=7200.0)
    plan = json.loads((FOLDER / "campaign.json").read_text())
    # the concentrations nearest jamming at the lowest rate first: they pin nu_J and cost the most
    plan["run_first"] = [
        p.key for p in sorted(pts, key=lambda p: (p.shear_rate_star, abs(p.nu - 0.6))) if p.shear_rate_star == 1e-4
    ]
    write_json_atomic(FOLDER / "campaign.json", plan)
    print(f"{FOLDER / 'campaign.json'}: {len(plan['points'])} points")


if __name__ == "__main__":
    main()
