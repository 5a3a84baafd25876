"""Fit and ship the friction laws of issue 14 from a calibration of the ``friction`` config.

``granmix calibrate friction --out friction-results`` (or ``granmix run --config friction``), then
``python scripts/build_friction_laws.py friction-results``: writes
``granmix/data/friction_laws.json`` (the series, the three laws with their covariances, and
where they came from), which ``granmix.presets.for_friction`` reads.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from granmix.data.friction_laws import LAWS_FILE
from granmix.fitting.friction import friction_laws, friction_series
from granmix.fitting.results import load_results


def eq1_sensitivity(res, series) -> list:
    """Least-squares ``a0`` of each friction with ``nu_c`` at the measured ``nu_J`` and at eq (1).

    The points above ``nu_c`` are those of each value (``nu_above_nu_c`` follows ``nu_c``), so a
    shift of ``nu_c`` can move points in or out; the counts are given.
    """
    from granmix.fitting.sensitivity import nu_c_sensitivity

    out = []
    for _, r in series.iterrows():
        if not isinstance(r["a0_parameter"], str):
            continue
        values = [r["nu_c_used"]] + ([r["nu_c_eq1"]] if r["nu_c_eq1"] < 0.64 else [])
        t = nu_c_sensitivity(res.config, r["dataset"], values)
        rows = t.to_dict("records")
        out.append({"mu": r["mu"], "dataset": r["dataset"], "fits": rows})
        line = "; ".join(
            f"nu_c = {x['nu_c']:.4f}: a0 = {x['value']:.4g} +- {x['stderr'] or float('nan'):.2g} "
            f"({x['n_points']} points in the fit)"
            for x in rows
        )
        print(f"mu = {r['mu']:g}: {line}")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", help="results folder of a calibration of the friction config")
    ap.add_argument("--out", default=str(LAWS_FILE))
    args = ap.parse_args(argv)
    res = load_results(args.results)
    series = friction_series(res)
    laws = friction_laws(series)
    sensitivity = eq1_sensitivity(res, series)
    doc = {
        "e_n": float(series["e_n"].iloc[0]) if "e_n" in series else 0.7,
        "source": f"calibration '{res.summary.get('name')}' (granmix {res.summary['versions']['granmix']}), "
        "granmix/fitting/configs/friction.yaml; scripts/build_friction_laws.py",
        "form": laws.pop("form"),
        "frictions": laws.pop("frictions"),
        "laws": laws,
        "series": json.loads(series.to_json(orient="records")),
        "nu_c_sensitivity": sensitivity,
    }
    out = Path(args.out)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(json.dumps(doc, indent=1) + "\n")
    os.replace(tmp, out)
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


if __name__ == "__main__":
    main()
