"""A material for any friction, from granmix's friction laws: ``for_friction(mu)``.

The laws are fitted by ``granmix.pipeline.build.friction_laws`` to a calibration of the shipped
``friction`` config (granmix's own dry DEM at ``e_n = 0.7``, one ``a0`` per friction) and
shipped in ``friction_laws.json`` beside this module, with the frictions, values and errors
they were fitted to. Each has the form of eq (1), ``y_inf + (y_0 - y_inf) exp(-mu / mu_s)``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from numpy.typing import ArrayLike

if TYPE_CHECKING:  # annotations only
    from granmix.model.presets import Preset

import json
import math
import numbers
from pathlib import Path

import numpy as np

from granmix import products
from granmix._errors import GranmixError

__all__ = [
    "LAWS_FILE",
    "load_friction_laws",
    "friction_law_values",
    "for_friction",
    "saturating_law",
    "law_band",
]

LAWS_FILE = products.FRICTION_LAWS.path(Path(__file__).parent)
_QUANTITIES = {"nu_c": "nu_J", "tan_phi_ss": "tan_phi_ss", "a0": "a0"}


def load_friction_laws(path: str | Path = None) -> dict:
    """The shipped laws (or those in ``path``)."""
    path = Path(path) if path else LAWS_FILE
    try:
        laws = json.loads(path.read_text())
    except FileNotFoundError:
        raise GranmixError(f"{path}: no friction laws shipped (run granmix.pipeline.build.friction_laws)") from None
    except json.JSONDecodeError as exc:
        raise GranmixError(f"{path}:{exc.lineno}: not valid JSON ({exc.msg})") from None
    if not isinstance(laws, dict) or not isinstance(laws.get("laws"), dict):
        raise GranmixError(f"{path}: a friction-laws file is a JSON object with a 'laws' object")
    return laws


def _value(fit: dict, mu: float) -> tuple[float, float]:
    v, sd = law_band(fit, np.array([mu]))
    return float(v[0]), float(sd[0])


def friction_law_values(mu: float, laws: dict | None = None) -> dict:
    """``{parameter: (value, sd)}`` of ``nu_c``, ``tan_phi_ss`` and ``a0`` at friction ``mu``.

    ``sd`` is the 1-sigma band of the law (linear propagation of its fitted covariance). Raises
    ``ValueError`` outside the frictions the laws were fitted over (no extrapolation), or when a
    law is not fitted (too few frictions measured).
    """
    laws = laws or load_friction_laws()
    if isinstance(mu, (bool, np.bool_)) or not isinstance(mu, numbers.Real) or not math.isfinite(mu):
        raise GranmixError(f"mu = {mu!r} is not a finite number")
    mu = float(mu)  # numpy scalars (np.float32(0.4)) are numbers too
    out = {}
    for param, q in _QUANTITIES.items():
        fit = laws["laws"].get(q)
        if fit is None:
            raise GranmixError(f"the {q} law is not fitted: {laws['laws'].get(q + '_note', 'too few frictions')}")
        lo, hi = fit["mu_range"]
        if not lo - 1e-12 <= mu <= hi + 1e-12:
            raise GranmixError(f"mu = {mu:g} is outside the frictions the {q} law was fitted over, [{lo:g}, {hi:g}]")
        out[param] = _value(fit, float(mu))
    return out


def for_friction(mu: float, e_n: float = 0.7, *, laws: dict | None = None) -> Preset:
    """A dry, dimensionless :class:`~granmix.model.presets.Preset` with ``nu_c``, ``tan_phi_ss``, ``a0`` from the laws.

    Parameters
    ----------
    mu : float
        Inter-particle friction, within the range the laws were fitted over (0 to 1).
    e_n : float
        Normal restitution; the laws were measured at ``e_n = 0.7`` only, and another value is
        refused rather than guessed.
    laws : dict, optional
        Laws to use instead of the shipped ones (:func:`load_friction_laws`).

    Returns
    -------
    Preset
        ``.material`` is the :class:`~granmix.model.material.Material`; ``.derived`` says, for
        each of the three, "derived from granmix DEM, law ..." with the 1-sigma band;
        ``.provenance(name)`` gives ``"derived"`` for them.
    """
    from granmix.model.material import Material
    from granmix.model.presets import Preset

    laws = laws or load_friction_laws()
    e_law = laws.get("e_n", 0.7)
    if isinstance(e_n, (bool, np.bool_)) or not isinstance(e_n, numbers.Real) or not abs(float(e_n) - e_law) < 1e-12:
        raise GranmixError(f"e_n = {e_n!r}: the friction laws were measured at e_n = {e_law:g} only")
    vals = friction_law_values(mu, laws)
    src = laws.get("source", "granmix.pipeline.build.friction_laws")
    derived = {}
    for param, q in _QUANTITIES.items():
        fit = laws["laws"][q]
        v, sd = vals[param]
        derived[param] = (
            f"derived from granmix DEM, law {q}(mu) = {fit['y_inf']:.4g} + ({fit['y_0']:.4g} - {fit['y_inf']:.4g}) "
            f"exp(-mu / {fit['mu_s']:.3g}) (the form of eq (1)), fitted to {fit['n_frictions']} frictions "
            f"in [{fit['mu_range'][0]:g}, {fit['mu_range'][1]:g}]; here {v:.4g} +- {sd:.2g} (1 sigma); {src}"
        )
    m = Material.dimensionless(
        e_n=float(e_n),
        mu=float(mu),
        nu_c=vals["nu_c"][0],
        tan_phi_ss=vals["tan_phi_ss"][0],
        a0=vals["a0"][0],
        eta0_star=0.0,
        C_eta=247.0,
        name=f"granmix-friction-mu{mu:g}",
    )
    return Preset(
        name=m.name,
        material=m,
        citation="granmix friction laws: granmix's own dry DEM, kind simulated; " + src,
        description=f"dry frictional spheres, mu = {mu:g}, e_n = {e_n:g}, from granmix's friction laws",
        given=("e_n", "mu"),
        derived=derived,
        assumed={"C_eta": "unused for a dry material (tau_l = 0); set to the paper's 247"},
        units="dimensionless",
    )


def saturating_law(mu: ArrayLike, y_inf: float, y_0: float, mu_s: float) -> np.ndarray:
    """``y_inf + (y_0 - y_inf) exp(-mu / mu_s)``: eq (1)'s form (``nu_c``: 0.582, 0.640, 0.2)."""
    return y_inf + (y_0 - y_inf) * np.exp(-np.asarray(mu, dtype=float) / mu_s)


def law_band(fit: dict, mu: ArrayLike) -> tuple:
    """``(y, y_sd)`` of a fitted law at ``mu``, the sd by linear propagation of its covariance."""
    mu = np.asarray(mu, dtype=float)
    p = np.array([fit["y_inf"], fit["y_0"], fit["mu_s"]])
    cov = np.asarray(fit["covariance"], dtype=float)
    ex = np.exp(-mu / p[2])
    jac = np.stack([1.0 - ex, ex, (p[1] - p[0]) * ex * mu / p[2] ** 2], axis=-1)
    return saturating_law(mu, *p), np.sqrt(np.einsum("...i,ij,...j->...", jac, cov, jac))
