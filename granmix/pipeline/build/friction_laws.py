"""Fit and ship the friction laws of the friction series from a calibration of the ``friction`` config.

``granmix calibrate friction --out friction-results`` (or ``granmix run --config friction``), then
``python -m granmix.pipeline.build.friction_laws friction-results``: writes
``granmix/data/friction_laws.json`` (the series, the three laws with their covariances, and
where they came from), which ``granmix.presets.for_friction`` reads.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from granmix._atomic import write_text_atomic
from granmix.data.friction_laws import LAWS_FILE
from granmix.fitting.friction import laws_document
from granmix.fitting.results import load_results


def main(argv: list[str] | None = None) -> int:
    """Write the friction laws from a calibration (``python -m granmix.pipeline.build.friction_laws``)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", help="results folder of a calibration of the friction config")
    ap.add_argument("--out", default=str(LAWS_FILE))
    args = ap.parse_args(argv)
    res = load_results(args.results)
    doc = laws_document(res)
    doc["source"] = (
        f"calibration '{res.summary.get('name')}' (granmix {res.summary['versions']['granmix']}), "
        "granmix/fitting/configs/friction.yaml; granmix.pipeline.build.friction_laws"
    )
    laws = doc["laws"]
    for s in doc["nu_c_sensitivity"]:
        line = "; ".join(
            f"nu_c = {x['nu_c']:.4f}: a0 = {x['value']:.4g} +- {x['stderr'] or float('nan'):.2g}" for x in s["fits"]
        )
        print(f"mu = {s['mu']:g}: {line}")
    out = Path(args.out)
    write_text_atomic(out, json.dumps(doc, indent=1) + "\n")
    for q in ("nu_J", "a0", "tan_phi_ss"):
        fit = laws.get(q)
        if fit is None:
            print(f"{q}: {laws.get(q + '_note')}")
        else:
            print(
                f"{q}(mu) = {fit['y_inf']:.4g} + ({fit['y_0']:.4g} - {fit['y_inf']:.4g}) exp(-mu / {fit['mu_s']:.3g}); "
                f"chi2 = {fit['chi2']:.2f} on {fit['dof']} dof, {fit['n_frictions']} frictions"
            )
    print(f"{out}: written")
    return 0


if __name__ == "__main__":
    main()
