"""Plan the viscous map at controlled softness (``campaigns/viscous``): the saturated reference by its controls.

``python scripts/plan_viscous_map.py``; then ``granmix dem run campaigns/viscous``. Re-running it
adds nothing already planned. Every point is protocol version 6 (overlaps and stress by channel).

For rigid grains the relative viscosity depends on ``nu`` and the Stokes number ``St = gammadot* /
eta0*`` only; soft grains add a third control, the overlap of their contacts against the
lubrication's minimum gap, ``delta / h_min``. The map holds softness fixed and small: at each
``nu`` the stress scale ``Sigma = eta0* gammadot*`` is chosen so that ``p*`` stays near ``2e-5``
(``delta / h_min <= 0.05``), and ``St`` is spanned at fixed ``Sigma`` with ``eta0* = sqrt(Sigma / St)``
and ``gammadot* = sqrt(Sigma St)``:

* faithful variant ``ns2015`` at ``nu`` = 0.45, 0.50, 0.53, 0.55 with ``Sigma`` = 1.3e-6, 5e-7,
  2e-7, 8e-8, and ``St`` = 0.05, 0.15, 0.5, 1.5, 5, 15, 50;
* one repeat per ``nu`` at ten times ``Sigma`` and ``St = 0.5``: does softness move ``eta_r``?
* dry partners (``bidisperse-dry``, the same packing) of the ``St`` = 5, 15, 50 points, for the
  inertial branch.

Cheapest points first (the runner's order), 500 bidisperse spheres as the other saturated
campaigns; strains 3 + 7 at ``gammadot* >= 1e-3``, 2 + 4 below. The time step follows the
squeeze damping of each ``eta0*`` (:func:`granmix.dem.protocols.stable_dt_fraction`).
"""

from __future__ import annotations

from pathlib import Path

from granmix.dem.plan import load_plan, plan_campaign
from granmix.dem.protocols import PROTOCOLS, StatePoint, custom_protocol, stable_dt_fraction

FOLDER = Path(__file__).resolve().parent.parent / "campaigns" / "viscous"
N = 500
VERSION = 6
SIGMA = {0.45: 1.3e-6, 0.50: 5e-7, 0.53: 2e-7, 0.55: 8e-8}
STOKES = (0.05, 0.15, 0.5, 1.5, 5.0, 15.0, 50.0)


def liquid(eta0_star: float) -> str:
    name = f"ns2015-eta{eta0_star:.3g}"
    if name not in PROTOCOLS:
        custom_protocol("ns2015", name=name, eta0_star=float(f"{eta0_star:.3g}"))
    return name


def point(proto: str, nu: float, rate: float, dt: float) -> StatePoint:
    tr, me = (3.0, 7.0) if rate >= 1e-3 else (2.0, 4.0)
    return StatePoint(
        proto,
        nu,
        float(f"{rate:.3g}"),
        seed=1,
        n_particles=N,
        transient_strain=tr,
        measure_strain=me,
        dt_fraction=dt,
        protocol_version=VERSION,
    )


def map_points() -> list[StatePoint]:
    pts = []
    for nu, sigma in SIGMA.items():
        for st in STOKES:
            eta, rate = (sigma / st) ** 0.5, (sigma * st) ** 0.5
            proto = liquid(eta)
            dt = stable_dt_fraction(proto)
            pts.append(point(proto, nu, rate, dt))
            if st >= 5:
                pts.append(point("bidisperse-dry", nu, rate, dt))
        eta, rate = (10 * sigma / 0.5) ** 0.5, (10 * sigma * 0.5) ** 0.5
        proto = liquid(eta)
        pts.append(point(proto, nu, rate, stable_dt_fraction(proto)))
    return pts


def main() -> None:
    if (FOLDER / "campaign.json").exists():
        load_plan(FOLDER)
    path = plan_campaign(FOLDER, map_points(), name="viscous", time_limit_s=14400.0)
    print(f"{path}: planned; cheapest first")


if __name__ == "__main__":
    main()
