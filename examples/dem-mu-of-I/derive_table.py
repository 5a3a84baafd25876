"""Write ``mu_of_I.csv``: the shipped dry DEM runs (``granmix-dem-dry``) as a pressure-imposed table.

``python derive_table.py`` (from this folder). Every row is one of our own LAMMPS runs (kind
``simulated``, after Chialvo et al. 2012's protocol; not the authors' points), read the other way
round: the particle pressure ``p*`` it measured, its inertial number ``I = gammadot* / sqrt(p*)``
(``d = rho_p = 1`` in the runs' units) and its stress ratio ``mu = tau* / p*`` with its standard
error. Rows the dataset flags (not a steady state) are left out. The pressure's own error is not
carried: the pressure-imposed model treats ``p*`` as imposed.
"""

from __future__ import annotations

import math
from pathlib import Path

from granmix.data import load
from granmix.data.dataset import flagged

HERE = Path(__file__).resolve().parent


def main() -> int:
    ds = load("granmix-dem-dry")
    df = ds.table
    keep = ~flagged(df, "stress_ratio") & ~flagged(df, "p_star")
    lines = [
        "# granmix-dem-dry (our LAMMPS runs after Chialvo et al. 2012's protocol, kind simulated) read at imposed",
        "# pressure by examples/dem-mu-of-I/derive_table.py: p* measured, I = gammadot* / sqrt(p*), mu = tau*/p*",
        "p_star,I,mu,mu_err",
    ]
    for _, r in df[keep].iterrows():
        lines.append(
            f"{r['p_star']:.10g},{r['shear_rate_star'] / math.sqrt(r['p_star']):.10g},"
            f"{r['stress_ratio']:.10g},{r['stress_ratio_sem']:.4g}"
        )
    (HERE / "mu_of_I.csv").write_text("\n".join(lines) + "\n")
    print(f"mu_of_I.csv: {len(lines) - 3} rows of {len(df)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
