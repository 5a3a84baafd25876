"""Write the shipped published-law dataset and the empty slots (maintainer script).

Run: ``python -m granmix.pipeline.build.laws [--out granmix/data/datasets]`` (or ``granmix pipeline run``).
"""

import pandas as pd

from granmix.data.dataset import write_dataset
from granmix.data.laws import boyer_metadata, boyer_table
from granmix.data.registry import SHIPPED

MADE_BY = "granmix pipeline run --step laws (granmix.pipeline.build.laws)"
SEED = {
    "authors": "Vescovi D., Marveggio P., di Prisco C.",
    "title": "Saturated granular flows: constitutive modelling under steady simple shear conditions",
    "journal": "Geotechnique",
}

SLOTS = [
    {
        "id": "chialvo-2012-fig7a",
        "title": "Dry DEM, tau* vs gammadot* at several nu (Chialvo et al. 2012; seed paper Figs 1a, 7a)",
        "citation": {
            "authors": "Chialvo S., Sun J., Sundaresan S.",
            "year": 2012,
            "title": "Bridging the rheology of granular flows in three regimes",
            "journal": "Phys. Rev. E 85, 021305",
            "doi": "10.1103/PhysRevE.85.021305",
        },
        "source": "seed paper Fig. 7a (symbols), log-log axes; the same points as Fig. 1a",
        "material": "chialvo-2012-dry",
        "columns": {
            "series": {"unit": "text", "description": "digitiser series label, e.g. 'nu = 0.58'"},
            "nu": {"unit": "-", "description": "concentration of the series"},
            "shear_rate_star": {"unit": "-", "description": "x axis"},
            "tau_star": {"unit": "-", "description": "y axis"},
            "tau_star_err": {"unit": "-", "description": "digitisation uncertainty (1 px)"},
        },
        "how_to_fill": "Digitise the symbols of each nu in seed paper Fig. 7a with WebPlotDigitizer (XY axes, both "
        "log; one dataset per nu named 'nu = 0.58' etc.), save the project (.json), then run: "
        "granmix data import-wpd PROJECT.json --id chialvo-2012-fig7a --x shear_rate_star "
        "--y tau_star --series-param nu --material chialvo-2012-dry --out DIR "
        "and add DIR to GRANMIX_DATA_PATH.",
    },
    {
        "id": "ness-sun-2015-fig8a",
        "title": "Lubricated DEM, tau* vs gammadot* at several nu (Ness & Sun 2015; seed paper Figs 1b, 6, 8a)",
        "citation": {
            "authors": "Ness C., Sun J.",
            "year": 2015,
            "title": "Flow regime transitions in dense non-Brownian suspensions: rheology, microstructural "
            "characterization, and constitutive modeling",
            "journal": "Phys. Rev. E 91, 012201",
            "doi": "10.1103/PhysRevE.91.012201",
        },
        "source": "seed paper Fig. 8a (symbols), log-log axes; for nu > nu_c also Fig. 6",
        "material": "ness-sun-2015",
        "columns": {
            "series": {"unit": "text", "description": "digitiser series label"},
            "nu": {"unit": "-", "description": "concentration of the series"},
            "shear_rate_star": {"unit": "-", "description": "x axis"},
            "tau_star": {"unit": "-", "description": "y axis"},
            "tau_star_err": {"unit": "-", "description": "digitisation uncertainty (1 px)"},
        },
        "how_to_fill": "Digitise seed paper Fig. 8a (log-log, one dataset per nu), then: granmix data import-wpd "
        "PROJECT.json --id ness-sun-2015-fig8a --x shear_rate_star --y tau_star --series-param nu "
        "--material ness-sun-2015 --out DIR",
    },
    {
        "id": "fall-2010-fig4",
        "title": "Relative viscosity vs Stokes number, experiments of Fall et al. 2010 (seed paper Fig. 4)",
        "citation": {
            "authors": "Fall A., Lemaitre A., Bertrand F., Bonn D., Ovarlez G.",
            "year": 2010,
            "title": "Shear thickening and migration in granular suspensions",
            "journal": "Phys. Rev. Lett. 105, 268303",
            "doi": "10.1103/PhysRevLett.105.268303",
        },
        "source": "seed paper Fig. 4, experimental symbols, log-log axes",
        "material": "fall-2010",
        "columns": {
            "series": {"unit": "text", "description": "digitiser series label"},
            "nu": {"unit": "-", "description": "concentration of the series"},
            "stokes_number": {"unit": "-", "description": "x axis, St = rho_p gammadot d^2 / eta0"},
            "relative_viscosity": {"unit": "-", "description": "y axis, (tau / gammadot) / eta0"},
            "relative_viscosity_err": {"unit": "-", "description": "digitisation uncertainty (1 px)"},
        },
        "how_to_fill": "Digitise the experimental symbols of seed paper Fig. 4, then: granmix data import-wpd "
        "PROJECT.json --id fall-2010-fig4 --x stokes_number --y relative_viscosity --series-param nu "
        "--material fall-2010 --out DIR",
    },
]


def main(argv: list[str] | None = None) -> int:
    """Build the published-law datasets (``python -m granmix.pipeline.build.laws``)."""
    import argparse
    from pathlib import Path

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(SHIPPED))
    out = Path(ap.parse_args(argv).out)
    meta = boyer_metadata()
    meta.setdefault("provenance", {})["made_by"] = MADE_BY
    write_dataset(out / "boyer-2011-law", meta, boyer_table())
    for slot in SLOTS:
        y = [c for c in slot["columns"] if c.endswith("_err")][0]
        meta = dict(
            slot,
            kind="digitised",
            empty=True,
            dimensionless={
                "tau_star": "tau d / k_n",
                "shear_rate_star": "gammadot d sqrt(rho_p d / k_n)",
                "stokes_number": "rho_p gammadot d^2 / eta0",
                "relative_viscosity": "(tau / gammadot) / eta0",
            },
            uncertainty={
                y[:-4]: {"column": y, "kind": "1-sigma", "source": "digitisation: 1 pixel through the axis calibration"}
            },
            licence="points digitised from a published figure: for research use with citation; not redistributed",
            provenance={
                "digitiser": "WebPlotDigitizer project file, kept in source/ when imported",
                "made_by": MADE_BY,
            },
        )
        write_dataset(out / slot["id"], meta, pd.DataFrame({c: [] for c in slot["columns"]}))
    return 0


if __name__ == "__main__":
    main()
