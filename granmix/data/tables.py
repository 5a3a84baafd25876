"""Other authors' tabulated DEM numbers (dataset kind ``tabulated``): the reader and the converter.

The format read is the plain-text table of the Chialvo & Sundaresan (2013) files
(``docs/third-party-provenance.md``)::

    # d = 1, rhop = 1, e = 0.7, mu = 0.5, K = 10^8, shear rate = 1
    # nu  p      s      T       I
    0.010 0.8061 0.4757 78.0890 1.1138
    ...

A header block is a parameter line (``name = value`` pairs: ``d``, ``rhop``, ``e``, ``mu``, ``K``,
``shear rate``) and a column line, followed by rows. A file may hold several blocks (one per
parameter set): each becomes its own dataset. Columns known: ``nu``, ``p`` (pressure), ``s``
(shear stress), ``T`` (granular temperature), ``I`` (inertial number), ``CN`` (coordination
number), ``k`` (a further per-point number of the ``mu = 0`` files, kept as it is); any other
column is refused, named with its line.

Units (the header's): ``p`` and ``s`` in ``rhop d^2 gammadot^2``, ``T`` in ``(d gammadot)^2``,
``K = k_n / (rhop d^3 gammadot^2)``. In the seed paper's variables (``k_n`` the contact
stiffness): ``gammadot* = gammadot d sqrt(rhop d / k_n) = K^(-1/2)``, ``tau* = s d / k_n =
s / (K rhop d^2 gammadot^2)``, ``p* = p / (K rhop d^2 gammadot^2)``, ``T / (d gammadot)^2 = T / (d
gammadot)^2``. The tables carry no uncertainties, and none are invented: the datasets declare
none, and a calibration on them must say so (``error_model: discrepancy-only``).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from granmix._errors import GranmixError

__all__ = ["TableBlock", "TableError", "read_table_blocks", "block_to_dataset", "TABLE_COLUMNS", "HEADER_PARAMETERS"]

#: column of the file -> (dataset column, unit, description)
TABLE_COLUMNS = {
    "nu": ("nu", "-", "concentration (solid volume fraction)"),
    "p": ("p_star", "-", "pressure p d / k_n (the file's p / (K rhop d^2 gammadot^2))"),
    "s": ("tau_star", "-", "shear stress tau d / k_n (the file's s / (K rhop d^2 gammadot^2))"),
    "T": ("T_scaled", "-", "granular temperature T / (d gammadot)^2"),
    "I": ("inertial_number", "-", "inertial number gammadot d / sqrt(p / rhop), as in the file"),
    "CN": ("coordination_number", "-", "coordination number, as in the file"),
    "k": ("k_file", "-", "the file's column 'k', as it is (its meaning is not stated in the file)"),
}
#: header parameters: name in the file -> key
HEADER_PARAMETERS = {"d": "d", "rhop": "rhop", "e": "e", "mu": "mu", "K": "K", "shear rate": "shear_rate"}


#: the model's correlation length has a factor 1 / (0.64 - nu): nu_c must stay below 0.64
NU_C_MAX = 0.64
NU_C_MAX_USED = 0.639


class TableError(GranmixError):
    """A table file is malformed; the message names the file and line."""


@dataclass
class TableBlock:
    """One header block of a table file: its parameters, columns and rows, with the lines they came from."""

    path: Path
    line: int  #: line of the parameter header
    parameters: dict
    columns: list
    rows: np.ndarray
    row_lines: list = field(default_factory=list)


def _number(text: str, where: str) -> float:
    t = text.strip().replace(" ", "")
    m = re.fullmatch(r"10\^([+-]?\d+(?:\.\d*)?)", t)
    try:
        return 10.0 ** float(m.group(1)) if m else float(t)
    except ValueError:
        raise TableError(f"{where}: {text.strip()!r} is not a number") from None


def _parameters(line: str, where: str) -> dict:
    out = {}
    for part in line.lstrip("#").split(","):
        if not part.strip():
            continue
        if "=" not in part:
            raise TableError(f"{where}: {part.strip()!r} is not 'name = value'")
        name, value = (x.strip() for x in part.split("=", 1))
        if name not in HEADER_PARAMETERS:
            raise TableError(f"{where}: unknown header parameter {name!r}; known: {', '.join(HEADER_PARAMETERS)}")
        if HEADER_PARAMETERS[name] in out:
            raise TableError(f"{where}: header parameter {name!r} is given twice")
        out[HEADER_PARAMETERS[name]] = _number(value, f"{where}: {name}")
    missing = [k for k in HEADER_PARAMETERS.values() if k not in out]
    if missing:
        raise TableError(f"{where}: the header does not give {', '.join(missing)}")
    for k in ("d", "rhop", "K", "shear_rate"):
        if not (out[k] > 0 and math.isfinite(out[k])):
            raise TableError(f"{where}: {k} = {out[k]} must be positive")
    if not 0 < out["e"] <= 1:
        raise TableError(f"{where}: restitution e = {out['e']} outside (0, 1]")
    if not 0 <= out["mu"] < 10:
        raise TableError(f"{where}: friction mu = {out['mu']} outside [0, 10)")
    return out


def read_table_blocks(path: str | Path, extra_columns: tuple[str, ...] | list[str] = ()) -> list[TableBlock]:
    """Read every header block of a table file; ``TableError`` naming the file and line otherwise.

    ``extra_columns`` names values that rows carry beyond the column line (the ``mu = 0`` files
    of Chialvo & Sundaresan append ``CN k`` without naming them; their provenance does). A row
    with more values than the column line, and no names for them, is refused.
    """
    extra_columns = list(extra_columns)
    bad = [c for c in extra_columns if c not in TABLE_COLUMNS]
    if bad:
        raise TableError(f"extra column name(s) {bad} unknown; known: {', '.join(TABLE_COLUMNS)}")
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except FileNotFoundError:
        raise TableError(f"{path}: no such file") from None
    except UnicodeDecodeError:
        raise TableError(f"{path}: not a text file") from None
    blocks, cur = [], None
    for lineno, raw in enumerate(lines, start=1):
        s = raw.strip()
        where = f"{path}:{lineno}"
        if not s:
            continue
        if s.startswith("#"):
            body = s.lstrip("#").strip()
            if "=" in body:
                if cur is not None and cur["columns"] is None:
                    raise TableError(f"{path}:{cur['line']}: header block without a column line")
                cur = {
                    "line": lineno,
                    "parameters": _parameters(body, where),
                    "columns": None,
                    "rows": [],
                    "row_lines": [],
                }
                blocks.append(cur)
            else:
                if cur is None:
                    raise TableError(f"{where}: column line before any parameter header ('# d = 1, rhop = 1, ...')")
                if cur["columns"] is not None:
                    raise TableError(f"{where}: a second column line in the block of line {cur['line']}")
                cols = body.split()
                bad = [c for c in cols if c not in TABLE_COLUMNS]
                if bad:
                    raise TableError(f"{where}: unknown column(s) {bad}; known: {', '.join(TABLE_COLUMNS)}")
                for need in ("nu", "s"):
                    if need not in cols:
                        raise TableError(f"{where}: the columns {cols} have no {need!r}")
                if len(set(cols)) != len(cols):
                    raise TableError(f"{where}: a column appears twice in {cols}")
                cur["columns"] = cols
            continue
        if cur is None or cur["columns"] is None:
            raise TableError(f"{where}: data row before the header and column lines")
        parts = s.split()
        n_named = len(cur["columns"])
        if len(parts) == n_named + len(extra_columns) and extra_columns and not cur.get("extended"):
            if set(extra_columns) & set(cur["columns"]):
                raise TableError(f"{where}: extra column(s) {extra_columns} already named in the column line")
            cur["columns"] = cur["columns"] + extra_columns
            cur["extended"] = True
        if len(parts) != len(cur["columns"]):
            hint = "" if extra_columns else " (name the extra values with extra_columns / --extra-columns)"
            raise TableError(f"{where}: {len(parts)} values, the column line names {len(cur['columns'])}{hint}")
        vals = [_number(v, f"{where}: column {c!r}") for v, c in zip(parts, cur["columns"])]
        if not all(math.isfinite(v) for v in vals):
            raise TableError(f"{where}: a value is not finite")
        cur["rows"].append(vals)
        cur["row_lines"].append(lineno)
    if not blocks:
        raise TableError(f"{path}: no header block ('# d = 1, rhop = 1, e = ..., mu = ..., K = ..., shear rate = ...')")
    out = []
    for b in blocks:
        if b["columns"] is None or not b["rows"]:
            raise TableError(
                f"{path}:{b['line']}: the block has no " + ("column line" if b["columns"] is None else "rows")
            )
        rows = np.array(b["rows"])
        ci = b["columns"].index("nu")
        if not np.all((rows[:, ci] > 0) & (rows[:, ci] < 1)):
            k = int(np.argmax(~((rows[:, ci] > 0) & (rows[:, ci] < 1))))
            raise TableError(f"{path}:{b['row_lines'][k]}: nu = {rows[k, ci]} outside (0, 1)")
        for c in ("p", "s", "T"):
            if c in b["columns"]:
                j = b["columns"].index(c)
                if np.any(rows[:, j] <= 0):
                    k = int(np.argmax(rows[:, j] <= 0))
                    raise TableError(f"{path}:{b['row_lines'][k]}: {c} = {rows[k, j]} must be positive")
        out.append(TableBlock(path, b["line"], b["parameters"], b["columns"], rows, b["row_lines"]))
    return out


def _material(mu: float, e: float) -> dict:
    """The dataset's material: ``nu_c`` from eq (1) and ``tan_phi_ss`` from the appendix formula when
    ``mu`` is not a Table 1 friction (the paper: both follow from ``mu``); Table 1's otherwise.
    """
    from granmix.model import nu_c_from_friction, presets
    from granmix.model.friction import appendix_tan_phi_ss

    base = presets.get("chialvo-2012-dry")
    spec = {"preset": "chialvo-2012-dry", "e_n": e, "mu": mu}
    if mu != base.mu:
        nu_c = nu_c_from_friction(mu)
        note = (
            "nu_c from eq (1) and tan_phi_ss from the appendix formula for this friction; a0 and the rest are "
            "the chialvo-2012-dry preset's (a0 is what a calibration would test)"
        )
        if nu_c >= NU_C_MAX:  # frictionless: eq (1) gives 0.640, where the correlation length diverges
            note += (
                f"; eq (1) gives nu_c = {nu_c:.4f} here, at which the correlation length L of the model "
                f"(its factor 1 / (0.64 - nu)) diverges: nu_c = {NU_C_MAX_USED} is used instead, and the "
                "model's stresses near jamming depend on that choice"
            )
            nu_c = NU_C_MAX_USED
        spec["nu_c"] = nu_c
        spec["tan_phi_ss"] = appendix_tan_phi_ss(base.with_params(mu=mu, e_n=e, nu_c=nu_c))
        spec["note"] = note
    else:
        spec["note"] = "Table 1's nu_c and tan_phi_ss for mu = 0.5 (row 'Dry simulations'), with this e_n"
    return spec


def block_to_dataset(
    block: TableBlock,
    *,
    dataset_id: str,
    citation: dict,
    access_route: dict,
    attribution: str,
    licence: str = "as the access route states",
) -> tuple:
    """``(metadata, table)`` of a dataset of kind ``tabulated`` from one block; nothing invented.

    Rows with the same ``nu`` (the file's repeated runs) are kept as separate points with a
    ``replicate`` number 1, 2, ... and listed under ``provenance.duplicated_rows``.
    """
    P = block.parameters
    scale = P["K"] * P["rhop"] * P["d"] ** 2 * P["shear_rate"] ** 2  # k_n / d in the file's units
    rate_star = P["K"] ** -0.5
    cols = {c: block.rows[:, i] for i, c in enumerate(block.columns)}
    df = pd.DataFrame({"nu": cols["nu"], "shear_rate_star": np.full(len(block.rows), rate_star)})
    df["replicate"] = df.groupby("nu").cumcount() + 1
    columns = {
        "nu": {"unit": "-", "description": TABLE_COLUMNS["nu"][2]},
        "shear_rate_star": {"unit": "-", "description": "gammadot d sqrt(rhop d / k_n) = K^(-1/2), from the header"},
        "replicate": {"unit": "-", "description": "1, 2, ...: the file lists more than one row at this nu"},
    }
    for c, (name, unit, desc) in TABLE_COLUMNS.items():
        if c not in cols:
            continue
        v = cols[c]
        if c in ("p", "s"):
            v = v / scale
        elif c == "T":
            v = v / (P["d"] * P["shear_rate"]) ** 2
        df[name] = v
        columns[name] = {"unit": unit, "description": desc}
    if "tau_star" in df and "p_star" in df:
        df["stress_ratio"] = df["tau_star"] / df["p_star"]
        columns["stress_ratio"] = {"unit": "-", "description": "tau* / p*"}
    dups = df[df["replicate"] > 1]
    dup_rows = [
        {"nu": float(nu), "lines": [block.row_lines[i] for i in np.flatnonzero(np.isclose(df["nu"], nu))]}
        for nu in sorted(set(dups["nu"]))
    ]
    meta = {
        "id": dataset_id,
        "title": f"{citation.get('authors', '')} {citation.get('year', '')}: DEM, steady simple shear, mu = "
        f"{P['mu']:g}, e = {P['e']:g}, gammadot* = {rate_star:.3g} (tabulated numbers)",
        "kind": "tabulated",
        "citation": citation,
        "source": f"{block.path.name}, block at line {block.line}",
        "material": _material(P["mu"], P["e"]),
        "columns": columns,
        "dimensionless": {
            "tau_star": "tau d / k_n",
            "p_star": "p d / k_n",
            "shear_rate_star": "gammadot d sqrt(rho_p d / k_n)",
            "T_scaled": "T / (d gammadot)^2",
            "from_file": f"p, s in rhop d^2 gammadot^2 and T in (d gammadot)^2 with d = {P['d']:g}, "
            f"rhop = {P['rhop']:g}, gammadot = {P['shear_rate']:g}, K = k_n / (rhop d^3 "
            f"gammadot^2) = {P['K']:g}",
        },
        "uncertainty": {},
        "uncertainty_note": "none stated in the source and none invented: a fit on these points is set by the "
        "discrepancy scale alone (error_model: discrepancy-only)",
        "licence": licence,
        "provenance": {
            "header": P,
            "file": block.path.name,
            "header_line": block.line,
            "access_route": access_route,
            "attribution": attribution,
            "duplicated_rows": dup_rows,
            "note": "other authors' numbers, copied as they are; the conversion to the seed paper's "
            "variables is granmix.data.tables.block_to_dataset",
        },
    }
    return meta, df
