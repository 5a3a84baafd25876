"""Plan the suspension-reference campaign of the saturated reference (``campaigns/suspension``).

Run from the repository root: ``python scripts/plan_suspension_campaign.py``; then
``granmix dem run campaigns/suspension``. Re-running it adds nothing that is already planned.
``--drift-reruns`` adds the paired runs again with protocol version 5 (see :func:`drift_reruns`).

Design (the numbers are in ``docs/dem.md``):

* two liquid variants, ``ns2015`` (Ness & Sun's lubrication: squeeze, shear and pump modes) and
  ``ns2015-drag`` (the same plus a one-body Stokes drag relative to the imposed flow), 500
  bidisperse spheres (diameters 1 and 1.4, equal numbers), ``mu = 1``, ``e_n = 0.7``; 3 strains
  of transient and 7 measured at ``gammadot* = 1e-3``, 2 and 4 at 1e-4;
* the Stokes number ``St = gammadot* / eta0*`` is set through ``eta0*`` (hard-particle scaling,
  checked by one pair of points with the same ``St``): ``eta0*`` = 2.15e-3, 2.15e-4 and 2.15e-5
  (ten, one and a tenth of the paper's) at ``gammadot*`` = 1e-3, and 2.15e-3 at 1e-4, so that
  ``St`` = 0.0465, 0.465, 4.65 and 46.5 with no point above ``gammadot* = 1e-3``;
* paired runs for ``C_eta``: at ``nu`` = 0.58 (just below ``nu_c``) and 0.59, 0.60, 0.62 a
  ``bidisperse-dry`` partner (same packing, seed and time step, no liquid) of each ``ns2015``
  point at ``gammadot* = 1e-3``, for ``eta0*`` = 2.15e-3 (and 4.3e-3 above ``nu_c``);
* the time step is ``t_c / 50`` unless the squeeze damping at the minimum gap needs less
  (:func:`granmix.dem.protocols.lubrication_damping_per_step`).
"""

from __future__ import annotations

from pathlib import Path

from granmix.dem.plan import plan_campaign
from granmix.dem.protocols import PROTOCOLS, StatePoint, custom_protocol, stable_dt_fraction

FOLDER = Path("campaigns/suspension")
N = 500
ETA_PAPER = 2.15e-4
BELOW = (0.50, 0.55, 0.57, 0.58)
ABOVE = (0.59, 0.60, 0.62)


def protocol(base: str, eta0_star: float) -> str:
    if eta0_star == ETA_PAPER:
        return base
    name = f"{base}-eta{eta0_star:.3g}"
    if name not in PROTOCOLS:
        custom_protocol(base, name=name, eta0_star=eta0_star)
    return name


def dt_fraction(proto: str) -> float:
    return stable_dt_fraction(proto)


def point(proto, nu, rate, *, dt=None, seed=1, version=4):
    # 3 strains of transient and 7 measured at 1e-3; 2 + 4 at the lower rates (cost ~ 1 / St)
    strains = (3.0, 7.0) if rate >= 1e-3 else (2.0, 4.0)
    return StatePoint(
        proto,
        nu,
        rate,
        seed=seed,
        n_particles=N,
        transient_strain=strains[0],
        measure_strain=strains[1],
        protocol_version=version,
        dt_fraction=dt if dt is not None else dt_fraction(proto),
    )


def acceptance(variant, nus):
    """St = 0.465, 4.65 and 46.5 at gammadot* = 1e-3."""
    return [
        point(protocol(variant, eta), nu, 1e-3) for nu in nus for eta in (10 * ETA_PAPER, ETA_PAPER, ETA_PAPER / 10)
    ]


def paired(eta, nus, seed=1, version=4):
    lub = protocol("ns2015", eta)
    dt = dt_fraction(lub)
    return [
        p
        for nu in nus
        for p in (
            point(lub, nu, 1e-3, dt=dt, seed=seed, version=version),
            point("bidisperse-dry", nu, 1e-3, dt=dt, seed=seed, version=version),
        )
    ]


def drift_reruns():
    """The paired runs for ``C_eta`` again with protocol version 5 (seed 3, both partners).

    Version 4's checkpoints gave the box a drift whose kinetic stress biases ``tau*`` (``docs/dem.md``,
    "The drift at segment boundaries"); at ``eta0*`` = 4.3e-3 every pair above ``nu_c`` had a partner
    flagged ``drift-biased``. They run before anything else still pending.
    """
    import json

    from granmix.dem.plan import load_plan, write_json_atomic

    load_plan(FOLDER)
    new = paired(10 * ETA_PAPER, (0.58,) + ABOVE, seed=3, version=5) + paired(20 * ETA_PAPER, ABOVE, seed=3, version=5)
    plan_campaign(FOLDER, new)
    plan_path = FOLDER / "campaign.json"
    plan = json.loads(plan_path.read_text())
    keys = [p.key for p in new]
    plan["run_first"] = keys + [k for k in plan.get("run_first", []) if k not in keys]
    write_json_atomic(plan_path, plan)
    for k in keys:
        print(f"planned {k} (version 5)")


def main():
    """The points in the order they run: the checks first, the longest last."""

    def low_st(variant, nus):  # St = 0.0465
        return [point(protocol(variant, 10 * ETA_PAPER), nu, 1e-4) for nu in nus]

    order = (
        acceptance("ns2015", (0.50, 0.55))
        + acceptance("ns2015-drag", (0.50, 0.55))
        + paired(10 * ETA_PAPER, (0.58,) + ABOVE)
        # hard-particle scaling: St = 0.465 also as eta0* = 2.15e-4 at gammadot* = 1e-4
        + [point("ns2015", 0.55, 1e-4)]
        + low_st("ns2015", (0.50, 0.55))
        + acceptance("ns2015", (0.57, 0.58))
        + acceptance("ns2015-drag", (0.57, 0.58))
        + paired(20 * ETA_PAPER, ABOVE)
        + low_st("ns2015-drag", (0.50, 0.55))
        # time step t_c / 25 against t_c / 50 where the lubrication allows it (eta0* = 2.15e-4)
        + [point("ns2015", 0.55, 1e-3, dt=0.04)]
        # second packings of the pairs (500 spheres: the dry partner at 0.60 has a 7 % error)
        + paired(10 * ETA_PAPER, (0.58,) + ABOVE, seed=2)
        # the hard-particle check failed at nu = 0.55 (eta_r 371 at gammadot* = 1e-3 against 148 at 1e-4,
        # both St = 0.465): the same check at 0.50, and for the drag variant
        + [point("ns2015", 0.50, 1e-4), point("ns2015-drag", 0.55, 1e-4)]
    )
    plan_campaign(FOLDER, order, name="suspension", time_limit_s=14400.0)
    import json

    from granmix.dem.plan import write_json_atomic

    plan_path = FOLDER / "campaign.json"
    plan = json.loads(plan_path.read_text())
    plan["run_first"] = list(dict.fromkeys(p.key for p in order))
    write_json_atomic(plan_path, plan)
    print(f"{plan_path}: {len(plan['points'])} points, run in the listed order")


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description="plan the suspension campaign (campaigns/suspension)")
    ap.add_argument("--drift-reruns", action="store_true", help="plan the re-runs of drift-biased points")
    drift_reruns() if ap.parse_args().drift_reruns else main()
