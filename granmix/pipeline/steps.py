"""One road from the campaigns to every shipped number: the declared build steps (``granmix pipeline``).

=============  ======================================================================================
``tabulated``  the Chialvo & Sundaresan (2013) tables, from the copies the datasets keep in ``source/``
``laws``       the published-law dataset (Boyer et al. 2011) and the empty digitised slots
``boyer``      Boyer et al. (2011) Fig. 3(b), 51 points digitised by a third party, from their kept copy
``dry``        ``granmix-dem-dry`` and ``granmix-dem-lubricated`` from their campaigns (drift flags)
``friction``   the friction series ``granmix-dem-dry-mu*`` and the ``friction`` config
``suspension`` the saturated reference, its paired runs and acceptance checks
``ceta``       the ``C_eta`` campaigns: the eq (40) runs at the paper's ``eta0*``, checks, pairs, slope
``viscous``    the viscous map (``granmix-dem-viscous-*``): ``eta_v``, ``alpha`` per ``nu``, softness test
``seed-scale`` the seed-to-seed factors of the DEM errors, ``granmix/data/dem_seed_scale.json``
``laws-fit``   calibrates the ``friction`` config and ships ``granmix/data/friction_laws.json``
``docs``       the generated blocks of ``docs/dem.md`` (:mod:`granmix.reports.readings`)
``readme``     the README's result blocks, ``docs/run/`` (the products they read) and the figures
               ``docs/`` shows, from one ``granmix run`` on the shipped data; and the benchmark sentences
=============  ======================================================================================

Each :class:`Step` declares its data inputs and its outputs (globs under the checkout) and the
modules it runs. Its code inputs are those modules' import closure
(:func:`granmix.pipeline.closure.import_closure`), computed, not listed. The order is derived: a
step runs after every step whose outputs it reads. A step runs when the content hash of its inputs
differs from what ``.pipeline-stamps.json`` recorded when it last ran (or with ``--force``).
``check`` rebuilds a step into a temporary place and compares it with what is committed.

Why not Make or doit: Make decides by timestamps, which a clone resets. doit compares checksums
of declared file dependencies, as the stamps here do, and could hold these declarations; but a
step's code inputs are computed (the import closure), its check is a function of its own (a
rebuild compared to a tolerance), and doit would be one more dependency of a package whose users
never run the pipeline, for what is here about fifty lines.
"""

from __future__ import annotations

import fnmatch
import hashlib
import importlib
import json
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from granmix import products
from granmix._atomic import replace_folder, temporary_sibling, write_text_atomic
from granmix._errors import GranmixError
from granmix._repository import ROOT, require_checkout
from granmix.pipeline.blocks import read_block, replace_block
from granmix.pipeline.closure import import_closure
from granmix.pipeline.compare import compare_dataset, json_differences, same_within_sampling_error

DATASETS = "granmix/data/datasets"
STAMPS = ".pipeline-stamps.json"


@dataclass(frozen=True)
class Step:
    """A build step: what it reads, what it writes, and the code that does it.

    Parameters
    ----------
    name : str
        The step's name (``granmix pipeline run --step NAME``).
    doc : str
        What it builds, in one line.
    modules : tuple of str
        The modules it runs; their import closure is part of its inputs.
    inputs : tuple of str
        Globs (under the checkout) of the data files it reads.
    outputs : tuple of str
        Globs of the files it writes. A step never reads its own outputs.
    run : callable
        ``run(root)`` writes the outputs into the checkout at ``root``.
    check : callable
        ``check(root)`` rebuilds the outputs somewhere temporary and returns the differences from
        the committed ones (an empty list: the checkout is what its inputs give).
    """

    name: str
    doc: str
    modules: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    run: Callable[[Path], None] = field(repr=False)
    check: Callable[[Path], list[str]] = field(repr=False)

    def input_files(self, root: Path = ROOT) -> list[Path]:
        """Every file the step reads: its data inputs and the source of the modules it runs."""
        files = {p for g in self.inputs for p in root.glob(g) if p.is_file()}
        files |= import_closure(self.modules)
        return sorted(files)

    def output_files(self, root: Path = ROOT) -> list[Path]:
        """The files the step's outputs name that exist now."""
        return sorted({p for g in self.outputs for p in root.glob(g) if p.is_file()})

    def inputs_hash(self, root: Path = ROOT) -> str:
        """Content hash of the step's inputs (file names relative to the package's checkout, and bytes)."""
        h = hashlib.sha256()
        for p in self.input_files(root):
            try:
                name = p.relative_to(root)
            except ValueError:  # a module of the package installed elsewhere than ``root``
                name = p.relative_to(ROOT)
            h.update(str(name).encode())
            h.update(p.read_bytes())
        return h.hexdigest()[:16]


