"""The paired ``C_eta``: direct fits per liquid, and the calibration's marginal under each scale prior.

``granmix.reports.readings.priors [--docs docs/dem.md]``: prints the block, or with ``--docs``
writes it between the ``paired-c-eta`` markers of that file. The direct fits are read from the
shipped paired datasets (``provenance.direct_C_eta``); the marginals are computed exactly, on a
grid (:func:`granmix.fitting.sensitivity.exact_marginal`), for the default config with its own
prior of the liquid's discrepancy scale and with others.
"""

from __future__ import annotations

import math

import granmix.data as gd
from granmix.fitting.config import load_config, problem_from_config
from granmix.fitting.problem import ParameterSpec
from granmix.fitting.sensitivity import exact_marginal

#: the scale priors tried: (label, spec keywords); ``None``: the config's own
SCALE_PRIORS = [
    ("the config's: half-normal, sd 1, on [0, 3]", None),
    ("half-normal, sd 0.3, on [0, 3]", dict(min=0.0, max=3.0, prior="normal", prior_mean=0.0, prior_sd=0.3)),
    ("uniform on [0, 3]", dict(min=0.0, max=3.0, prior="uniform")),
    ("log-uniform on [1e-3, 3]", dict(min=1e-3, max=3.0, prior="log-uniform")),
    ("log-uniform on [1e-5, 3]", dict(min=1e-5, max=3.0, prior="log-uniform")),
]


def direct_text() -> str:
    """One line per liquid: the weighted direct fit of the steady pairs above ``nu_c``."""
    lines = []
    fits = {}
    for rec in gd.list_datasets():
        if not rec["id"].startswith("granmix-dem-paired-ns2015-"):
            continue
        d = gd.load(rec["id"]).metadata["provenance"].get("direct_C_eta") or {}
        if d.get("C_eta") is None:
            continue
        fits[d["eta0_star"]] = d
        lines.append(
            f"- `{rec['id']}`: `C_eta = {d['C_eta']:.0f} +- {d['C_eta_sem']:.0f}` from {d['n']} steady pairs above "
            f"`nu_c = {d['nu_c']:g}` (`nu` = {', '.join(f'{v:g}' for v in d['nu'])}), reduced chi-square "
            f"{d['reduced_chi2']:.1f}."
        )
    if len(fits) == 2:
        (e1, f1), (e2, f2) = sorted(fits.items())
        ratio = (f2["C_eta"] * e2) / (f1["C_eta"] * e1)
        lines.append(
            f"- Multiplying `eta0*` by {e2 / e1:g} multiplies the liquid's stress by {ratio:.2f}, not by "
            f"{e2 / e1:g} as eq (36) would."
        )
    return "\n".join(lines)


def marginal_text() -> str:
    """The calibration's paired ``C_eta``: exact median and 95 % HDI under each prior of its scale."""
    problem = problem_from_config(load_config("default")).check(sampling=True).prepare()
    pairs = [
        (g, t.discrepancy)
        for t in problem.terms
        if t.quantity == "paired_difference"
        for g in t.parameter_map.values()
        if problem.parameters[g].vary
    ]
    head = "| prior of the liquid's discrepancy scale | " + " | ".join(
        f"`{c}` median [95 % HDI] | HDI width / the config's" for c, _ in pairs
    )
    rows = [head + " |", "|---|" + "---|---|" * len(pairs)]
    base_width = {}
    for label, kw in SCALE_PRIORS:
        cells = []
        for c, s in pairs:
            spec = None if kw is None else ParameterSpec(s, 0.1, **kw)
            m = exact_marginal(problem, c, s, scale_spec=spec)
            width = m["hdi95_high"] / m["hdi95_low"]  # in ln C_eta: the log-uniform prior's space
            base_width.setdefault(c, width)
            cells.append(
                f"{m['median']:.0f} [{m['hdi95_low']:.0f}, {m['hdi95_high']:.0f}] | "
                f"{math.log(width) / math.log(base_width[c]):.2f}"
            )
        rows.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def block() -> str:
    """The whole ``paired-c-eta`` block."""
    return (
        "Direct weighted fits of `delta_tau* = C_eta eta0* gammadot*` (eq (36)) per liquid:\n\n"
        + direct_text()
        + "\n\nThe calibration's `C_eta` of each liquid (the default config: one paired term and one "
        "discrepancy scale per liquid), its exact marginal posterior on a grid, under the config's prior of "
        "the scale and under others (widths compared in `ln C_eta`):\n\n" + marginal_text()
    )


#: the blocks of ``docs/dem.md`` this module writes: marker name -> the function making its Markdown
DOCS_BLOCKS = {"paired-c-eta": block}
