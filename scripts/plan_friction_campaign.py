"""Plan the dry friction campaign of issue 14 (``campaigns/friction``), run from the repository root.

``python scripts/plan_friction_campaign.py``, then ``granmix dem run campaigns/friction``;
``python scripts/plan_friction_campaign.py --second-seeds`` adds, for every finished point whose
stress is flagged non-stationary, the same state with seed 2 (at the end of the queue).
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


def main():
    import sys

    if "--second-seeds" in sys.argv[1:]:
        return second_seeds()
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