# --- the data steps: each runs a module of granmix.pipeline.build ----------------------------------


def _build(module: str) -> Callable[[list[str]], int]:
    return importlib.import_module(f"granmix.pipeline.build.{module}").main


#: data step -> its side files: the builder's flag for each, its name in the check's side folder, and
#: the committed file it is compared with
_SIDE_FILES: dict[str, list[tuple[str, str, str]]] = {
    "friction": [("--config-out", "friction.yaml", "granmix/fitting/configs/friction.yaml")],
    "suspension": [("--acceptance-out", products.SUSPENSION_ACCEPTANCE.name, "campaigns/suspension/acceptance.json")],
    "ceta": [("--checks-out", products.C_ETA_CHECKS.name, "campaigns/ceta/checks.json")],
    "viscous": [("--map-out", products.VISCOUS_MAP.name, "campaigns/viscous/map.json")],
}


def _data_argv(step: str, out: Path, side: Path | None) -> list[str]:
    argv = ["--out", str(out)]
    if side is not None:
        for flag, name, _ in _SIDE_FILES.get(step, []):
            argv += [flag, str(side / name)]
    return argv


def _side_differences(side: Path, root: Path, steps: list[str]) -> list[str]:
    return [
        f"{committed}: differs from its rebuild"
        for step in steps
        for _, name, committed in _SIDE_FILES.get(step, [])
        if (side / step / name).read_text() != (root / committed).read_text()
    ]


def _data_run(step: str) -> Callable[[Path], None]:
    def run(root: Path) -> None:
        _build(step)(_data_argv(step, root / DATASETS, None))

    return run


def _rebuild_all_data(root: Path, tmp: Path) -> tuple[Path, Path]:
    """Every data step rebuilt, in order, into one folder (later steps read earlier steps' datasets)."""
    out, side = tmp / "datasets", tmp / "side"
    out.mkdir()
    side.mkdir()
    for s in ordered(root):
        if s.name in DATA_STEPS:
            (side / s.name).mkdir()
            _build(s.name)(_data_argv(s.name, out, side / s.name))
    return out, side


def _data_check(step: str) -> Callable[[Path], list[str]]:
    def check(root: Path) -> list[str]:
        with tempfile.TemporaryDirectory() as tmp:
            out, side = _rebuild_all_data(root, Path(tmp))
            built = _step(step).outputs
            diffs: list[str] = []
            for d in sorted(p for p in out.iterdir() if p.is_dir() and not p.name.startswith(".")):
                rel = f"{DATASETS}/{d.name}/metadata.json"
                if any(fnmatch.fnmatch(rel, g) for g in built):
                    diffs += compare_dataset(d, root / DATASETS / d.name)
            return diffs + _side_differences(side, root, [step])

    return check


def check_all_data(root: Path = ROOT) -> list[str]:
    """Every data step rebuilt once into a temporary folder: the differences from the committed data."""
    diffs: list[str] = []
    with tempfile.TemporaryDirectory() as tmp:
        out, side = _rebuild_all_data(root, Path(tmp))
        rebuilt = sorted(p for p in out.iterdir() if p.is_dir() and not p.name.startswith("."))
        for d in rebuilt:
            diffs += compare_dataset(d, root / DATASETS / d.name)
        # a shipped dataset that says a step made it, which no step makes any more: left behind
        for meta in sorted((root / DATASETS).glob("*/metadata.json")):
            made_by = (json.loads(meta.read_text()).get("provenance") or {}).get("made_by", "")
            if made_by.startswith("granmix pipeline run") and meta.parent.name not in {d.name for d in rebuilt}:
                diffs.append(f"{DATASETS}/{meta.parent.name}: shipped, but no step builds it")
        diffs += _side_differences(side, root, list(_SIDE_FILES))
    return diffs


# --- the derived steps ------------------------------------------------------------------------------


def _seed_scale_run(root: Path) -> None:
    if _build("seed_scale")(["--out", str(root / "granmix/data/dem_seed_scale.json")]) != 0:
        raise GranmixError("seed-scale: the datasets disagree on the seed factor (see above)")


