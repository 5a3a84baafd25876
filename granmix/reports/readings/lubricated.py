"""The lubricated campaign near its jamming point at low rate, for docs/dem.md.

``granmix.reports.readings.lubricated [--docs docs/dem.md]``: prints the block, or with ``--docs``
writes it between the ``near-jamming`` markers of that file. Every number is read from the shipped
``granmix-dem-lubricated`` (its rows, its ``provenance.points`` and ``unresolved_points``), so the
table describes the points shipped, whichever run (original or version 6 re-run) each comes from.
"""

from __future__ import annotations

import re

import numpy as np

import granmix.data as gd
from granmix._repository import ROOT

#: the concentration just below the lubricated nu_c that the section is about
NU_NEAR = 0.58
#: the two rates it compares: intermittent at the higher, steady at the lower (if the data say so)
RATE_HIGH, RATE_LOW = 1e-4, 1e-5
_RANGE = re.compile(r"^tau_star non-stationary: jump: .* range from ([0-9.e+-]+) to ([0-9.e+-]+)$")


def _key(nu: float, rate: float, seed: int, n: int, points: dict) -> str | None:
    head = f"lubricated_nu{nu:.3f}_g{rate:.0e}_s{seed}_N{n}_e"
    found = [k for k in points if k.startswith(head)]
    return found[0] if found else None


def _spread(warnings: list[str]) -> tuple[float, float] | None:
    """The lowest and highest of the ten chunk means of ``tau*``, from the jump warning, if any."""
    for w in warnings:
        m = _RANGE.match(w)
        if m:
            return float(m.group(1)), float(m.group(2))
    return None


def _original_spread(key: str | None) -> tuple[float, float] | None:
    """The ``tau*`` chunk-mean range of the original run of a re-run point (its campaign record), if it jumped."""
    import json

    path = ROOT / "campaigns" / "lubricated" / "points" / f"{key}.json"
    if key is None or not path.exists():
        return None
    return _spread(json.loads(path.read_text()).get("warnings") or [])


def near_jamming_rows() -> list[dict]:
    """The shipped points at ``nu = NU_NEAR`` and the two low rates, rows and unresolved points alike."""
    ds = gd.load("granmix-dem-lubricated")
    prov = ds.metadata["provenance"]
    points = prov["points"]
    rerun_keys = {s["key"] for s in (prov.get("rerun") or {}).get("states", [])}
    rows = []
    t = ds.table[np.isclose(ds.table["nu"], NU_NEAR)]
    for _, r in t[np.isin(t["shear_rate_star"], [RATE_HIGH, RATE_LOW])].iterrows():
        key = _key(NU_NEAR, r["shear_rate_star"], int(r["seed"]), int(r["n_particles"]), points)
        rows.append(
            {
                "key": key,
                "rate": float(r["shear_rate_star"]),
                "seed": int(r["seed"]),
                "n": int(r["n_particles"]),
                "transient": float(r["strain_transient"]),
                "measured": float(r["strain_end"] - r["strain_transient"]),
                "tau": float(r["tau_star"]),
                "sem": float(r["tau_star_sem"]),
                "rule": r["sem_method"],
                "flags": str(r["flags"]) if isinstance(r["flags"], str) else "",
                "spread": _spread(points[key]["warnings"]) if key else None,
                "unresolved": False,
                "rerun": key in rerun_keys or r["sem_method"] == "acf",
            }
        )
    for u in prov.get("unresolved_points") or []:
        if not (np.isclose(u["nu"], NU_NEAR) and u["shear_rate_star"] in (RATE_HIGH, RATE_LOW)):
            continue
        p = points[u["key"]]
        rows.append(
            {
                "key": u["key"],
                "rate": float(u["shear_rate_star"]),
                "seed": int(p["seed"]),
                "n": int(p["n_particles"]),
                "transient": float(p["strain_window"][0]),
                "measured": float(p["strain_window"][1] - p["strain_window"][0]),
                "tau": float(u["tau_star"]),
                "sem": float(u["tau_star_sem"]),
                "upper": float(u["tau_star_upper_bound_2se"]),
                "rule": "acf" if u["key"] in rerun_keys else "blocks-1tau",
                "flags": "unresolved",
                "spread": _spread(p["warnings"]),
                "unresolved": True,
                "rerun": u["key"] in rerun_keys,
            }
        )
    return sorted(rows, key=lambda r: (-r["rate"], r["n"], r["seed"]))


