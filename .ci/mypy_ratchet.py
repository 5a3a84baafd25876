"""mypy on ``granmix/`` against a recorded baseline that may only shrink (run by ``.ci/run``).

``python .ci/mypy_ratchet.py``: fails (exit 1) naming each file with more mypy findings than
``.mypy-baseline.json`` records, so no change adds a type error; ``--update`` records the current
counts (do it when they fell). The baseline was recorded on 2026-12-18 at 379 findings, most of
them numpy and pandas typing of internals that pass their tests.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BASELINE = ROOT / ".mypy-baseline.json"


def findings() -> Counter:
    """The number of mypy findings per file."""
    proc = subprocess.run(
        [sys.executable, "-m", "mypy", "granmix", "--ignore-missing-imports", "--no-error-summary"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    if proc.returncode not in (0, 1):
        raise SystemExit(f"mypy did not run: {proc.stderr.strip() or proc.stdout.strip()}")
    counts: Counter = Counter()
    for line in proc.stdout.splitlines():
        m = re.match(r"^(granmix/[^:]+):\d+: error:", line)
        if m:
            counts[m.group(1)] += 1
    return counts


def main(argv: list[str] | None = None) -> int:
    """Run mypy and compare each file's findings with the baseline: exit 1 if any file has more."""
    argv = sys.argv[1:] if argv is None else argv
    now = findings()
    if "--update" in argv:
        BASELINE.write_text(json.dumps(dict(sorted(now.items())), indent=1) + "\n")
        print(f"{BASELINE.name}: {sum(now.values())} findings recorded")
        return 0
    base = json.loads(BASELINE.read_text())
    worse = {f: (n, base.get(f, 0)) for f, n in now.items() if n > base.get(f, 0)}
    for f, (n, b) in sorted(worse.items()):
        print(f"{f}: {n} mypy findings, the baseline allows {b}")
    total, allowed = sum(now.values()), sum(base.values())
    print(
        f"mypy: {total} findings (baseline {allowed})"
        + ("; the baseline can shrink: --update" if total < allowed else "")
    )
    return 1 if worse else 0


if __name__ == "__main__":
    raise SystemExit(main())