def _seed_scale_check(root: Path) -> list[str]:
    from granmix.pipeline.build.seed_scale import seed_scale_document

    shipped = json.loads((root / "granmix/data/dem_seed_scale.json").read_text())
    diffs: list[str] = []
    json_differences(json.loads(json.dumps(seed_scale_document())), shipped, "granmix/data/dem_seed_scale.json", diffs)
    return diffs


def _fit_friction_laws(out: Path) -> None:
    """Calibrate the ``friction`` config into a temporary folder and write its laws to ``out``."""
    with tempfile.TemporaryDirectory() as tmp:
        res = Path(tmp) / "friction-results"
        subprocess.run(
            [sys.executable, "-m", "granmix", "--quiet", "calibrate", "friction", "--out", str(res)], check=True
        )
        _build("friction_laws")([str(res), "--out", str(out)])


def _laws_fit_run(root: Path) -> None:
    _fit_friction_laws(products.FRICTION_LAWS.path(root / "granmix/data"))


#: the friction laws come from a sampled posterior: another machine's chain moves them by its
#: Monte Carlo error, a few tenths of a percent of a fitted constant
LAWS_FIT_TOLERANCE = 0.02


def _laws_fit_check(root: Path) -> list[str]:
    with tempfile.TemporaryDirectory() as tmp:
        _fit_friction_laws(products.FRICTION_LAWS.path(Path(tmp)))
        new = json.loads(products.FRICTION_LAWS.path(Path(tmp)).read_text())
    old = json.loads(products.FRICTION_LAWS.path(root / "granmix/data").read_text())
    diffs: list[str] = []
    json_differences(new, old, "granmix/data/friction_laws.json", diffs, rel=LAWS_FIT_TOLERANCE)
    return diffs


#: the old dataset ids, written whole by the aliases step
ALIASES = "granmix/data/aliases.json"


def _aliases_run(root: Path) -> None:
    _build("aliases")(["--out", str(root / ALIASES)])


def _aliases_check(root: Path) -> list[str]:
    from granmix.pipeline.build.aliases import aliases_document

    committed = json.loads((root / ALIASES).read_text()) if (root / ALIASES).exists() else None
    return [] if committed == aliases_document(root) else [f"{ALIASES}: not what the campaigns' plans give"]


def _config_reference_run(root: Path) -> None:
    from granmix.fitting.config_schema import reference_markdown

    write_text_atomic(root / CONFIG_REFERENCE, reference_markdown())


def _config_reference_check(root: Path) -> list[str]:
    from granmix.fitting.config_schema import reference_markdown

    path = root / CONFIG_REFERENCE
    if not path.exists() or path.read_text() != reference_markdown():
        return [f"{CONFIG_REFERENCE}: not what granmix.fitting.config_schema declares"]
    return []


#: the config reference, written whole from the declarations
CONFIG_REFERENCE = "docs/config.md"

#: the reading modules that write blocks of ``docs/dem.md``, in the order they are written
DOCS_READINGS = (
    "friction",
    "suspension",
    "c_eta",
    "viscous",
    "reruns",
    "priors",
    "lubricated",
    "lubrication_fix",
)


def _docs_blocks() -> dict[str, str]:
    blocks: dict[str, str] = {}
    for name in DOCS_READINGS:
        module = importlib.import_module(f"granmix.reports.readings.{name}")
        blocks |= {block: make() for block, make in module.DOCS_BLOCKS.items()}
    return blocks


def _docs_run(root: Path) -> None:
    for block, text in _docs_blocks().items():
        replace_block(root / "docs/dem.md", block, text)


def _docs_check(root: Path) -> list[str]:
    doc = root / "docs/dem.md"
    return [
        f"docs/dem.md: block {block} differs from what the shipped data give"
        for block, text in _docs_blocks().items()
        if read_block(doc, block) != text.strip()
    ]


#: where the readme step keeps the products of its run that the README's blocks read
RUN_PRODUCTS = "docs/run"
#: the results files of the run the README reads (beside ``run.json``, what ``granmix run --json`` printed)
RUN_RESULT_FILES = (products.SUMMARY.name, products.IDENTIFIABILITY.name, products.C_ETA_EQ40_DECOMPOSITION.name)
#: the report files of the run it reads
RUN_REPORT_FILES = (products.BOYER_FRAME_SCORES.name,)
#: report figure -> its copy in ``docs/`` that the README shows
README_FIGURES = {
    "flow_curves_granmix-dem-dry.png": "flow_curves_dry.png",
    "suspension_acceptance.png": "suspension_acceptance.png",
    "paired_differences.png": "paired_differences.png",
    "c_eta_estimators.png": "c_eta_estimators.png",
}


