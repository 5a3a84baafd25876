"""The report states each prior, and says what the priors do to the headlines (measured or not)."""

import html as _html
from pathlib import Path

import pandas as pd
import pytest

from granmix.fitting.results import CalibrationResults, ResultsError, load_results
from granmix.reports.findings import prior_findings
from granmix.reports.html_page import prior_sensitivity_html
from granmix.reports.sections import param_table

PARAMETERS = {
    "a0": {"value": 0.2, "min": 0.001, "max": 2.0},
    "C_eta": {"value": 1000.0, "min": 1.0, "max": 20000.0, "prior": "log-uniform"},
    "sigma_dry": {"value": 0.1, "min": 0.0, "max": 3.0, "prior": "normal", "prior_mean": 0.0, "prior_sd": 1.0},
    "sigma_pair": {"value": 0.1, "min": 0.0, "max": 3.0, "prior": "normal", "prior_mean": 0.0, "prior_sd": 1.0},
    "e_n": {"value": 0.7, "vary": False},
}
DATASETS = [
    {"id": "dry", "discrepancy": "sigma_dry", "parameters": {"a0": "a0"}},
    {"id": "pair", "discrepancy": "sigma_pair", "parameters": {"C_eta": "C_eta"}},
]
VARYING = ["a0", "C_eta", "sigma_dry", "sigma_pair"]


def _results(sensitivity: pd.DataFrame | None = None, exact: pd.DataFrame | None = None) -> CalibrationResults:
    summary = {
        "name": "t",
        "varying": VARYING,
        "least_squares": {
            "best": {n: p["value"] for n, p in PARAMETERS.items()},
            "stderr": dict.fromkeys(VARYING, 0.1),
        },
        "datasets": {"dry": {"n_points_used": 12}, "pair": {"n_points_used": 3}},
    }
    return CalibrationResults(
        path=Path("."),
        summary=summary,
        config={"datasets": DATASETS, "parameters": PARAMETERS},
        points=pd.DataFrame(),
        posterior=None,
        credibility=None,
        ppc=None,
        samples=None,
        paper_method=None,
        identifiability=pd.DataFrame(
            {"parameter": VARYING, "verdict": ["identified", "identified", "identified", "bounded above"]}
        ),
        prior_sensitivity=sensitivity,
        exact_marginals=exact,
    )


def _sensitivity(shift_c_eta: float, shift_a0: float, mc: float = 0.1) -> pd.DataFrame:
    rows = []
    for changed, how, to in (("sigma_pair", "reshaped", "log-uniform [0.001, 3]"), ("C_eta", "widened", "x")):
        for par, shift in (("a0", shift_a0 if changed == "C_eta" else 0.0), ("C_eta", shift_c_eta)):
            rows.append(
                {
                    "changed_prior_of": changed,
                    "change": how,
                    "changed_prior": to,
                    "parameter": par,
                    "median": 1.0,
                    "hdi95": "[0.5, 1.5]",
                    "median_changed": 1.0 + shift,
                    "hdi95_changed": "[0.6, 1.6]",
                    "shift_in_sd": shift if changed == "sigma_pair" or par == "a0" else shift / 3,
                    "mc_error_in_sd": mc,
                    "converged": True,
                }
            )
    return pd.DataFrame(rows)


def test_the_parameter_table_states_each_prior_as_the_config_writes_it():
    table = param_table(_results()).set_index("parameter")["prior"]
    assert table["a0"] == "uniform on [0.001, 2]"
    assert table["C_eta"] == "log-uniform on [1, 20000]"
    assert table["sigma_dry"] == "half-normal, sd 1, on [0, 3]"
    assert "e_n" not in table.index  # held fixed: not a varying parameter of the run


def test_without_a_sensitivity_run_the_findings_name_the_scale_fitted_on_few_conditions_only():
    (line,) = prior_findings(_results())
    assert "sigma_pair (3 conditions of pair; bounded above)" in line
    assert "sigma_dry" not in line and "--prior-sensitivity" in line
    assert "Not computed for this run" in prior_sensitivity_html(_results())


def test_a_shift_beyond_twice_its_monte_carlo_error_is_a_prior_dependence_and_one_within_it_is_noise():
    lines = prior_findings(_results(_sensitivity(shift_c_eta=0.9, shift_a0=0.15)))
    c_eta = next(t for t in lines if t.startswith("C_eta"))
    a0 = next(t for t in lines if t.startswith("a0"))
    # the largest shift of C_eta's median is the one under sigma_pair's reshaped prior (0.9 sd > 2 x 0.1)
    assert "depends on the prior of sigma_pair" in c_eta and "+0.90 posterior sd" in c_eta
    assert "[0.6, 1.6] against [0.5, 1.5]" in c_eta
    # 0.15 sd is within twice the Monte Carlo error 0.1: noise, not prior dependence
    assert "no prior change tried (2) moved its median beyond twice the Monte Carlo error" in a0
    page = _html.unescape(prior_sensitivity_html(_results(_sensitivity(0.9, 0.15))))
    assert 'id="prior_sensitivity"' in page and "log-uniform [0.001, 3]" in page


def test_a_prior_sensitivity_file_without_its_columns_is_refused_naming_the_file(tmp_path):
    import json

    import yaml

    folder = tmp_path / "res"
    folder.mkdir()
    (folder / "summary.json").write_text(
        json.dumps(
            {
                "name": "t",
                "versions": {},
                "datasets": {},
                "varying": VARYING,
                "least_squares": {"best": dict.fromkeys(PARAMETERS, 0.1)},
            }
        )
    )
    (folder / "config.yaml").write_text(yaml.safe_dump({"datasets": DATASETS, "parameters": PARAMETERS}))
    pd.DataFrame({"dataset": ["dry"], "nu": [0.6], "shear_rate_star": [1e-3], "model": [0.1]}).to_csv(
        folder / "points.csv", index=False
    )
    _sensitivity(0.9, 0.1).to_csv(folder / "prior_sensitivity.csv", index=False)
    assert len(load_results(folder).prior_sensitivity) == 4  # read back whole
    _sensitivity(0.9, 0.1).drop(columns=["mc_error_in_sd"]).to_csv(folder / "prior_sensitivity.csv", index=False)
    with pytest.raises(ResultsError, match=r"prior_sensitivity\.csv: missing column\(s\) \['mc_error_in_sd'\]"):
        load_results(folder)


def test_an_exactly_measured_scale_prior_is_stated_with_its_numbers_and_not_warned_about_again():
    exact = pd.DataFrame(
        {
            "parameter": ["C_eta"] * 3,
            "scale": ["sigma_pair"] * 3,
            "scale_prior": ["half-normal, sd 1, on [0, 3]", "log-uniform on [0.001, 3]", "uniform on [0, 3]"],
            "config_prior": [True, False, False],
            "median": [690.0, 706.0, 690.0],
            "hdi95_low": [412.0, 606.0, 323.0],
            "hdi95_high": [1048.0, 796.0, 1323.0],
        }
    )
    (line,) = prior_findings(_results(exact=exact))
    assert line.startswith("C_eta: its interval's width is the prior's of sigma_pair, its median the data's")
    assert "[606, 796] with log-uniform on [0.001, 3] and [323, 1323] with uniform on [0, 3]" in line
    assert "medians within 2.3 %" in line  # 706 / 690
    assert "sigma_pair (3 conditions" not in line  # measured: not warned about again
