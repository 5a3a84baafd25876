"""``a0``, ``nu_J`` and ``tan_phi_ss`` against friction, and smooth laws through them.

:func:`friction_series` reads a calibration of one ``a0`` per friction (the shipped
``friction.yaml``): for every dry DEM dataset of the calibration whose ``a0`` is a parameter of
its own, the ``a0`` posterior (median, 95 % HDI), and the jamming point ``nu_J`` and
quasi-static stress ratio ``tan_phi_ss`` measured on the same data
(:func:`granmix.analysis.friction.friction_point`), beside eq (1) and the appendix formula.

:func:`friction_laws` fits the form of eq (1), ``y(mu) = y_inf + (y_0 - y_inf) exp(-mu / mu_s)``,
to each of the three (weighted least squares, :func:`fit_saturating_law`).
Why this form: eq (1) uses it for ``nu_c``; the quasi-static friction of frictional spheres rises
from its frictionless value and saturates at large ``mu``, and so, with the jamming point, does
the scale of the quasi-static pressure. It has three constants: with fewer than four frictions
the fit is exact (``dof = 0``) and its band says nothing about misfit, which the law records.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from granmix._errors import GranmixError
from granmix.analysis.friction import friction_point, in_friction_series
from granmix.data import load
from granmix.data.friction_laws import law_band, saturating_law
from granmix.model import nu_c_from_friction
from granmix.model.friction import appendix_tan_phi_ss

if TYPE_CHECKING:
    from .results import CalibrationResults

__all__ = ["fit_saturating_law", "friction_series", "friction_laws", "laws_document", "LAW_FORM"]

LAW_FORM = "y(mu) = y_inf + (y_0 - y_inf) exp(-mu / mu_s)  (the form of eq (1))"
#: a 95 % interval is +-1.96 sd for a normal posterior: how an HDI becomes a weight
_Z95 = 1.959964


def _measured(ds) -> dict | None:
    block = ds.metadata.get("friction_series") or {}
    if block.get("measured"):
        return block["measured"]
    try:
        return friction_point(ds)
    except ValueError:
        return None


def friction_series(res: CalibrationResults) -> pd.DataFrame:
    """One row per friction of a calibration ``res`` (:class:`CalibrationResults`).

    Columns: ``mu``, ``dataset``, ``a0_parameter``, ``a0`` (posterior median, else the least-squares
    value), ``a0_low``/``a0_high`` (95 % HDI, else +-1.96 standard errors), ``a0_verdict``,
    ``nu_J``/``nu_J_low``/``nu_J_high``, ``nu_c_eq1``, ``tan_phi_ss``/``tan_phi_ss_sem``,
    ``tan_phi_ss_appendix`` (with ``nu_c`` from eq (1), ``e_n`` of the data), ``n_points_above``.
    Only the dry DEM of the series' packing enters (:func:`granmix.analysis.friction.in_friction_series`).
    """
    ident = res.identifiability.set_index("parameter") if res.identifiability is not None else None
    rows = []
    for entry in res.config.get("datasets") or []:
        name = (entry.get("parameters") or {}).get("a0")
        if name is None or entry.get("quantity", "tau_star") != "tau_star":
            continue
        ds = load(entry["id"])
        m = ds.material
        if m is None or not in_friction_series(ds):
            continue
        meas = _measured(ds)
        if ident is not None and name in ident.index:
            r = ident.loc[name]
            a0, lo, hi, verdict = r["median"], r["hdi95_low"], r["hdi95_high"], r["verdict"]
        else:
            a0 = res.best[name]
            se = res.summary["least_squares"].get("stderr", {}).get(name) or float("nan")
            lo, hi, verdict = a0 - _Z95 * se, a0 + _Z95 * se, "least squares only"
        eq1 = nu_c_from_friction(m.mu)
        rows.append(
            {
                "mu": m.mu,
                "e_n": m.e_n,
                "dataset": ds.id,
                "a0_parameter": name,
                "a0": float(a0),
                "a0_low": float(lo),
                "a0_high": float(hi),
                "a0_verdict": verdict,
                "nu_c_used": m.nu_c,
                "nu_J": meas["nu_J"] if meas else np.nan,
                "nu_J_low": meas["nu_J_low"] if meas else np.nan,
                "nu_J_high": meas["nu_J_high"] if meas else np.nan,
                "nu_c_eq1": eq1,
                "tan_phi_ss": meas["tan_phi_ss"] if meas else np.nan,
                "tan_phi_ss_sem": meas["tan_phi_ss_sem"] if meas else np.nan,
                # eq (1) gives 0.640 at mu = 0, where Table 2's correlation length diverges: no value there
                "tan_phi_ss_appendix": appendix_tan_phi_ss(m.with_params(nu_c=eq1)) if eq1 < 0.64 else np.nan,
                "n_points_above": meas["n_points"] if meas else 0,
                "nu_J_rate": meas["shear_rate_star"] if meas else np.nan,  #: the rate of the jamming fit
            }
        )
    if rows:  # the series' frictions with no model material (mu = 0): measured, not calibrated
        from granmix.data import list_datasets

        seen = {r["dataset"] for r in rows}
        for rec in list_datasets():
            if rec["id"] in seen or not rec["id"].startswith("granmix-dem-dry-mu"):
                continue
            ds = load(rec["id"])
            meas = (ds.metadata.get("friction_series") or {}).get("measured")
            if ds.material is not None or not meas or not in_friction_series(ds):
                continue
            rows.append(
                {
                    "mu": meas["mu"],
                    "e_n": meas["e_n"],
                    "dataset": ds.id,
                    "a0_parameter": None,
                    "a0": np.nan,
                    "a0_low": np.nan,
                    "a0_high": np.nan,
                    "a0_verdict": "not calibrated: " + ds.metadata.get("material_note", "no model material"),
                    "nu_c_used": np.nan,
                    "nu_J": meas["nu_J"],
                    "nu_J_low": meas["nu_J_low"],
                    "nu_J_high": meas["nu_J_high"],
                    "nu_c_eq1": nu_c_from_friction(meas["mu"]),
                    "tan_phi_ss": meas["tan_phi_ss"],
                    "tan_phi_ss_sem": meas["tan_phi_ss_sem"],
                    "tan_phi_ss_appendix": np.nan,  # eq (1) gives 0.640 there: the formula's L diverges
                    "n_points_above": meas["n_points"],
                    "nu_J_rate": meas["shear_rate_star"],
                }
            )
    return pd.DataFrame(rows).sort_values("mu").reset_index(drop=True) if rows else pd.DataFrame()


def friction_laws(series: pd.DataFrame) -> dict:
    """The three laws fitted to :func:`friction_series` rows; ``{quantity: fit}`` plus ``form`` and ``frictions``.

    Weights: ``a0`` by its HDI (half-width / 1.96), ``nu_J`` by its interval (half-width), ``tan_phi_ss``
    by its standard error. A quantity with fewer than three frictions has ``None`` and says why.
    """
    out = {"form": LAW_FORM, "frictions": series["mu"].tolist() if len(series) else []}
    specs = {
        "a0": ("a0", (series.get("a0_high") - series.get("a0_low")) / (2 * _Z95) if len(series) else None),
        "nu_J": ("nu_J", (series.get("nu_J_high") - series.get("nu_J_low")) / 2 if len(series) else None),
        "tan_phi_ss": ("tan_phi_ss", series.get("tan_phi_ss_sem") if len(series) else None),
    }
    for q, (col, err) in specs.items():
        if not len(series):
            out[q] = None
            continue
        ok = np.isfinite(series[col]) & np.isfinite(err) & (err > 0)
        if ok.sum() < 3:
            out[q] = None
            n = int(ok.sum())
            out[f"{q}_note"] = f"{n} friction{'' if n == 1 else 's'} with a measured {q}: a three-constant law needs 3"
            continue
        fit = fit_saturating_law(series.loc[ok, "mu"], series.loc[ok, col], err[ok])
        fit["mu_range"] = [float(series.loc[ok, "mu"].min()), float(series.loc[ok, "mu"].max())]
        fit["n_frictions"] = int(ok.sum())
        fit["weights"] = {"a0": "95 % HDI / 3.92", "nu_J": "interval half-width", "tan_phi_ss": "standard error"}[q]
        # frictions the law misses by more than 3 sigma (point error and band combined): said, not hidden
        v, sd = law_band(fit, series.loc[ok, "mu"].to_numpy(float))
        z = np.abs(v - series.loc[ok, col].to_numpy(float)) / np.hypot(err[ok].to_numpy(float), sd)
        fit["misses_3_sigma"] = [
            {"mu": float(m), "z": round(float(zz), 2)} for m, zz in zip(series.loc[ok, "mu"], z) if zz > 3
        ]
        out[q] = fit
    return out


def laws_document(res: CalibrationResults, *, sensitivity: bool = True) -> dict:
    """The friction laws of a calibration as the document ``for_friction`` reads (``friction_laws.json``).

    ``series``: :func:`friction_series`; ``laws``: :func:`friction_laws`; with ``sensitivity``,
    ``nu_c_sensitivity``: each friction's least-squares ``a0`` with ``nu_c`` at the measured
    ``nu_J`` and at eq (1) (the points above ``nu_c`` follow each value).
    """
    import json

    series = friction_series(res)
    laws = friction_laws(series)
    sens = []
    if sensitivity:
        from .sensitivity import nu_c_sensitivity

        for _, r in series.iterrows():
            if not isinstance(r["a0_parameter"], str):
                continue
            values = [r["nu_c_used"]] + ([r["nu_c_eq1"]] if r["nu_c_eq1"] < 0.64 else [])
            sens.append(
                {
                    "mu": r["mu"],
                    "dataset": r["dataset"],
                    "fits": nu_c_sensitivity(res.config, r["dataset"], values).to_dict("records"),
                }
            )
    return {
        "e_n": float(series["e_n"].iloc[0]) if "e_n" in series else 0.7,
        "source": f"calibration '{res.summary.get('name')}' (granmix {res.summary['versions']['granmix']}) of "
        f"{res.path}",
        "form": laws.pop("form"),
        "frictions": laws.pop("frictions"),
        "laws": laws,
        "series": json.loads(series.to_json(orient="records")),
        "nu_c_sensitivity": sens,
    }


def fit_saturating_law(
    mu: ArrayLike, y: ArrayLike, y_err: ArrayLike, p0: tuple[float, float, float] | None = None
) -> dict:
    """Weighted least-squares fit of :func:`saturating_law`; ``{y_inf, y_0, mu_s, covariance, chi2, dof}``."""
    from scipy.optimize import curve_fit

    mu, y, e = (np.asarray(v, dtype=float) for v in (mu, y, y_err))
    if mu.size < 3:
        raise GranmixError(f"a three-constant law needs at least 3 frictions, got {mu.size}")
    p0 = p0 or (float(y[np.argmax(mu)]), float(y[np.argmin(mu)]), 0.2)
    popt, pcov = curve_fit(
        saturating_law,
        mu,
        y,
        p0=p0,
        sigma=e,
        absolute_sigma=True,
        bounds=([-np.inf, -np.inf, 1e-3], [np.inf, np.inf, 10.0]),
    )
    chi2 = float(np.sum(((y - saturating_law(mu, *popt)) / e) ** 2))
    dof = int(mu.size - 3)
    # a scatter beyond the error bars widens the band: the covariance times chi2/dof where that exceeds 1
    scale = max(1.0, chi2 / dof) if dof > 0 else 1.0
    return {
        "y_inf": float(popt[0]),
        "y_0": float(popt[1]),
        "mu_s": float(popt[2]),
        "covariance": (pcov * scale).tolist(),
        "covariance_scale": scale,
        "chi2": chi2,
        "dof": dof,
        # the decay length at a bound: the data show no saturation (mu_s -> 10: a straight line)
        "mu_s_at_bound": bool(popt[2] > 0.99 * 10.0 or popt[2] < 1.01e-3),
    }
