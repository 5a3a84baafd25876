"""The shipped data are what the committed campaigns give, and the build steps are declared so that
the order, the staleness and the checks follow from the declarations (``granmix pipeline``)."""

import json
import shutil
from pathlib import Path

import pytest

from granmix._errors import GranmixError
from granmix.pipeline import steps
from granmix.pipeline.closure import import_closure
from granmix.pipeline.compare import compare_dataset, json_differences

ROOT = Path(__file__).resolve().parents[1]


def test_every_shipped_dataset_rebuilds_from_the_campaigns_without_a_difference():
    diffs = steps.check_all_data(ROOT)
    assert not diffs, f"{len(diffs)} differences; run granmix pipeline run:\n" + "\n".join(diffs[:40])


def test_the_comparison_finds_a_changed_number_and_a_missing_row(tmp_path):
    src = ROOT / "granmix/data/datasets/granmix-dem-paired-ns2015-eta0.0043"
    a, b = tmp_path / "a", tmp_path / "b"
    shutil.copytree(src, a)
    shutil.copytree(src, b)
    assert compare_dataset(a, b) == []
    meta = json.loads((b / "metadata.json").read_text())
    meta["material"]["nu_c"] = 0.5
    (b / "metadata.json").write_text(json.dumps(meta))
    lines = (b / "data.csv").read_text().splitlines()
    (b / "data.csv").write_text("\n".join(lines[:-1]) + "\n")
    diffs = compare_dataset(a, b)
    assert any("material" in d for d in diffs) and any("rows" in d for d in diffs)


def test_every_shipped_built_dataset_names_the_step_that_made_it():
    names = {s.name for s in steps.STEPS}
    for meta_path in sorted((ROOT / "granmix/data/datasets").glob("*/metadata.json")):
        meta = json.loads(meta_path.read_text())
        if meta["kind"] in ("simulated", "tabulated", "published-law") or meta.get("empty"):
            made_by = meta.get("provenance", {}).get("made_by", "")
            assert made_by.startswith("granmix pipeline run --step "), meta_path.parent.name
            assert made_by.split()[4] in names, (meta_path.parent.name, made_by)


def test_the_shipped_seed_factors_are_what_the_shipped_datasets_give():
    from granmix.pipeline.build.seed_scale import seed_scale_document

    diffs: list[str] = []
    shipped = json.loads((ROOT / "granmix/data/dem_seed_scale.json").read_text())
    json_differences(json.loads(json.dumps(seed_scale_document())), shipped, "dem_seed_scale.json", diffs)
    assert not diffs, "run granmix pipeline run:\n" + "\n".join(diffs[:20])


def test_each_step_comes_after_every_step_whose_outputs_it_reads_and_none_reads_its_own():
    order = [s.name for s in steps.ordered(ROOT)]
    by_name = {s.name: s for s in steps.STEPS}
    for i, name in enumerate(order):
        for earlier in order[i + 1 :]:  # no later step writes what this one reads
            assert not steps._reads(by_name[name], by_name[earlier], ROOT), (name, earlier)
        assert not steps._reads(by_name[name], by_name[name], ROOT), name
    # the data the derived steps read are built first
    assert order.index("seed-scale") > max(order.index(n) for n in steps.DATA_STEPS)
    assert order.index("laws-fit") > order.index("seed-scale")
    assert order[-1] == "readme"


def test_a_step_that_reads_its_own_outputs_is_refused(monkeypatch):
    dry = next(s for s in steps.STEPS if s.name == "dry")
    looped = steps.Step("loop", "", (), dry.outputs, dry.outputs, dry.run, dry.check)
    monkeypatch.setattr(steps, "STEPS", (looped,))
    with pytest.raises(GranmixError, match="loop reads its own outputs"):
        steps.ordered(ROOT)


def test_a_steps_code_inputs_include_the_modules_it_reaches_through_others():
    """The readme step runs ``granmix run``: the modules the issue found missing from its hand-listed
    inputs are in its computed closure, and a module only a lazy (in-function) import reaches is too."""
    readme = next(s for s in steps.STEPS if s.name == "readme")
    files = {str(p.relative_to(ROOT)) for p in readme.input_files(ROOT)}
    for module in ("granmix/analysis/suspension.py", "granmix/analysis/viscous_map.py", "granmix/data/laws.py"):
        assert module in files, module
    # model/pressure.py is imported only inside cli functions
    assert ROOT / "granmix/model/pressure.py" in import_closure(["granmix.cli.entry"])
    # and a data step's closure does not drag in the report
    tab = next(s for s in steps.STEPS if s.name == "tabulated")
    assert not any(str(p).startswith(str(ROOT / "granmix/reports")) for p in tab.input_files(ROOT))


def test_changing_a_module_a_step_imports_makes_it_stale_and_an_unrelated_file_does_not(tmp_path, monkeypatch):
    tab = next(s for s in steps.STEPS if s.name == "tabulated")
    before = tab.inputs_hash(ROOT)
    # an input file of the step, changed in a copy of the checkout's data, changes the hash
    root = tmp_path / "root"
    src = ROOT / "granmix/data/datasets/chialvo-sundaresan-2013-mu0-e0.7/source"
    dst = root / "granmix/data/datasets/chialvo-sundaresan-2013-mu0-e0.7/source"
    shutil.copytree(src, dst)
    copy = tab.inputs_hash(root)
    f = next(p for p in dst.iterdir() if p.is_file())
    f.write_bytes(f.read_bytes() + b"\n")
    assert tab.inputs_hash(root) != copy
    (root / "unrelated.txt").write_text("x")
    changed = tab.inputs_hash(root)
    (root / "unrelated.txt").write_text("y")
    assert tab.inputs_hash(root) == changed
    assert before == tab.inputs_hash(ROOT)


def test_the_pipeline_outside_a_checkout_says_so_in_one_line(tmp_path):
    with pytest.raises(GranmixError, match="not a granmix source checkout"):
        steps.run(root=tmp_path)


def test_the_readme_step_never_replaces_a_folder_granmix_did_not_write(tmp_path):
    from granmix._atomic import OutputExistsError

    folder = tmp_path / "run"
    folder.mkdir()
    (folder / "mine.txt").write_text("a user's file")
    results = tmp_path / "results"
    results.mkdir()
    (results / "summary.json").write_text("{}")
    with pytest.raises(OutputExistsError):
        steps.store_run_products({"results": str(results), "summary": []}, tmp_path, folder)
    assert (folder / "mine.txt").read_text() == "a user's file"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results", "run"]  # no temporary folder left
