"""What the corrected sheared lubrication changes, measured on our DEM runs.

Two stored measurements, both of protocol version 7 (``docs/lammps-lubricate-shear.md``):

* the box-shape check (``campaigns/checks/box-shape-nu0.50-St5.json``,
  ``scripts/run_box_shape_check.py``): one state, ``nu = 0.5`` at ``St = 5``, in boxes of
  ``L_y = 5`` and ``20``, with the corrected style, LAMMPS's stock one and the dry partner. The
  law that should hold if the lubrication is right, whatever the box: the spheres turn with the
  flow (mean spin ``<omega_z> / (-gammadot / 2)`` within ``1 +- 0.15``), and the liquid's excess
  over the dry partner is the same at both ``L_y`` (within 2 combined standard errors);
* the correction campaigns (``campaigns/*-v7``): each touched point run again, against its
  faulty run (:func:`granmix.dem.rerun.correction_comparison`).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from granmix._errors import GranmixError

__all__ = ["SPIN_TOLERANCE", "ST5_KEY", "box_shape_summary", "box_shape_markdown", "correction_markdown"]

#: the mean spin of spheres carried by the flow is its vorticity's, to this fraction
SPIN_TOLERANCE = 0.15


def box_shape_summary(path: str | Path) -> dict:
    """The box-shape check's verdicts from its stored runs.

    Returns ``{"L_y": [...], "spin_ratio": {style: [...]}, "excess": {style: [(value, se), ...]},
    "excess_shift_z": {style: z}, "spin_ok": bool, "excess_ok": bool, "failed": str or None}``,
    where ``style`` is ``corrected`` or ``stock`` and ``excess`` is ``tau*`` less the dry partner's.
    ``failed`` says which of the two laws the corrected runs break, and that the model under test is
    the LAMMPS deck (a data check: nothing is fitted).
    """
    path = Path(path)
    try:
        runs = json.loads(path.read_text())["runs"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise GranmixError(f"{path}: not a box-shape check file ({exc})") from None
    l_y = sorted({float(r["box"][1]) for r in runs.values()})
    if len(l_y) != 2:
        raise GranmixError(f"{path}: needs runs at two box heights L_y, has {l_y}")
    out: dict = {"L_y": l_y, "spin_ratio": {}, "spin_ratio_sem": {}, "excess": {}, "excess_shift_z": {}}
    for style in ("corrected", "stock", "dry"):
        out["spin_ratio"][style] = [runs[f"{style}_Ly{ly:g}"]["spin_ratio"] for ly in l_y]
        out["spin_ratio_sem"][style] = [runs[f"{style}_Ly{ly:g}"]["spin_ratio_sem"] for ly in l_y]
    for style in ("corrected", "stock"):
        pairs = []
        for ly in l_y:
            lub, dry = runs[f"{style}_Ly{ly:g}"], runs[f"dry_Ly{ly:g}"]
            pairs.append((lub["tau_star"] - dry["tau_star"], math.hypot(lub["tau_star_sem"], dry["tau_star_sem"])))
        out["excess"][style] = pairs
        (a, ea), (b, eb) = pairs
        out["excess_shift_z"][style] = (b - a) / math.hypot(ea, eb)
    out["spin_ok"] = all(abs(s - 1.0) <= SPIN_TOLERANCE for s in out["spin_ratio"]["corrected"])
    out["excess_ok"] = abs(out["excess_shift_z"]["corrected"]) <= 2.0
    failed = [
        name
        for name, ok in (
            ("the spheres do not turn with the flow", out["spin_ok"]),
            ("the excess depends on L_y", out["excess_ok"]),
        )
        if not ok
    ]
    out["failed"] = "; ".join(failed) + " (the LAMMPS deck fails, not a fitted model)" if failed else None
    return out


def _e(v: float, se: float) -> str:
    return f"{v:.3g} +- {se:.2g}"


def box_shape_markdown(s: dict) -> str:
    """The box-shape check as a Markdown table and one verdict sentence (from :func:`box_shape_summary`)."""
    l1, l2 = s["L_y"]
    rows = [
        f"| lubrication | spin ratio, L_y = {l1:g} | spin ratio, L_y = {l2:g} | excess over dry, L_y = {l1:g} | "
        f"excess over dry, L_y = {l2:g} | shift of the excess |",
        "|---|---|---|---|---|---|",
    ]
    for style, label in (("corrected", "corrected (`lubricate/poly/sheared`)"), ("stock", "stock (`lubricate/poly`)")):
        sp, se = s["spin_ratio"][style], s["spin_ratio_sem"][style]
        ex = s["excess"][style]
        rows.append(
            f"| {label} | {_e(sp[0], se[0])} | {_e(sp[1], se[1])} | {_e(*ex[0])} | {_e(*ex[1])} | "
            f"{s['excess_shift_z'][style]:+.1f} se |"
        )
    sd, sde = s["spin_ratio"]["dry"], s["spin_ratio_sem"]["dry"]
    rows.append(f"| none (dry partner) | {_e(sd[0], sde[0])} | {_e(sd[1], sde[1])} | | | |")
    verdict = (
        f"With the corrected style the spheres turn with the flow (spin ratio within 1 +- {SPIN_TOLERANCE:g} in both "
        f"boxes) and the liquid's excess over the dry partner does not depend on the box "
        f"({s['excess_shift_z']['corrected']:+.1f} combined standard errors between L_y = {l1:g} and {l2:g})."
        if s["failed"] is None
        else f"The corrected runs fail the check: {s['failed']}."
    )
    st = s["spin_ratio"]["stock"]
    stock = (
        f" With LAMMPS's stock style the spheres spin {st[0]:.2g} and {st[1]:.3g} times as fast as the flow, "
        f"in proportion to the box height ({st[1] / st[0]:.2g} times as fast for a box {l2 / l1:g} times as high, "
        f"as the stock fluid spin -gammadot L_y / 2 makes them), and the excess moves by "
        f"{s['excess_shift_z']['stock']:+.1f} combined standard errors with the box."
    )
    return "\n".join(rows) + "\n\n" + verdict + stock


#: the state of the box-shape check, in the viscous map (``campaigns/viscous-v7``)
ST5_KEY = "ns2015-eta0.000316_nu0.500_g2e-03_s1_N500_e7"


def correction_markdown(comparisons: dict[str, dict], highlight: tuple[str, str] | None = None) -> str:
    """The correction campaigns' progress and their shifts against the faulty runs, as Markdown.

    ``comparisons`` maps a campaign's name to :func:`granmix.dem.rerun.correction_comparison`;
    ``highlight = (campaign, key)`` adds a sentence on that state's channel and shift, once it is done.
    """
    rows = [
        "| campaign | corrects | points done | mean shift of tau* | RMS shift | moved > 2 se | negative lubrication "
        "channel, faulty -> corrected |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, c in comparisons.items():
        if not c.get("n_done"):
            rows.append(f"| `{name}` | `{c['corrects']}` | 0 of {c['n_points']} | | | | |")
            continue
        rms = c["rms_shift_z"]["tau_star"]
        rows.append(
            f"| `{name}` | `{c['corrects']}` | {c['n_done']} of {c['n_points']} | {c['mean_shift_z_tau']:+.2f} se | "
            f"{'-' if rms is None else f'{rms:.2f} se'} | {c['n_moved_over_2se_tau']} | "
            f"{c['n_negative_lubrication_old']} -> {c['n_negative_lubrication_new']} |"
        )
    text = "\n".join(rows)
    if highlight is not None:
        name, key = highlight
        row = next((r for r in comparisons.get(name, {}).get("states", []) if r["key"] == key), None)
        if row is not None:
            text += (
                f"\n\nAt `nu = 0.5`, `St = 5` (`{key}`) the lubrication channel is "
                f"{100 * row['lubrication_share_old']:+.1f} % of `tau*` in the faulty run and "
                f"{100 * row['lubrication_share_new']:+.1f} % in the corrected one; `tau*` moved by "
                f"{row['tau_star_shift_z']:+.1f} combined standard errors."
            )
    return text
