"""Print the friction series and laws of ``granmix/data/friction_laws.json`` as Markdown (for docs/dem.md).

``granmix.reports.readings.friction [--docs docs/dem.md]``: with ``--docs``, the block between the
``friction-results`` markers of that file is replaced (atomically) instead of printed.
"""

from __future__ import annotations

import math

from granmix.data.friction_laws import load_friction_laws


def _f(v, fmt):
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)


def tables_text() -> str:
    """The friction series and laws as Markdown: what :func:`tables` prints."""
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        tables()
    return buf.getvalue()


#: a rate exponent above this at the loosest quasi-static point: the pressure is still rate-dependent there
RATE_DEPENDENT = 0.05


def _exponent_at_loosest(ds, nu_above: list, rate: float) -> float | None:
    """``d ln p* / d ln gammadot*`` between ``rate`` and ``10 rate`` at the loosest quasi-static ``nu``."""
    import numpy as np

    if not nu_above:
        return None
    t = ds.table[np.isclose(ds.table["nu"], min(nu_above))]
    lo = t[np.isclose(t["shear_rate_star"], rate)]["p_star"].mean()
    hi = t[np.isclose(t["shear_rate_star"], 10 * rate)]["p_star"].mean()
    return float(np.log(hi / lo) / np.log(10.0)) if lo > 0 and hi > 0 else None


def frictionless_text() -> str:
    """Why ``mu = 0`` has no ``a0``: its measured ``nu_J`` against Table 2's pole, from the shipped data.

    The control is the shear rate of the jamming fit: the paragraph gives the shipped value (the
    lowest rate with enough quasi-static points) and the same fit one rate up, so a reader sees
    how the rate moved ``nu_J`` relative to 0.64.
    """
    import dataclasses

    import granmix.data as gd
    from granmix.analysis.friction import friction_point
    from granmix.data.tables import NU_C_MAX
    from granmix.model import nu_c_from_friction

    ds = gd.load("granmix-dem-dry-mu0")
    meas = ds.metadata["friction_series"]["measured"]
    rate, lo, hi = meas["shear_rate_star"], meas["nu_J_low"], meas["nu_J_high"]
    where = (
        "above 0.64 with its whole interval"
        if lo >= NU_C_MAX
        else ("at or above 0.64 (its interval reaches below)" if meas["nu_J"] >= NU_C_MAX else "below 0.64")
    )
    calibrated = ds.material is not None
    text = (
        f"**Frictionless spheres.** Eq (1) gives `nu_c = {nu_c_from_friction(0.0):.3f}` at `mu = 0`, where the "
        "correlation length of Table 2 (its `1 / (0.64 - nu)`, with `nu_c` in place of `nu` above `nu_c`) "
        "diverges; beyond 0.64 it is negative. The model has no material with `nu_c >= 0.64`, and the appendix "
        "formula for `tan_phi_ss` goes to zero as `mu -> 0` for that reason. The measured frictionless `nu_J` is "
        f"{meas['nu_J']:.4f} [{lo:.4f}, {hi:.4f}] at `gammadot* = {rate:g}` ({meas['n_points']} quasi-static "
        f"concentrations), {where}. "
    )
    if calibrated:
        text += f"`{ds.id}` has a material (`nu_c = {ds.material.nu_c:g}`) and its `a0` is calibrated."
    else:
        text += (
            f"So `mu = 0` is shipped, measured and drawn, but its `a0` is not calibrated: `{ds.id}` has no "
            "material, and the `friction` config names it as left out, with the reason."
        )
    up = ds.table[ds.table["shear_rate_star"] > rate * (1 + 1e-9)]
    try:
        other = friction_point(dataclasses.replace(ds, table=up))
    except ValueError:
        return text
    if (meas["nu_J"] >= NU_C_MAX) == (other["nu_J"] >= NU_C_MAX):
        moved = "both on the same side of 0.64"
    else:
        moved = "across the model's pole at 0.64" if meas["nu_J"] >= NU_C_MAX else "back below the model's pole"
    text += (
        f" The same fit without the `{rate:g}` points, at `gammadot* = {other['shear_rate_star']:g}`, gives "
        f"{other['nu_J']:.4f} [{other['nu_J_low']:.4f}, {other['nu_J_high']:.4f}]: the lower rate moved `nu_J` "
        f"by {meas['nu_J'] - other['nu_J']:+.4f}, {moved}."
    )
    return text


