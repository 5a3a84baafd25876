"""Plan the corrected-lubrication re-runs (protocol version 7) of every point the LAMMPS fault touches.

``python scripts/plan_lubrication_fix.py``; then ``granmix dem run campaigns/<name>-v7 --jobs 1``.

LAMMPS's ``lubricate/poly`` spins the sheared fluid ``L_y`` times too fast
(``docs/lammps-lubricate-shear.md``). The points touched are those whose lubrication has
tangential or one-body terms (``needs_sheared_style``: the ``ns2015`` family) below jamming
(``nu < 0.6``; at 0.6 and above the frictional network locks the spin, which the C_eta check
measures). The squeeze-only ``lubricated`` protocol and the dry partners are not touched (a test
shows the stock and corrected squeeze agree in a sheared box). For the C_eta campaign the issue's
check first: two points per concentration (0.59, 0.60, 0.62) at the paper's eta0*.
"""

from __future__ import annotations

from pathlib import Path

from granmix.dem.plan import load_plan
from granmix.dem.protocols import PROTOCOLS, SHEARED_LUBRICATION_VERSION, StatePoint, needs_sheared_style
from granmix.dem.rerun import plan_correction

ROOT = Path(__file__).resolve().parents[1] / "campaigns"
REASON = (
    "LAMMPS lubricate/poly adds the sheared fluid's spin as 0.5 h_rate[5], the tilt velocity gammadot L_y, not "
    "the vorticity gammadot/2: tangential and one-body lubrication act as if the fluid turned L_y times too fast "
    "(docs/lammps-lubricate-shear.md); re-run with lubricate/poly/sheared (lmp_granmix)"
)


def _below_jamming(pt: StatePoint) -> bool:
    return needs_sheared_style(PROTOCOLS[pt.protocol]) and pt.nu < 0.6


def _ceta_check_keys() -> list[str]:
    """Two points per concentration at the paper's eta0* (protocol ns2015): seed 1 at 1e-3 and 1e-4."""
    plan = load_plan(ROOT / "ceta")
    pts = [StatePoint(**p) for p in plan["points"]]
    keys = []
    for nu in (0.59, 0.60, 0.62):
        for rate in (1e-3, 1e-4):
            keys += [
                p.key
                for p in pts
                if p.protocol == "ns2015" and p.nu == nu and p.shear_rate_star == rate and p.seed == 1
            ]
    return keys


def main() -> int:
    v = SHEARED_LUBRICATION_VERSION
    for name, out in (("viscous", "viscous-v7"), ("suspension-v6", "suspension-v7")):
        path = plan_correction(ROOT / name, _below_jamming, version=v, reason=REASON, folder=ROOT / out)
        print(f"{path}: {len(load_plan(path.parent)['points'])} points")
    keys = _ceta_check_keys()
    path = plan_correction(
        ROOT / "ceta",
        lambda pt: needs_sheared_style(PROTOCOLS[pt.protocol]),
        version=v,
        reason=REASON + "; first the check at two points per nu (re-run a nu if either moves by > 2 se)",
        keys=keys,
    )
    print(f"{path}: {len(load_plan(path.parent)['points'])} points")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
