"""Print the friction series and laws of ``granmix/data/friction_laws.json`` as Markdown (for docs/dem.md).

``python scripts/friction_tables.py [--docs docs/dem.md]``: with ``--docs``, the block between the
``friction-results`` markers of that file is replaced (atomically) instead of printed.
"""

from __future__ import annotations

import math

from granmix.data.friction_laws import load_friction_laws


def _f(v, fmt):
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)


def main() -> int:
    import contextlib
    import io
    import sys
    from pathlib import Path

    def text() -> str:
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            tables()
        return buf.getvalue()

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from doc_blocks import write_or_print

    return write_or_print({"friction-results": text})


def tables():
    laws = load_friction_laws()
    print(
        "| mu | nu_J (interval) | fitted at gammadot*, points | eq (1) | a0, posterior median [95 % HDI] | "
        "tan_phi_ss | appendix formula |"
    )
    print("|---|---|---|---|---|---|---|")
    for r in laws["series"]:
        print(
            f"| {r['mu']:g} | {_f(r['nu_J'], '.4f')} [{_f(r['nu_J_low'], '.4f')}, {_f(r['nu_J_high'], '.4f')}] | "
            f"{_f(r.get('nu_J_rate'), 'g')}, {r['n_points_above']} | "
            f"{r['nu_c_eq1']:.4f} | {_f(r['a0'], '.4f')} [{_f(r['a0_low'], '.4f')}, {_f(r['a0_high'], '.4f')}] | "
            f"{_f(r['tan_phi_ss'], '.4f')} +- {_f(r['tan_phi_ss_sem'], '.4f')} | "
            f"{_f(r['tan_phi_ss_appendix'], '.4f')} |"
        )
    print()
    for q, fit in laws["laws"].items():
        if not isinstance(fit, dict):
            continue
        sd = [math.sqrt(fit["covariance"][i][i]) for i in range(3)]
        print(
            f"- `{q}(mu) = {fit['y_inf']:.4g} (+-{sd[0]:.2g}) + ({fit['y_0']:.4g} (+-{sd[1]:.2g}) - y_inf) "
            f"exp(-mu / {fit['mu_s']:.3g} (+-{sd[2]:.2g}))`: chi2 = {fit['chi2']:.2f} on {fit['dof']} dof, "
            f"{fit['n_frictions']} frictions"
            + ("; mu_s at its bound (no saturation seen)" if fit.get("mu_s_at_bound") else "")
        )
    print()
    for s in laws.get("nu_c_sensitivity", []):
        print(
            f"- mu = {s['mu']:g}: "
            + "; ".join(f"nu_c = {x['nu_c']:.4f}: a0 = {x['value']:.4g} +- {x['stderr']:.2g}" for x in s["fits"])
        )


if __name__ == "__main__":
    main()