def reading_text() -> str:
    """What the friction series shows, each number from the shipped datasets, laws and campaign.

    Each bullet names its control (the friction, at the lowest rate) and says whether a miss is
    the data's or the law's.
    """
    import json

    import numpy as np
    import pandas as pd

    import granmix.data as gd
    from granmix._repository import ROOT as root
    from granmix.analysis.friction import friction_point
    from granmix.dem.plan import campaign_status
    from granmix.dem.records import DRIFT_LIMIT, machine_time_s
    from granmix.model import presets

    laws = load_friction_laws()
    series = sorted(laws["series"], key=lambda r: r["mu"])
    st = campaign_status(root / "campaigns/friction-v6")
    hours = sum(machine_time_s(r) for r in st["done"] + st["failed"]) / 3600
    plan = json.loads((root / "campaigns/friction-v6/campaign.json").read_text())
    rates = sorted({r["nu_J_rate"] for r in series if r.get("nu_J_rate") is not None})
    dss = {r["mu"]: gd.load(r["dataset"]) for r in series}
    out = [
        f"What the series shows ({len(st['done'])} of {len(plan['points'])} planned points at protocol version "
        f"{plan['points'][0]['protocol_version']} with the autocorrelation error rule; {hours:.1f} core-hours; "
        "`nu_J` of every friction from `gammadot*` = " + ", ".join(f"{r:g}" for r in rates) + "):"
    ]
    drift = [  # "not recorded" where a run recorded no drift: counted as not drifting, never as a number
        (
            mu,
            int((pd.to_numeric(ds.table["drift_stress_fraction"], errors="coerce").fillna(0) >= DRIFT_LIMIT).sum()),
            len(ds.table),
        )
        for mu, ds in dss.items()
    ]
    n_rows = sum(n for _, _, n in drift)
    n_drift = sum(k for _, k, _ in drift)
    out.append(
        "- **Drift.** "
        + (
            f"None of the {n_rows} shipped rows carries a checkpoint drift of {100 * DRIFT_LIMIT:g} % of `p`"
            if n_drift == 0
            else f"{n_drift} of the {n_rows} shipped rows carry a checkpoint drift of {100 * DRIFT_LIMIT:g} % of `p`"
        )
        + ' ("The drift at segment boundaries" above). The version 4 campaign (`campaigns/friction`) keeps its '
        "drifting results as the record; the version 6 re-run replaced each of them."
    )
    # nu_J against eq (1)
    above = [r["mu"] for r in series if r["nu_J"] > r["nu_c_eq1"]]
    below = [r["mu"] for r in series if r["nu_J"] < r["nu_c_eq1"]]
    diffs = [abs(r["nu_J"] - r["nu_c_eq1"]) for r in series]
    fit = laws["laws"].get("nu_J")
    text = (
        f"- **`nu_J(mu)` against eq (1)** (differences {min(diffs):.4f} to {max(diffs):.4f}; above it at `mu` = "
        + (", ".join(f"{m:g}" for m in above) or "none")
        + ", below it at "
        + (", ".join(f"{m:g}" for m in below) or "none")
        + "): "
        + ", ".join(f"{r['nu_J']:.4f} against {r['nu_c_eq1']:.4f} at `mu = {r['mu']:g}`" for r in series)
        + "."
    )
    if fit:
        misses = fit.get("misses_3_sigma") or []
        text += (
            f" The eq (1)-form law through them has `chi2 = {fit['chi2']:.1f}` on {fit['dof']} dof (band widened by "
            "`chi2/dof`) and "
            + (
                "no friction off it by 3 sigma."
                if not misses
                else "misses by more than 3 sigma at " + ", ".join(f"{m['mu']:g}" for m in misses) + "."
            )
        )
    out.append(text)
    # the jamming fit: eq (19)'s quasi-static law against friction
    red, expo = [], []
    for r in reversed(series):
        ds = dss[r["mu"]]
        meas = (ds.metadata.get("friction_series") or {}).get("measured") or friction_point(ds)
        jf = meas["nu_J_fit"]
        red.append((r["mu"], jf["chi2"] / jf["dof"] if jf["dof"] else float("nan")))
        expo.append((r["mu"], _exponent_at_loosest(ds, meas.get("nu_above") or [], meas["shear_rate_star"])))
    ex = dict(expo)
    good = [m for m, c in red if c <= 2]
    slow = [m for m, c in red if c > 2 and ex.get(m) is not None and ex[m] > RATE_DEPENDENT]
    form = [m for m, c in red if c > 2 and ex.get(m) is not None and abs(ex[m]) <= RATE_DEPENDENT]
    text = (
        "- **The jamming fit tests eq (19)'s quasi-static law** (control: the friction, at the lowest rate). The "
        "reduced `chi2` of `p* = a0 (nu - nu_J)^(2/3)` over the quasi-static points is "
        + ", ".join(f"{c:.3g} at `mu = {m:g}`" for m, c in red)
        + "; the rate exponent `d ln p* / d ln gammadot*` (lowest rate to ten times it) at the loosest of those "
        "points is " + ", ".join(f"{e:.2g}" if e is not None else "-" for _, e in expo) + " (same order)."
    )
    if good:
        text += " The law fits at `mu` = " + ", ".join(f"{m:g}" for m in good) + "."
    if slow:
        text += (
            " At `mu` = " + ", ".join(f"{m:g}" for m in slow) + f" the exponent is above {RATE_DEPENDENT:g}: near "
            "jamming the pressure is still rate-dependent at the lowest rate (the classification's threshold is "
            "0.5), so it is the data that miss the law's regime, not yet the law: a quasi-static `p*` there needs "
            "lower rates than the campaign ran."
        )
    if form:
        text += (
            " At `mu` = " + ", ".join(f"{m:g}" for m in form) + f" the exponent is within {RATE_DEPENDENT:g} of "
            "zero, so the points are quasi-static and the misfit is the law's form (a single `nu_J` and the 2/3 "
            "power) or errors too small for the scatter between concentrations, not the regime."
        )
    if slow or form:
        text += " The interval on `nu_J` is widened by `chi2/dof`."
    out.append(text)
    # tan_phi_ss
    t1 = presets.get("chialvo-2012-dry")
    mid = next((r for r in series if np.isclose(r["mu"], t1.mu)), None)
    app = [r for r in series if r.get("tan_phi_ss_appendix") is not None and np.isfinite(r["tan_phi_ss_appendix"])]
    exc = [(r["mu"], 100 * (r["tan_phi_ss_appendix"] / r["tan_phi_ss"] - 1)) for r in app]
    text = (
        f"- **`tan_phi_ss` rises from {series[0]['tan_phi_ss']:.3f} (`mu = {series[0]['mu']:g}`) to "
        + ", ".join(f"{r['tan_phi_ss']:.3f} at {r['mu']:g}" for r in series[-2:])
        + "**."
    )
    if mid is not None:
        z = (mid["tan_phi_ss"] - t1.tan_phi_ss) / mid["tan_phi_ss_sem"]
        text += (
            f" Table 1's {t1.tan_phi_ss:g} at `mu = {t1.mu:g}` against {mid['tan_phi_ss']:.4f} +- "
            f"{mid['tan_phi_ss_sem']:.4f} (`z` = {z:.1f})."
        )
    if exc:
        text += (
            f" The appendix formula (with `nu_c` from eq (1)) lies {min(e for _, e in exc):.0f} to "
            f"{max(e for _, e in exc):.0f} % above the measured values ("
            + ", ".join(
                f"{r['tan_phi_ss_appendix']:.3f} against {r['tan_phi_ss']:.3f} at `mu = {r['mu']:g}`" for r in app
            )
            + ") and goes to 0 as `mu -> 0`."
        )
    out.append(text)
    # a0
    cal = [r for r in series if r.get("a0") is not None and np.isfinite(r["a0"])]
    fit = laws["laws"].get("a0")
    if cal:
        text = (
            "- **`a0` against friction** (posterior medians): "
            + ", ".join(f"{r['a0']:.3f} at `mu = {r['mu']:g}`" for r in cal)
            + "."
        )
        if fit:
            text += f" The eq (1)-form law has `chi2 = {fit['chi2']:.1f}` on {fit['dof']} dof (band widened)."
        sens = {s["mu"]: s for s in laws.get("nu_c_sensitivity", [])}
        top = sens.get(cal[-1]["mu"])
        if top and len(top["fits"]) > 1:
            own, eq1 = top["fits"][0], top["fits"][1]
            text += (
                f" `a0` depends steeply on `nu_c`: at `mu = {cal[-1]['mu']:g}`, `nu_c` = {eq1['nu_c']:.4f} (eq (1)) "
                f"instead of the measured {own['nu_c']:.4f} gives {eq1['value']:.3f} instead of {own['value']:.3f}. "
                "A law for `a0` is only as good as the jamming points it is paired with."
            )
        out.append(text)
    return "\n".join(out)


def tables() -> None:
    """Print the friction series and laws as Markdown tables."""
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


#: the blocks of ``docs/dem.md`` this module writes: marker name -> the function making its Markdown
DOCS_BLOCKS = {
    "friction-results": tables_text,
    "friction-reading": reading_text,
    "friction-frictionless": frictionless_text,
}
