"""How much a calibrated value owes to a fixed choice: ``a0`` against ``nu_c``, and a model comparison.

The paper fixes ``nu_c`` from eq (1) (or Table 1) and calibrates ``a0`` with it; ``a0`` then
moves with ``nu_c``, because ``F_0 = a0 (nu - nu_c)^(2/3)`` (eq (19)) trades one for the other
close to jamming. :func:`nu_c_sensitivity` refits a calibration with ``nu_c`` held at each of
several values; :func:`loo_comparison` compares two calibrations of the same points (for
example ``nu_c`` fixed against ``nu_c`` free) by PSIS-LOO with ArviZ.
"""

from __future__ import annotations

import copy
from typing import Iterable

import numpy as np
import pandas as pd

from granmix._errors import GranmixError

from .config import problem_from_config
from .least_squares import fit_least_squares

__all__ = ["nu_c_sensitivity", "loo_comparison"]


def nu_c_sensitivity(
    config: dict, dataset_id: str, nu_c_values: Iterable[float], parameter: str | None = None
) -> pd.DataFrame:
    """Least-squares refits of ``config`` with ``nu_c`` of ``dataset_id`` held at each value.

    Returns one row per value: ``nu_c``, the fitted ``parameter`` (default: the dataset's ``a0``
    parameter) with its standard error, ``ln L`` at the optimum and ``ln L`` less the best row's.
    The points used are those of the config (its ``nu_above_nu_c`` filter uses each row's own
    ``nu_c``; use ``nu_above_nu_c: null`` and a ``shear_rate_star`` window to keep the points fixed).
    """
    rows = []
    for v in nu_c_values:
        cfg = copy.deepcopy(config)
        cfg.pop("_path", None)
        entry = next((d for d in cfg["datasets"] if d["id"] == dataset_id), None)
        if entry is None:
            raise GranmixError(f"dataset {dataset_id!r} is not in the config")
        entry.setdefault("parameters", {})["nu_c"] = "nu_c_held"
        cfg["parameters"]["nu_c_held"] = {"value": float(v), "vary": False, "min": 0.4, "max": 0.64}
        prob = problem_from_config(cfg)
        name = parameter or entry["parameters"].get("a0")
        lsq = fit_least_squares(prob)
        rows.append(
            {
                "nu_c": float(v),
                "parameter": name,
                "value": lsq.best[name],
                "stderr": lsq.stderr.get(name),
                "log_likelihood": lsq.log_likelihood,
                "n_points": lsq.n_points,
            }
        )
    out = pd.DataFrame(rows)
    out["delta_log_likelihood"] = out["log_likelihood"] - out["log_likelihood"].max()
    return out


def loo_comparison(inference_data: dict, var_name: str) -> pd.DataFrame:
    """PSIS-LOO comparison (``az.compare``) of calibrations given as ``{label: InferenceData}``.

    ``var_name`` is the dataset whose pointwise log-likelihood is compared: the same points must
    be in every calibration. The table has ArviZ's columns (``elpd_loo``, ``elpd_diff``, ``dse``,
    ``warning``, ...); a high Pareto k (``warning``) says the estimate is unreliable.
    """
    try:
        import arviz as az
    except ImportError:
        raise ImportError("the comparison needs ArviZ: pip install 'granmix[arviz]'") from None
    sizes = {k: int(np.prod(v.log_likelihood[var_name].shape[2:])) for k, v in inference_data.items()}
    if len(set(sizes.values())) != 1:
        raise GranmixError(f"the calibrations hold different numbers of points of {var_name!r}: {sizes}")
    return az.compare(inference_data, var_name=var_name)