def near_jamming_text() -> str:
    """The table of the packings at ``RATE_HIGH`` and the reading of both rates, from the shipped data."""
    ds = gd.load("granmix-dem-lubricated")
    nu_c = ds.material.nu_c
    rows = near_jamming_rows()
    high = [r for r in rows if r["rate"] == RATE_HIGH]
    # steady at the low rate: not unresolved, tau* neither non-stationary nor drift-biased ("few blocks"
    # leaves a point in the fits, with an error the batch means could not check: said below)
    low = [
        r
        for r in rows
        if r["rate"] == RATE_LOW
        and not r["unresolved"]
        and not any(f"tau_star {w}" in r["flags"] for w in ("non-stationary", "drift-biased"))
    ]
    out = [
        f"At `nu = {NU_NEAR:g}`, {nu_c - NU_NEAR:.3f} below the lubricated `nu_c = {nu_c:g}`, the packings at "
        f"`gammadot* = {RATE_HIGH:g}` are:",
        "",
        "| packing | run (error rule) | strain (transient + measured) | `tau*` | ten chunk means of `tau*` | flags |",
        "|---|---|---|---|---|---|",
    ]
    for r in high:
        run = ("version 6 re-run" if r["rerun"] else "original") + f" (`{r['rule']}`)"
        if r["unresolved"]:
            tau = f"{r['tau']:.3g} ± {100 * r['sem'] / r['tau']:.0f} %: unresolved, `tau* < {r['upper']:.2e}` (2 se)"
        else:
            tau = f"{r['tau']:.3g} ± {100 * r['sem'] / r['tau']:.0f} %"
        spread = "within a factor 3: steady" if r["spread"] is None else f"{r['spread'][0]:.2g} to {r['spread'][1]:.2g}"
        if r["spread"] is not None:
            spread += f" (factor {r['spread'][1] / r['spread'][0]:.0f})"
        out.append(
            f"| seed {r['seed']}, N = {r['n']} | {run} | {r['transient']:g} + {r['measured']:g} | {tau} | {spread} "
            f"| {r['flags'] or '-'} |"
        )
    out.append("")
    jumps = [r for r in high if r["spread"] is not None]
    if high and len(jumps) == len(high):
        longest = max(high, key=lambda r: r["measured"])
        largest = max(high, key=lambda r: r["n"])
        text = (
            f"The series is intermittent in every packing: the ten chunk means of `tau*` span more than the "
            "factor 3 of the stationarity rule, so each is flagged (or ships unresolved) and left out of every "
            f"fit. Neither the longest run (measured strain {longest['measured']:g}) nor the largest box "
            f"(N = {largest['n']}) made the series stationary."
        )
        smaller = [r for r in jumps if r["n"] < largest["n"]]
        if smaller:
            f_large = largest["spread"][1] / largest["spread"][0]
            f_small = min(r["spread"][1] / r["spread"][0] for r in smaller)
            ratio = f_large / f_small
            if ratio < 0.5 or ratio > 2.0:
                text += (
                    f" The largest box has the {'narrower' if ratio < 1 else 'wider'} spread (factor {f_large:.0f}, "
                    f"against {f_small:.0f} at best with N = {min(r['n'] for r in smaller)})."
                )
            else:
                text += (
                    f" The spreads are alike (factor {f_large:.0f} with N = {largest['n']}, {f_small:.0f} at best "
                    f"with N = {min(r['n'] for r in smaller)}): neither a longer run nor a box twice as large "
                    "resolves this concentration at this rate."
                )
            means = np.array([r["tau"] for r in high])
            sems = np.array([r["sem"] for r in high])
            w = 1.0 / sems**2
            chi2 = float(np.sum(w * (means - np.sum(w * means) / np.sum(w)) ** 2)) / (len(high) - 1)
            text += (
                f" The packings' means lie a factor {means.max() / means.min():.0f} apart, with a reduced chi2 of "
                f"{chi2:.2f} about their weighted mean; their error bars are those of non-stationary series and "
                "do not make a measurement of them. A steady value here needs a lower rate (below)."
            )
        out.append(text)
    elif high:
        steady = [r for r in high if r["spread"] is None]

        def _one(r: dict) -> str:
            text = (
                f"seed {r['seed']}, N = {r['n']} ({'version 6 re-run' if r['rerun'] else 'original'}), "
                f"{r['tau']:.3g} ± {100 * r['sem'] / r['tau']:.0f} %"
            )
            if "p_star non-stationary" in r["flags"]:
                text += ", its `p*` flagged non-stationary"
            old = _original_spread(r["key"]) if r["rerun"] else None
            if old is not None:
                text += f"; its original run was not steady (chunk means {old[0]:.2g} to {old[1]:.2g})"
            return text

        text = (
            f"{len(steady)} of the {len(high)} packings {'is' if len(steady) == 1 else 'are'} steady in `tau*` by "
            "the stationarity rule: " + "; ".join(_one(r) for r in steady) + ". "
        )
        if jumps:
            text += (
                "The others' ten chunk means of `tau*` span more than the factor 3 of the rule; they are flagged "
                "(or ship unresolved) and left out of every fit."
            )
        if len(steady) == 1 and jumps:
            text += (
                " One steady packing is one measurement, with no seed-to-seed scatter to check its error against;"
                " a value at this concentration and rate needs more packings of that size."
            )
        out.append(text)
    if len(low) >= 2:
        tau = np.array([r["tau"] for r in low])
        sem = np.array([r["sem"] for r in low])
        w = 1.0 / sem**2
        mean = float(np.sum(w * tau) / np.sum(w))
        chi2 = float(np.sum(w * (tau - mean) ** 2)) / (len(low) - 1)
        vals = " and ".join(f"{r['tau']:.3g} ± {100 * r['sem'] / r['tau']:.1f} %" for r in low)
        out.append("")
        text = (
            f"At `{RATE_LOW:g}` the same concentration is steady"
            + (" and reproducible" if chi2 < 3.0 else ", but the seeds disagree")
            + f": {len(low)} seeds give {vals} (reduced chi2 {chi2:.2f} about their weighted mean {mean:.3g})."
        )
        few = [r for r in low if "tau_star few blocks" in r["flags"]]
        if few:
            text += " " + _few_blocks_sentence(few, chi2, len(low) - 1, every=len(few) == len(low))
        means = [r["tau"] for r in high]
        if means:
            rise = np.log10(np.array(means) / mean)
            per = np.log10(RATE_HIGH / RATE_LOW)
            text += (
                f" Between `{RATE_LOW:g}` and `{RATE_HIGH:g}` the mean stress rises by {rise.min():.1f} to "
                f"{rise.max():.1f} decades over {per:g} decade of rate"
            )
            text += (
                f", faster than Bagnold's `tau* ~ gammadot*^2` ({2 * per:g} decades): the stress thickens more "
                "steeply with rate than in collisional flow."
                if rise.min() > 2 * per
                else f"; Bagnold's `tau* ~ gammadot*^2` would give {2 * per:g}."
            )
        out.append(text)
    return "\n".join(out)


