"""Whether a rebuild says what is committed: datasets to a relative 1e-9, texts within sampling error.

A rebuilt dataset must equal the shipped one but for another machine's last digit. A text written
from a sampled posterior (the README's run blocks) is another chain's: its words must be the same,
its numbers within the Monte Carlo error of a chain of that length (:func:`same_within_sampling_error`).
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any


def json_differences(a: Any, b: Any, path: str, out: list, rel: float = 1e-9) -> None:
    """Append to ``out`` each place where two JSON documents differ: a key in one only, a list's
    length, a number beyond a relative ``rel`` (by default 1e-9: another machine's last digit), any
    other value.
    """
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'the rebuild' if k in a else 'the shipped file'}")
            else:
                json_differences(a[k], b[k], f"{path}.{k}", out, rel)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} entries rebuilt, {len(b)} shipped")
        else:
            for i, (x, y) in enumerate(zip(a, b)):
                json_differences(x, y, f"{path}[{i}]", out, rel)
    elif isinstance(a, float) or isinstance(b, float):
        try:
            fa, fb = float(a), float(b)
        except (TypeError, ValueError):
            out.append(f"{path}: {a!r} rebuilt, {b!r} shipped")
            return
        if not (math.isclose(fa, fb, rel_tol=rel, abs_tol=1e-300) or (math.isnan(fa) and math.isnan(fb))):
            out.append(f"{path}: {a!r} rebuilt, {b!r} shipped")
    elif a != b:
        out.append(f"{path}: {a!r} rebuilt, {b!r} shipped")


def compare_dataset(rebuilt: Path, shipped: Path) -> list[str]:
    """Differences between two dataset folders (numbers to a relative 1e-9: another machine's libm)."""
    import pandas as pd

    if not shipped.exists():
        return [f"{shipped.name}: rebuilt, not shipped"]
    diffs: list[str] = []
    json_differences(
        json.loads((rebuilt / "metadata.json").read_text()),
        json.loads((shipped / "metadata.json").read_text()),
        f"{shipped.name}/metadata.json",
        diffs,
    )
    a, b = pd.read_csv(rebuilt / "data.csv"), pd.read_csv(shipped / "data.csv")
    if list(a.columns) != list(b.columns) or len(a) != len(b):
        diffs.append(
            f"{shipped.name}/data.csv: {len(a)} rows x {list(a.columns)} rebuilt, {len(b)} x {list(b.columns)} shipped"
        )
    else:
        json_differences(
            json.loads(a.to_json(orient="records")),
            json.loads(b.to_json(orient="records")),
            f"{shipped.name}/data.csv",
            diffs,
        )
    for f in rebuilt.rglob("*"):
        if f.is_file() and f.name not in ("metadata.json", "data.csv", ".granmix-output"):
            g = shipped / f.relative_to(rebuilt)
            if not g.exists() or g.read_bytes() != f.read_bytes():
                diffs.append(f"{shipped.name}/{f.relative_to(rebuilt)}: differs")
    return diffs


_NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def same_within_sampling_error(a: str, b: str, rel: float = 0.05, abs_: float = 0.02, points: float = 2.5) -> bool:
    """Whether two texts say the same with numbers equal to within ``rel`` (relative) plus ``abs_``.

    The tolerance is that of a posterior's summaries from another chain of the same length: a median or
    an HDI bound moves by a few tenths of a percent, an effective sample size or a p-value by more. A
    number given in percent (a chain's distance from an exact value, say) is itself Monte Carlo error,
    and is compared to within ``points`` percentage points.
    """
    words_a, words_b = _NUMBER.split(a), _NUMBER.split(b)
    if words_a != words_b:
        return False
    # a number is in percent if "%" follows it, or if it is an item of a list "x, y and z %"
    n = len(words_a) - 1
    pct, listed = [False] * n, [False] * n
    for i in range(n - 1, -1, -1):
        after = words_a[i + 1]
        nxt = i + 1 < n and pct[i + 1]
        listed[i] = after in (" and ", ", and ") and nxt or (after == ", " and i + 1 < n and listed[i + 1])
        pct[i] = after.lstrip().startswith("%") or listed[i]
    for i, (x, y) in enumerate(zip(map(float, _NUMBER.findall(a)), map(float, _NUMBER.findall(b)))):
        tol = points if pct[i] else rel * max(abs(x), abs(y)) + abs_
        if abs(x - y) > tol:
            return False
    return True
