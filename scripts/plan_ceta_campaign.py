"""Plan the ``C_eta`` campaign (``campaigns/ceta``): the paper's eq (40) estimator, replicated.

Run from anywhere: ``python scripts/plan_ceta_campaign.py``; then ``granmix dem run campaigns/ceta``.
Re-running it adds nothing already planned. Every point is protocol version 6: it records the
stress by channel (kinetic, contacts, lubrication) and the contact overlaps (``delta / h_min``).

The points run in this order (``run_first``):

1. **Checks** at ``nu = 0.60``, ``gammadot* = 1e-3``, where the two liquids of the paired runs sit
   at the time-step limit (squeeze damping ``c dt / m = 0.5`` per step):
   - the time step halved, ``eta0*`` = 2.15e-3 (``t_c / 125`` against ``t_c / 62.5``) and 4.3e-3
     (``t_c / 250`` against ``t_c / 125``), seeds 3 and 4, with a seed 4 at the usual time step
     (seed 3 at the usual step is the shipped version 5 pair);
   - the minimum gap doubled (``h_min = 0.001 d_ij`` against ``0.0005 d_ij``) at ``eta0* = 2.15e-3``,
     seeds 3 and 4: if the liquid's excess is the saturated squeeze dashpot it falls about as
     ``1 / h_min``;
   - the dry partners of the seed 4 runs (for the paired differences).
2. **The paper's estimator** at the paper's ``eta0* = 2.15e-4`` (Table 1): ``nu`` = 0.59, 0.60, 0.62,
   ``gammadot*`` = 1e-4, 3e-4, 1e-3, 3e-3, seeds 1, 2, 3, each lubricated point with a dry partner
   (``bidisperse-dry``, the same packing: same seed, preparation and time step). One seed at a time,
   lowest rate first, so that every finished seed gives a slope at each ``nu``.
3. **The ``eta0*`` ladder** above jamming at ``gammadot* = 1e-3`` (seed 3): ``eta0*`` = 5.4e-4 and
   1.08e-3 beside the shipped 2.15e-3 and 4.3e-3 and the dry ``eta0* = 0``; and points with the
   ladder's ``Sigma = eta0* gammadot*`` = 2.15e-6 at another Stokes number (``gammadot* = 3e-3``,
   ``eta0* = 7.17e-4``, ``St = 4.19`` against 0.465).

500 bidisperse spheres (diameters 1 and 1.4, equal numbers), as the shipped paired runs; strains
3 + 7 at ``gammadot* >= 1e-3``, 3 + 5 at 3e-4, 2 + 4 at 1e-4.
"""

from __future__ import annotations

import json
from pathlib import Path

from granmix.dem.plan import load_plan, plan_campaign, write_json_atomic
from granmix.dem.protocols import PROTOCOLS, StatePoint, custom_protocol, stable_dt_fraction

FOLDER = Path(__file__).resolve().parent.parent / "campaigns" / "ceta"
N = 500
VERSION = 6
ETA_PAPER = 2.15e-4  # Table 1
NUS = (0.59, 0.60, 0.62)
RATES = (1e-4, 3e-4, 1e-3, 3e-3)


def protocol(eta0_star: float, *, h_min: float | None = None) -> str:
    """The ``ns2015`` liquid at ``eta0*`` (and ``h_min``), registered under a name that says both."""
    if eta0_star == ETA_PAPER and h_min is None:
        return "ns2015"
    name = f"ns2015-eta{eta0_star:.3g}" + (f"-hmin{h_min:g}" if h_min is not None else "")
    if name not in PROTOCOLS:
        custom_protocol("ns2015", name=name, eta0_star=eta0_star, h_min=h_min)
    return name


def strains(rate: float) -> tuple[float, float]:
    return (3.0, 7.0) if rate >= 1e-3 else ((3.0, 5.0) if rate >= 3e-4 else (2.0, 4.0))


def point(proto: str, nu: float, rate: float, seed: int, dt: float) -> StatePoint:
    tr, me = strains(rate)
    return StatePoint(
        proto,
        nu,
        rate,
        seed=seed,
        n_particles=N,
        transient_strain=tr,
        measure_strain=me,
        dt_fraction=dt,
        protocol_version=VERSION,
    )


def pair(eta0_star: float, nu: float, rate: float, seed: int, dt: float | None = None) -> list[StatePoint]:
    """A lubricated point and its dry partner at the same time step (so on the same packing)."""
    lub = protocol(eta0_star)
    dt = dt if dt is not None else stable_dt_fraction(lub)
    return [point(lub, nu, rate, seed, dt), point("bidisperse-dry", nu, rate, seed, dt)]


def checks() -> list[StatePoint]:
    pts = []
    for eta in (10 * ETA_PAPER, 20 * ETA_PAPER):
        usual = stable_dt_fraction(protocol(eta))
        pts += pair(eta, 0.60, 1e-3, 4, usual)  # the usual step, a second clean seed
        pts += [point(protocol(eta), 0.60, 1e-3, s, usual / 2) for s in (3, 4)]
    hmin = protocol(10 * ETA_PAPER, h_min=2 * PROTOCOLS["ns2015"].h_min)
    usual = stable_dt_fraction(protocol(10 * ETA_PAPER))
    pts += [point(hmin, 0.60, 1e-3, s, usual) for s in (3, 4)]
    # dry partners of the halved steps (the same packings as the lubricated runs at that step)
    for eta in (10 * ETA_PAPER, 20 * ETA_PAPER):
        half = stable_dt_fraction(protocol(eta)) / 2
        pts += [point("bidisperse-dry", 0.60, 1e-3, s, half) for s in (3, 4)]
    return pts


def eq40() -> list[StatePoint]:
    return [p for seed in (1, 2, 3) for rate in RATES for nu in NUS for p in pair(ETA_PAPER, nu, rate, seed)]


def ladder() -> list[StatePoint]:
    pts = [p for eta in (2.5 * ETA_PAPER, 5 * ETA_PAPER) for nu in NUS for p in pair(eta, nu, 1e-3, 3)]
    # the same Sigma = eta0* gammadot* as eta0* = 2.15e-3 at 1e-3 (Sigma = 2.15e-6) at gammadot* = 3e-3,
    # so at St = 4.19 instead of 0.465 (the dry partner is that of the eq (40) points)
    sigma, rate = 10 * ETA_PAPER * 1e-3, 3e-3
    pts += [p for nu in NUS for p in pair(float(f"{sigma / rate:.4g}"), nu, rate, 3)]
    return pts


def main() -> None:
    order = checks() + eq40() + ladder()
    if (FOLDER / "campaign.json").exists():
        load_plan(FOLDER)
    plan_campaign(FOLDER, order, name="ceta", time_limit_s=14400.0)
    plan_path = FOLDER / "campaign.json"
    plan = json.loads(plan_path.read_text())
    plan["run_first"] = list(dict.fromkeys(p.key for p in order))
    write_json_atomic(plan_path, plan)
    print(f"{plan_path}: {len(plan['points'])} points, run in the listed order")


if __name__ == "__main__":
    main()
