"""A dataset run at several liquids keeps each row's ``eta0_star`` in a column: ``ID[eta0_star=V]``
selects one liquid's rows, the old one-liquid ids resolve to them, and nothing reads the column's
rows as one liquid."""

import json
import warnings

import numpy as np
import pandas as pd
import pytest

import granmix.data as gd
from granmix.data.dataset import DatasetError, write_dataset
from granmix.data.registry import UnknownDatasetError, aliases, expand_ids

MERGED = "granmix-dem-viscous-ns2015"


def test_the_rows_at_one_liquid_carry_that_liquid_and_only_their_rows():
    whole = gd.load(MERGED)
    values = whole.eta0_star_values
    assert len(values) > 20 and values == sorted(values)
    part = gd.load(f"{MERGED}[eta0_star={values[3]:g}]")
    assert part.material.eta0_star == pytest.approx(values[3], rel=1e-12)
    assert np.allclose(part.table["eta0_star"], values[3]) and 0 < len(part.table) < len(whole.table)
    # the parts hold every row once
    assert sum(len(p.table) for p in whole.by_liquid()) == len(whole.table)


def test_a_liquid_the_dataset_was_not_run_at_is_refused_naming_the_values_there_are():
    with pytest.raises(DatasetError, match=r"no rows at eta0_star = 0\.123 \(its values: 4e-05, "):
        gd.load(f"{MERGED}[eta0_star=0.123]")
    with pytest.raises(UnknownDatasetError, match="is not a number"):
        gd.load(f"{MERGED}[eta0_star=abc]")


def test_each_old_one_liquid_id_resolves_to_its_rows_with_a_warning_and_the_same_points():
    old = sorted(aliases())
    assert sum(o.startswith("granmix-dem-viscous-ns2015-eta") for o in old) == 28
    with pytest.warns(FutureWarning, match="is now 'granmix-dem-viscous-ns2015\\[eta0_star=0.0001\\]'"):
        ds = gd.load("granmix-dem-viscous-ns2015-eta0.0001")
    assert ds.material.eta0_star == pytest.approx(1e-4)
    # every old id's rows together are the merged table, each row once
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        n = sum(len(gd.load(i).table) for i in old if i.startswith("granmix-dem-viscous-"))
    assert n == len(gd.load(MERGED).table)
    with pytest.warns(FutureWarning, match="matches 28 old id"):
        parts = expand_ids(["granmix-dem-viscous-ns2015-*"])
    assert len(parts) == 28 and all(p.startswith(f"{MERGED}[eta0_star=") for p in parts)


def test_the_suspension_frame_of_the_merged_dataset_gives_each_row_its_own_stokes_number():
    """St = gammadot* / eta0* and eta_r = tau* / (eta0* gammadot*) with the row's own eta0* (the
    definitions), not one liquid for all."""
    from granmix.analysis.suspension import suspension_frame

    whole = gd.load(MERGED)
    f = suspension_frame([whole]).sort_values(["eta0_star", "nu", "shear_rate_star"]).reset_index(drop=True)
    t = whole.table.sort_values(["eta0_star", "nu", "shear_rate_star"]).reset_index(drop=True)
    np.testing.assert_allclose(f["St"], t["shear_rate_star"] / t["eta0_star"], rtol=1e-12)
    np.testing.assert_allclose(f["eta_r"], t["tau_star"] / (t["eta0_star"] * t["shear_rate_star"]), rtol=1e-12)


def test_seeds_of_one_condition_are_rows_of_one_liquid():
    """Two rows at the same (nu, gammadot*) but at different liquids are not two seeds of one state."""
    from granmix.analysis.seeds import seed_scatter

    t = pd.DataFrame(
        {
            "nu": [0.5] * 4,
            "shear_rate_star": [1e-3] * 4,
            "eta0_star": [1e-4, 1e-4, 2e-4, 2e-4],
            "seed": [1, 2, 1, 2],
            "tau_star": [1.0, 1.0, 2.0, 2.0],
            "tau_star_sem": [0.1] * 4,
            "sem_method": ["acf"] * 4,
            "flags": [""] * 4,
        }
    )
    res = seed_scatter(t, quantities=("tau_star",))
    # two conditions, each with two equal seeds: chi2 = 0; pooled as one they would give chi2 = 200
    assert res["tau_star"]["conditions"] == 2 and res["tau_star"]["chi2"] == pytest.approx(0.0)


def test_a_calibration_term_refuses_a_dataset_of_several_liquids_and_takes_one_by_its_selector():
    from granmix.fitting.config import ConfigError, problem_from_config

    cfg = {
        "datasets": [{"id": MERGED, "parameters": {"C_eta": "C_eta"}, "discrepancy": "s"}],
        "parameters": {"C_eta": {"value": 200, "min": 1, "max": 1e4}, "s": {"value": 0.1, "min": 1e-3, "max": 1}},
    }
    with pytest.raises(ConfigError, match=r"was run at 28 liquids .* list 'granmix-dem-viscous-ns2015\[eta0_star=V\]'"):
        problem_from_config(cfg).prepare()
    cfg["datasets"][0]["id"] = f"{MERGED}[eta0_star=0.0001]"
    prob = problem_from_config(cfg).prepare()
    assert prob.terms[0].material.eta0_star == pytest.approx(1e-4)


def test_a_dataset_that_states_its_liquid_twice_is_refused_naming_the_file(tmp_path):
    meta = json.loads((gd.registry.find(MERGED) / "metadata.json").read_text())
    meta["id"] = "twice"
    meta["material"] = dict(meta["material"], eta0=1e-4)
    meta.pop("viscous_map", None)
    table = gd.load(MERGED).table
    with pytest.raises(DatasetError, match=r"twice/metadata.json: the liquid's viscosity is given twice"):
        write_dataset(tmp_path / "twice", meta, table)
    assert not (tmp_path / "twice").exists()
