"""Each example under ``examples/`` runs as its README says (small sampling settings)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pandas as pd
import yaml

from granmix.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_the_dem_mu_of_I_example_table_is_the_shipped_dry_runs_read_at_imposed_pressure(tmp_path):
    ex = ROOT / "examples" / "dem-mu-of-I"
    shipped = (ex / "mu_of_I.csv").read_text()
    copy = tmp_path / "ex"
    copy.mkdir()
    (copy / "derive_table.py").write_text((ex / "derive_table.py").read_text())
    subprocess.run([sys.executable, "derive_table.py"], cwd=copy, check=True, capture_output=True)
    assert (copy / "mu_of_I.csv").read_text() == shipped  # rebuilt from the dataset: the same table


def test_the_dem_mu_of_I_example_imports_calibrates_and_reports(tmp_path, monkeypatch):
    ex = ROOT / "examples" / "dem-mu-of-I"
    argv = ["data", "import-csv", str(ex / "mu_of_I.csv"), "--id", "dem-mu-of-I", "--columns", "p_star,I,mu,mu_err"]
    assert main(argv + ["--preset", "chialvo-2012-dry", "--out", str(tmp_path / "datasets")]) == 0
    cfg = yaml.safe_load((ex / "config.yaml").read_text())
    cfg["sampling"] = {"walkers": 12, "steps": 150, "until_converged": False}
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(cfg))
    monkeypatch.setenv("GRANMIX_DATA_PATH", str(tmp_path / "datasets"))
    assert main(["--quiet", "calibrate", str(tmp_path / "config.yaml"), "--out", str(tmp_path / "results")]) == 0
    post = pd.read_csv(tmp_path / "results" / "posterior_summary.csv").set_index("parameter")
    # Table 1's tan_phi_ss for mu = 0.5 (0.386) lies in the 95 % HDI of the DEM's mu(I)
    assert post.loc["tan_phi_ss_dry", "hdi95_low"] <= 0.386 <= post.loc["tan_phi_ss_dry", "hdi95_high"]
    assert main(["--quiet", "report", str(tmp_path / "results"), "--out", str(tmp_path / "report"), "--no-svg"]) == 0
    assert (tmp_path / "report" / "figures" / "pressure_imposed_dem-mu-of-I.png").is_file()
