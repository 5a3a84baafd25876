"""Write the README's result blocks and the figures in ``docs/`` from one ``granmix run`` on the shipped data.

``python scripts/readme_blocks.py`` (the pipeline's ``readme`` step): runs the main job into a
temporary folder, then replaces, between their markers in ``README.md``, ``run-summary`` (what the
run printed, verbatim) and ``run-scores`` (the regime scores of granmix's own datasets), and
copies the figures the README shows into ``docs/``. ``tests/reports/test_report.py`` runs the
same job and checks that the README's block is what it prints.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from doc_blocks import replace_block  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
FIGURES = {
    "flow_curves_granmix-dem-dry.png": "flow_curves_dry.png",
    "suspension_acceptance.png": "suspension_acceptance.png",
    "paired_differences.png": "paired_differences.png",
    "c_eta_estimators.png": "c_eta_estimators.png",
}


def scores_table(scores: list[dict]) -> str:
    import pandas as pd

    from granmix.reports.markdown import markdown_table

    t = pd.DataFrame(scores)
    t = t[t["kind"] == "simulated"]
    cols = ["dataset", "kind", "quantity", "regime", "n_points", "rmse_log10", "bias_log10", "rmse_normalised"]
    return markdown_table(t[[c for c in cols if c in t]])


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "rep"
        proc = subprocess.run(
            [sys.executable, "-m", "granmix", "--quiet", "run", "--out", str(out), "--json"],
            check=True,
            capture_output=True,
            text=True,
        )
        doc = json.loads(proc.stdout)
        readme = ROOT / "README.md"
        replace_block(readme, "run-summary", "```\n" + "\n".join(doc["summary"]) + "\n```")
        replace_block(readme, "run-scores", scores_table(doc["scores"]))
        for src, dst in FIGURES.items():
            if (out / "figures" / src).exists():
                shutil.copy(out / "figures" / src, ROOT / "docs" / dst)
    print(f"README.md: summary and scores of the run written; figures copied to docs/ ({doc['wall_time_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