def _few_blocks_sentence(few: list[dict], reduced_chi2: float, dof: int, *, every: bool) -> str:
    """What the near-jamming reading says of low-rate errors that rest on fewer than 8 blocks.

    Such an error is the autocorrelation estimate alone (the batch means had too few blocks to check
    it). Where every seed's error is of that kind, the seeds' scatter about their weighted mean is
    the one check left: its p value, with the number of degrees of freedom it rests on.
    """
    from scipy.stats import chi2 as chi2_dist

    def who(r: dict) -> str:
        return f"seed {r['seed']} ({'version 6 re-run' if r['rerun'] else 'original'})"

    many = len(few) > 1
    text = (
        ("The errors of " if many else "The error of ")
        + " and ".join(who(r) for r in few)
        + (" rest" if many else " rests")
        + " on fewer than 8 blocks of 5 autocorrelation times (flagged `tau_star few blocks`): "
        + ("each is" if many else "it is")
        + " the autocorrelation estimate alone, which the batch means could not check."
    )
    if every:
        p = float(chi2_dist.sf(reduced_chi2 * dof, dof))
        text += (
            f" The seeds' scatter is then the one check of those errors (p = {p:.2g} on {dof} degree"
            + ("s" if dof > 1 else "")
            + " of freedom): "
            + (
                "it does not say they are too small, though so few degrees of freedom make it a weak check."
                if p >= 0.05
                else "it says they are too small."
            )
        )
    return text


#: the blocks of ``docs/dem.md`` this module writes: marker name -> the function making its Markdown
DOCS_BLOCKS = {"near-jamming": near_jamming_text}
