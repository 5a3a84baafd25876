"""Ship the 51 points of Boyer, Guazzelli & Pouliquen (2011) Fig. 3(b), digitised by a third party.

``python -m granmix.pipeline.build.boyer [--source FILE] [--out granmix/data/datasets]`` (the pipeline's
``boyer`` step). Writes ``boyer-2011-fig3b`` of kind ``digitised``: ``mu = tau / P_p`` against the
viscous number ``J = eta_f gammadot / P_p``, as clicked by the third party (Engauge Digitizer 12
export ``x,Curve1``), with the access route and what is known of the accuracy
(``docs/third-party-provenance.md``). Without ``--source`` the points are read from the copy the
dataset keeps in ``source/``, so a clone rebuilds it from what it holds.

Only the exported numbers are shipped. The cropped figure image and the Engauge project (which
embeds it) are not: they are a copy of the published figure, not data.
"""

from __future__ import annotations

import argparse
import csv
import io
from pathlib import Path

import pandas as pd

from granmix._repository import ROOT
from granmix.data.dataset import write_dataset

DATASET = "boyer-2011-fig3b"
MADE_BY = "granmix pipeline run --step boyer (granmix.pipeline.build.boyer)"


def read_points(text: str, where: str) -> pd.DataFrame:
    """The export's rows as ``viscous_number``, ``friction_coefficient``; refuses anything else, naming the line."""
    rows = list(csv.reader(io.StringIO(text)))
    if not rows or [c.strip() for c in rows[0]] != ["x", "Curve1"]:
        raise SystemExit(f"{where}:1: expected the header 'x,Curve1' of the Engauge export")
    out = []
    for k, r in enumerate(rows[1:], start=2):
        if not r:
            continue
        try:
            j, m = float(r[0]), float(r[1])
        except (IndexError, ValueError):
            raise SystemExit(f"{where}:{k}: not two numbers: {','.join(r)!r}") from None
        if not (j > 0 and 0 <= m < 5):
            raise SystemExit(f"{where}:{k}: J = {j} or mu = {m} outside the figure's axes (J > 0, 0 <= mu < 1.5)")
        out.append({"viscous_number": j, "friction_coefficient": m})
    return pd.DataFrame(out)


def main(argv: list[str] | None = None) -> int:
    """Build the Boyer Fig. 3(b) dataset (``python -m granmix.pipeline.build.boyer``)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--source", default=None, help="the Engauge export figure_data.csv (default: the shipped copy)")
    ap.add_argument("--out", default=str(ROOT / "granmix/data/datasets"))
    args = ap.parse_args(argv)
    src = Path(args.source) if args.source else ROOT / "granmix/data/datasets" / DATASET / "source/figure_data.csv"
    raw = src.read_bytes()
    table = read_points(raw.decode("utf-8"), str(src))
    meta = {
        "id": DATASET,
        "title": "Boyer, Guazzelli & Pouliquen 2011, Fig. 3(b): friction coefficient against the viscous number "
        "(experiments; points digitised by a third party)",
        "kind": "digitised",
        "citation": {
            "authors": "Boyer F., Guazzelli E., Pouliquen O.",
            "year": 2011,
            "title": "Unifying suspension and granular rheology",
            "journal": "Phys. Rev. Lett. 107, 188301",
            "doi": "10.1103/PhysRevLett.107.188301",
            "note": "the authors' experiments; the points were digitised from their Fig. 3(b) by a third party, "
            "not by the authors and not by granmix",
        },
        "source": "Fig. 3(b) of the cited paper (log J from 1e-6 to 1, linear mu from 0 to 1.5), digitised with "
        "Engauge Digitizer 12 by a third party; export figure_data.csv, kept byte for byte in source/",
        "material": None,
        "material_note": "PS spheres in PEG-ter and PMMA spheres in Triton in a pressure-imposed annular shear cell; "
        "the figure's two suspensions and its diamonds are lumped into one curve by the digitiser, and the imposed "
        "particle pressure of each point is not recorded. Compared in Boyer's own frame, mu(J), with the saturated "
        "DEM reference and with the model (tau / sigma_g against eta0 gammadot / sigma_g)",
        "columns": {
            "viscous_number": {"unit": "-", "description": "J = Iv = eta_f gammadot / P_p (the export's x)"},
            "friction_coefficient": {"unit": "-", "description": "mu = tau / P_p (the export's Curve1)"},
        },
        "dimensionless": {"viscous_number": "eta_f gammadot / P_p", "friction_coefficient": "tau / P_p"},
        "uncertainty": {},
        "uncertainty_note": "none stated and none invented: the digitiser states no error bars. Clicked by hand, the "
        "points are good to about 1 to 2 pixels, about 0.005 in mu and 2 % in J (the third party's accuracy note); "
        "the experiments' own scatter is not in the export",
        "licence": "numbers read off a published figure: facts, cited to the paper; shipped for research use with "
        "that citation",
        "provenance": {
            "access_route": {
                "repository": "psu-efd/Computing-in-CEE",
                "commit": "6de13860acd2b9ffd7872e3bf6b3d2d1f7dc2457",
                "commit_date": "2020-03-04",
                "folder": "chapter_3_interpolation_curve_fitting/rheology_BoyerEtAl2011/",
                "note": "teaching material of a civil-engineering course",
            },
            "attribution": "by the folder name, the notebook title beside it ('Boyer et al. (2011) for rheology of "
            "dense suspension') and the image itself (the layout of the PRL's Fig. 3b)",
            "axis_calibration": "screen (152, 463) -> (1e-6, 0), (738, 463) -> (1, 0), (152, 24) -> (1e-6, 1.5), x "
            "logarithmic (from the Engauge project)",
            "not_shipped": "figure_data.png (the cropped figure) and figure_data.dig (the Engauge project, which "
            "embeds it): a copy of the published figure, not data",
            "check": "the paper's law mu = mu1 + (mu2 - mu1) / (1 + I0 / J) + J + 5/2 phi_m J^(1/2) with mu1 = 0.32, "
            "mu2 = 0.7, I0 = 0.005, phi_m = 0.585 passes through the points with an RMS residual of 0.035 in mu "
            "(tests/data/test_boyer_points.py recomputes it)",
            "n_points": int(len(table)),
            "made_by": MADE_BY,
        },
    }
    out = write_dataset(Path(args.out) / DATASET, meta, table, {"source/figure_data.csv": raw})
    print(f"wrote {out} ({len(table)} points)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