def main_job(out: Path) -> dict:
    """``granmix run --json`` on the shipped data into ``out``: what it printed."""
    proc = subprocess.run(
        [sys.executable, "-m", "granmix", "--quiet", "run", "--out", str(out), "--json"],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(proc.stdout)


def store_run_products(doc: dict, out: Path, folder: Path) -> None:
    """Copy what the README's blocks read of one run (``doc`` printed, ``out`` written) into ``folder``:
    ``run.json`` with its results folder renamed ``results``, and the files it names. Written into a
    sibling first and swapped in (:func:`granmix._atomic.replace_folder`), so a killed step leaves the
    old folder or the new, whole, and a folder granmix did not write there is never replaced.
    """
    tmp = temporary_sibling(folder)
    (tmp / "results").mkdir()
    results = Path(doc["results"])
    for name in RUN_RESULT_FILES:
        if (results / name).exists():
            shutil.copy(results / name, tmp / "results" / name)
    for name in RUN_REPORT_FILES:
        if (out / name).exists():
            shutil.copy(out / name, tmp / name)
    stored = dict(doc, results="results")
    (tmp / products.RUN_RECORD.name).write_text(json.dumps(stored, indent=1, sort_keys=True) + "\n")
    try:
        replace_folder(tmp, folder, kind="readme run")
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def readme_blocks_from_products(folder: Path) -> dict[str, str]:
    """The README's blocks as the stored products of its run in ``folder`` give them (and the benchmark records)."""
    from granmix.reports.readings.benchmarks import README_BLOCKS
    from granmix.reports.readings.readme import readme_blocks

    doc = json.loads((folder / products.RUN_RECORD.name).read_text())
    doc["results"] = str(folder / doc["results"])
    return readme_blocks(doc, folder) | {block: make() for block, make in README_BLOCKS.items()}


def _readme_run(root: Path) -> None:
    folder = root / RUN_PRODUCTS
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "rep"
        doc = main_job(out)
        store_run_products(doc, out, folder)
        for src, dst in README_FIGURES.items():
            if (out / "figures" / src).exists():
                shutil.copy(out / "figures" / src, root / "docs" / dst)
    for block, text in readme_blocks_from_products(folder).items():
        replace_block(root / "README.md", block, text)
    print(f"README.md: the run's blocks written from {RUN_PRODUCTS}; figures copied to docs/")


def readme_differences(root: Path = ROOT) -> list[str]:
    """Where the README's blocks are not what the stored products of its run give (exact: no sampling)."""
    readme = root / "README.md"
    return [
        f"README.md: block {block} is not what {RUN_PRODUCTS} gives"
        for block, text in readme_blocks_from_products(root / RUN_PRODUCTS).items()
        if read_block(readme, block) != text.strip()
    ]


def run_differences(doc: dict, root: Path = ROOT) -> list[str]:
    """Where a new run (``doc``, what ``granmix run --json`` printed) says other than the stored one,
    beyond a chain's Monte Carlo error (:func:`granmix.pipeline.compare.same_within_sampling_error`).
    """
    stored = json.loads((root / RUN_PRODUCTS / products.RUN_RECORD.name).read_text())["summary"]
    if len(stored) != len(doc["summary"]):
        return [f"{RUN_PRODUCTS}/run.json: {len(stored)} summary lines stored, the run printed {len(doc['summary'])}"]
    return [
        f"{RUN_PRODUCTS}/run.json: {said!r} stored, {ran!r} run"
        for said, ran in zip(stored, doc["summary"])
        if not same_within_sampling_error(said, ran)
    ]


def _readme_check(root: Path) -> list[str]:
    with tempfile.TemporaryDirectory() as tmp:
        doc = main_job(Path(tmp) / "rep")
    return readme_differences(root) + run_differences(doc, root)


# --- the declarations --------------------------------------------------------------------------------

#: the data steps, each run by the module of its name under granmix.pipeline.build
DATA_STEPS = ("tabulated", "laws", "boyer", "dry", "friction", "suspension", "ceta", "viscous")


def _campaigns(*names: str) -> tuple[str, ...]:
    return tuple(g for n in names for g in (f"campaigns/{n}/campaign.json", f"campaigns/{n}/points/*.json"))


def _data(name: str, doc: str, inputs: tuple[str, ...], outputs: tuple[str, ...]) -> Step:
    return Step(
        name,
        doc,
        (f"granmix.pipeline.build.{name}",),
        inputs,
        outputs,
        _data_run(name),
        _data_check(name),
    )


def _dataset_files(*patterns: str) -> tuple[str, ...]:
    return tuple(f"{DATASETS}/{p}/{f}" for p in patterns for f in ("metadata.json", "data.csv"))


STEPS: tuple[Step, ...] = (
    _data(
        "tabulated",
        "the Chialvo & Sundaresan (2013) tables, from their kept copies",
        (f"{DATASETS}/chialvo-sundaresan-2013-*/source/*",),
        _dataset_files("chialvo-sundaresan-2013-*"),
    ),
    _data(
        "laws",
        "the published-law dataset (Boyer et al. 2011) and the empty digitised slots",
        (),
        _dataset_files("boyer-2011-law", "chialvo-2012-*", "ness-sun-2015-*", "fall-2010-*"),
    ),
    _data(
        "boyer",
        "Boyer et al. (2011) Fig. 3(b), digitised by a third party, from its kept copy",
        (f"{DATASETS}/boyer-2011-fig3b/source/*",),
        _dataset_files("boyer-2011-fig3b"),
    ),
    _data(
        "dry",
        "granmix-dem-dry and granmix-dem-lubricated from their campaigns (drift flags)",
        _campaigns("dry", "lubricated", "dry-v6", "lubricated-v6")
        + ("campaigns/dry/kept.json", "campaigns/lubricated/kept.json"),
        _dataset_files("granmix-dem-dry", "granmix-dem-lubricated"),
    ),
    _data(
        "friction",
        "the friction series granmix-dem-dry-mu* and the friction config",
        _campaigns("friction", "friction-v6"),
        _dataset_files("granmix-dem-dry-mu*") + ("granmix/fitting/configs/friction.yaml",),
    ),
    _data(
        "suspension",
        "the saturated reference, its paired runs and acceptance checks",
        _campaigns("suspension", "suspension-v6"),
        _dataset_files(
            "granmix-dem-bidisperse-dry",
            "granmix-dem-ns2015*",
            "granmix-dem-paired-*",
        )
        + ("campaigns/suspension/acceptance.json",),
    ),
    _data(
        "ceta",
        "the C_eta campaigns: eq (40) runs at the paper's eta0*, checks, pairs, the slope campaign",
        _campaigns("ceta", "ceta-slope", "suspension", "suspension-v6"),
        _dataset_files("granmix-dem-ceta-*", "granmix-dem-eq40-*") + ("campaigns/ceta/checks.json",),
    ),
    _data(
        "viscous",
        "the viscous map: eta_v and alpha per nu, and the softness test",
        _campaigns("viscous") + _dataset_files("granmix-dem-bidisperse-dry"),
        _dataset_files("granmix-dem-viscous-*") + ("campaigns/viscous/map.json",),
    ),
    Step(
        "aliases",
        "the old one-liquid dataset ids and the rows that replaced them (granmix/data/aliases.json)",
        ("granmix.pipeline.build.aliases",),
        ("campaigns/viscous/campaign.json", "campaigns/ceta/campaign.json"),
        (ALIASES,),
        _aliases_run,
        _aliases_check,
    ),
    Step(
        "seed-scale",
        "the seed-to-seed factors of the DEM errors",
        ("granmix.pipeline.build.seed_scale",),
        (f"{DATASETS}/granmix-dem-*/data.csv",),
        ("granmix/data/dem_seed_scale.json",),
        _seed_scale_run,
        _seed_scale_check,
    ),
    Step(
        "laws-fit",
        "calibrates the friction config and ships the friction laws",
        ("granmix.pipeline.build.friction_laws", "granmix.cli"),
        (
            "granmix/data/dem_seed_scale.json",
            f"{DATASETS}/granmix-dem-dry*/data.csv",
            f"{DATASETS}/granmix-dem-dry*/metadata.json",
            "granmix/fitting/configs/friction.yaml",
        ),
        ("granmix/data/friction_laws.json",),
        _laws_fit_run,
        _laws_fit_check,
    ),
    Step(
        "config-reference",
        "docs/config.md, every config key with its type, default and unit",
        ("granmix.fitting.config_schema",),
        (),
        (CONFIG_REFERENCE,),
        _config_reference_run,
        _config_reference_check,
    ),
    Step(
        "docs",
        "the generated blocks of docs/dem.md",
        ("granmix.pipeline.steps",) + tuple(f"granmix.reports.readings.{m}" for m in DOCS_READINGS),
        (
            "granmix/data/dem_seed_scale.json",
            "granmix/data/friction_laws.json",
            f"{DATASETS}/*/metadata.json",
            f"{DATASETS}/*/data.csv",
            "granmix/fitting/configs/*.yaml",
            "campaigns/*/campaign.json",
            "campaigns/*/points/*.json",
            "campaigns/*/checks.json",
            "campaigns/checks/*.json",
        ),
        ("docs/dem.md",),
        _docs_run,
        _docs_check,
    ),
    Step(
        "readme",
        "the README's run blocks and docs/run/, from one granmix run; the benchmark sentences",
        (
            "granmix.cli",
            "granmix.pipeline.steps",
            "granmix.reports.readings.readme",
            "granmix.reports.readings.benchmarks",
        ),
        (
            "granmix/data/dem_seed_scale.json",
            "granmix/data/friction_laws.json",
            f"{DATASETS}/*/metadata.json",
            f"{DATASETS}/*/data.csv",
            "granmix/fitting/configs/*.yaml",
            "campaigns/ceta/checks.json",
            "benchmarks/results/*.json",
        ),
        ("README.md", f"{RUN_PRODUCTS}/*", f"{RUN_PRODUCTS}/results/*")
        + tuple(f"docs/{d}" for d in README_FIGURES.values()),
        _readme_run,
        _readme_check,
    ),
)


def _step(name: str) -> Step:
    for s in STEPS:
        if s.name == name:
            return s
    raise GranmixError(f"no pipeline step {name!r}; the steps are {', '.join(s.name for s in STEPS)}")


def _reads(after: Step, before: Step, root: Path) -> bool:
    """Whether ``after`` reads a file ``before`` writes (the globs matched against each other's files)."""
    written = {str(p.relative_to(root)) for p in before.output_files(root)}
    return any(fnmatch.fnmatch(f, g) for f in written for g in after.inputs)


def ordered(root: Path = ROOT) -> list[Step]:
    """The steps in an order where each comes after every step whose outputs it reads; among steps free
    to go, the order of declaration. A cycle, or a step that reads its own outputs, is an error.
    """
    for s in STEPS:
        if _reads(s, s, root):
            raise GranmixError(f"pipeline step {s.name} reads its own outputs")
    needs = {s.name: {t.name for t in STEPS if t is not s and _reads(s, t, root)} for s in STEPS}
    done: list[Step] = []
    while len(done) < len(STEPS):
        ready = [s for s in STEPS if s not in done and needs[s.name] <= {d.name for d in done}]
        if not ready:
            left = [s.name for s in STEPS if s not in done]
            raise GranmixError(f"pipeline steps {', '.join(left)} read each other's outputs (a cycle)")
        done.append(ready[0])
    return done


def stamps(root: Path = ROOT) -> dict[str, str]:
    """The inputs hash each step had when it last ran."""
    path = root / STAMPS
    return json.loads(path.read_text()) if path.exists() else {}


def status(root: Path = ROOT) -> list[tuple[Step, bool]]:
    """Each step, in order, and whether it is up to date (its inputs are what they were when it ran)."""
    done = stamps(root)
    return [(s, done.get(s.name) == s.inputs_hash(root)) for s in ordered(root)]


def run(root: Path = ROOT, step: str | None = None, force: bool = False) -> list[str]:
    """Run the steps whose inputs changed (all with ``force``; only ``step`` if named): the names run."""
    require_checkout(root)
    chosen = [_step(step)] if step else ordered(root)
    ran = []
    for s in chosen:
        if not (force or step) and stamps(root).get(s.name) == s.inputs_hash(root):
            print(f"[pipeline] {s.name}: up to date", flush=True)
            continue
        print(f"[pipeline] {s.name}", flush=True)
        s.run(root)
        done = stamps(root) | {s.name: s.inputs_hash(root)}  # after the step: its outputs feed later ones
        write_text_atomic(root / STAMPS, json.dumps(done, indent=1, sort_keys=True) + "\n")
        ran.append(s.name)
    return ran


def check(root: Path = ROOT, step: str | None = None) -> list[str]:
    """Rebuild ``step`` (or every step) somewhere temporary: the differences from the committed files.

    Without a step, the data steps are rebuilt once, together (each reads the earlier ones).
    """
    require_checkout(root)
    if step:
        return _step(step).check(root)
    diffs = check_all_data(root)
    for s in ordered(root):
        if s.name not in DATA_STEPS:
            diffs += s.check(root)
    return diffs
