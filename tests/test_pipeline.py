"""The shipped datasets are what the committed campaigns give (``python scripts/pipeline.py --check``)."""

import importlib.util
import json
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _pipeline():
    spec = importlib.util.spec_from_file_location("pipeline", ROOT / "scripts" / "pipeline.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_every_shipped_dataset_rebuilds_from_the_campaigns_without_a_difference():
    diffs = _pipeline().check()
    assert not diffs, f"{len(diffs)} differences; run python scripts/pipeline.py:\n" + "\n".join(diffs[:40])


def test_the_comparison_finds_a_changed_number_and_a_missing_row(tmp_path):
    pipe = _pipeline()
    src = ROOT / "granmix/data/datasets/granmix-dem-paired-ns2015-eta0.0043"
    a, b = tmp_path / "a", tmp_path / "b"
    shutil.copytree(src, a)
    shutil.copytree(src, b)
    assert pipe.compare_dataset(a, b) == []
    meta = json.loads((b / "metadata.json").read_text())
    meta["material"]["nu_c"] = 0.5
    (b / "metadata.json").write_text(json.dumps(meta))
    lines = (b / "data.csv").read_text().splitlines()
    (b / "data.csv").write_text("\n".join(lines[:-1]) + "\n")
    diffs = pipe.compare_dataset(a, b)
    assert any("material" in d for d in diffs) and any("rows" in d for d in diffs)


def test_every_shipped_simulated_dataset_says_which_command_made_it():
    for meta_path in sorted((ROOT / "granmix/data/datasets").glob("*/metadata.json")):
        meta = json.loads(meta_path.read_text())
        if meta["kind"] in ("simulated", "tabulated", "published-law") or meta.get("empty"):
            made_by = meta.get("provenance", {}).get("made_by", "")
            assert made_by.startswith("python scripts/pipeline.py --step"), meta_path.parent.name


def test_the_shipped_seed_factors_are_what_the_shipped_datasets_give():
    spec = importlib.util.spec_from_file_location("build_seed_scale", ROOT / "scripts" / "build_seed_scale.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    diffs: list[str] = []
    shipped = json.loads((ROOT / "granmix/data/dem_seed_scale.json").read_text())
    _pipeline()._close(json.loads(json.dumps(mod.seed_scale_document())), shipped, "dem_seed_scale.json", diffs)
    assert not diffs, "run python scripts/pipeline.py:\n" + "\n".join(diffs[:20])
