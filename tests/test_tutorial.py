"""docs/tutorial.md's commands run as written (about a minute) and its reading of the run holds.

Not shortened: with a chain too short to spread over the prior, ``a0`` looks identified, which is
exactly the misreading the tutorial warns against.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]


def test_the_tutorial_takes_a_csv_to_a_report_and_what_it_says_of_the_run_holds(tmp_path):
    text = (ROOT / "docs" / "tutorial.md").read_text()
    blocks = re.findall(r"```bash\n(.*?)```", text, re.S)
    assert len(blocks) >= 5
    script = "\n".join(blocks)
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    r = subprocess.run(
        ["bash", "-c", "set -euo pipefail\nmkdir -p tutorial\n" + script],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    assert (tmp_path / "tutorial" / "report" / "report.html").is_file()
    ident = pd.read_csv(tmp_path / "tutorial" / "results" / "identifiability.csv").set_index("parameter")
    # what section 6 says: a0 is not constrained by mu(I) alone, tan_phi_ss is, and 0.386 is inside
    assert ident.loc["a0", "verdict"] != "identified"
    post = pd.read_csv(tmp_path / "tutorial" / "results" / "posterior_summary.csv").set_index("parameter")
    assert post.loc["tan_phi_ss", "hdi95_low"] <= 0.386 <= post.loc["tan_phi_ss", "hdi95_high"]
