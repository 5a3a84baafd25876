"""The many-particle check of the corrected lubrication: nu = 0.5, St = 5, boxes of L_y ~ 5 and ~ 20.

``python scripts/run_box_shape_check.py`` (resumable: a run already in the output is not repeated;
each finished run is written at once, atomically) -> ``campaigns/checks/box-shape-nu0.50-St5.json``.

The point is the viscous map's ``ns2015-eta0.000316`` at ``nu = 0.5``, ``gammadot* = 1.58e-3``
(``St = gammadot* / eta0* = 5``), ``N = 500``, at protocol version 7, and its dry partner
``bidisperse-dry`` on the same packing. Each runs in two boxes of the cube's volume, ``L_y = 5`` and
``L_y = 20`` (``L_x = L_z = sqrt(V / L_y)``), the lubricated one with the corrected style and with
LAMMPS's stock one. What should hold if the lubrication is right: the mean spin is the flow's,
``<omega_z> / (-gammadot / 2)`` within 1 +- 0.15, and the liquid's excess over the dry partner,
``tau*(lubricated) - tau*(dry)``, is the same at both ``L_y`` within 2 combined standard errors.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

from granmix.dem.lammps_build import built_binary, patch_id
from granmix.dem.lubrication_checks import sheared_box_run
from granmix.dem.plan import load_plan, write_json_atomic
from granmix.dem.protocols import StatePoint, measurement_plan

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "campaigns" / "checks" / "box-shape-nu0.50-St5.json"
L_Y = (5.0, 20.0)


def runs() -> list[tuple[str, StatePoint, float, bool]]:
    load_plan(ROOT / "campaigns" / "viscous-v7")  # registers the eta0* protocols
    kw = dict(nu=0.5, shear_rate_star=0.00158, seed=1, n_particles=500, transient_strain=3.0, measure_strain=7.0)
    lub = StatePoint("ns2015-eta0.000316", protocol_version=7, dt_fraction=0.02, **kw)
    dry = StatePoint("bidisperse-dry", protocol_version=7, dt_fraction=0.02, **kw)
    out = []
    for ly in L_Y:
        out += [
            (f"corrected_Ly{ly:g}", lub, ly, False),
            (f"dry_Ly{ly:g}", dry, ly, False),
            (f"stock_Ly{ly:g}", lub, ly, True),
        ]
    return out


def main() -> int:
    done = json.loads(OUT.read_text()) if OUT.exists() else {"runs": {}}
    done.setdefault(
        "about",
        "granmix scripts/run_box_shape_check.py: our LAMMPS runs (kind simulated), nu = 0.5, St = 5, N = 500, "
        "protocol version 7; 'stock' runs use LAMMPS's own lubricate/poly, the rest lubricate/poly/sheared",
    )
    for name, pt, ly, stock in runs():
        if name in done["runs"]:
            continue
        L = measurement_plan(pt).box_length
        side = math.sqrt(L**3 / ly)
        t0 = time.time()
        res = sheared_box_run(pt, (side, ly, side), stock_lubrication=stock, lmp=str(built_binary()))
        res.update(wall_time_s=time.time() - t0, lammps_patch=patch_id(), name=name)
        done["runs"][name] = res
        OUT.parent.mkdir(parents=True, exist_ok=True)
        write_json_atomic(OUT, done)
        print(
            f"{name}: tau* {res['tau_star']:.4g} +- {res['tau_star_sem']:.2g}, spin ratio {res['spin_ratio']:.3f} "
            f"({res['wall_time_s']:.0f} s)",
            file=sys.stderr,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
