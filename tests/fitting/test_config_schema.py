"""Every config key is declared once (granmix.fitting.config_schema): the reader accepts exactly the
declared keys, the shipped configs use only them, the declared defaults are the ones the code applies,
and docs/config.md is written from the declarations."""

import dataclasses
import math
from pathlib import Path

import pytest
import yaml

from granmix.fitting.config_schema import KEYS, SAMPLING_DEFAULTS, keys_of

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = sorted((ROOT / "granmix/fitting/configs").glob("*.yaml"))


def _keys_used(node, section=""):
    """(section, key) for every key of a config, in the schema's section names."""
    if not isinstance(node, dict):
        return
    for k, v in node.items():
        yield section, k
        if section == "" and k == "datasets":
            for d in v or []:
                yield from _keys_used(d, "datasets[]")
        elif section == "" and k == "validation":
            for d in v or []:
                yield from _keys_used(d, "validation[]")
        elif section == "" and k == "parameters":
            for spec in (v or {}).values():
                yield from _keys_used(spec, "parameters.NAME")
        elif section in ("", "c_eta", "compare") and k in ("sampling", "c_eta", "compare", "eq40"):
            yield from _keys_used(v, f"{section}.{k}".lstrip("."))
        elif section == "compare" and k == "groups":
            for g in v or []:
                yield from _keys_used(g, "compare.groups[]")


@pytest.mark.parametrize("path", CONFIGS, ids=[p.stem for p in CONFIGS])
def test_every_key_of_a_shipped_config_is_declared(path):
    used = set(_keys_used(yaml.safe_load(path.read_text())))
    undeclared = sorted(f"{s}.{k}" for s, k in used if k not in keys_of(s))
    assert not undeclared, undeclared


def test_the_declared_defaults_are_the_ones_the_code_applies():
    from granmix.fitting.problem import DatasetTerm, ParameterSpec
    from granmix.fitting.rheology_comparison import SAMPLING_KEYS

    spec_defaults = {f.name: f.default for f in dataclasses.fields(ParameterSpec)}
    term_defaults = {f.name: f.default for f in dataclasses.fields(DatasetTerm)}
    for k in KEYS:
        if k.section == "parameters.NAME" and k.name in ("vary", "min", "max", "prior"):
            assert spec_defaults[k.name] == k.default, k.name
        if k.section == "datasets[]" and k.name in ("shear_rate_star_min", "shear_rate_star_max", "quantity"):
            assert term_defaults[k.name] == k.default or (math.isinf(k.default) and math.isinf(term_defaults[k.name]))
        if k.section == "sampling":
            assert SAMPLING_DEFAULTS[k.name] == k.default, k.name
    assert set(SAMPLING_DEFAULTS) == keys_of("sampling")
    assert set(SAMPLING_KEYS) == keys_of("compare.sampling")


def test_an_undeclared_key_is_refused_with_the_keys_its_section_allows():
    from granmix.fitting.config import problem_from_config
    from granmix.fitting.problem import ConfigError

    cfg = {"datasets": [{"id": "granmix-dem-dry", "discrepancy": "s", "shear_rate_max": 1e-2}], "parameters": {}}
    with pytest.raises(ConfigError, match="shear_rate_max") as exc:
        problem_from_config(cfg)
    assert "shear_rate_star_max" in str(exc.value)  # the allowed keys, from the declarations


def test_docs_config_md_is_written_from_the_declarations():
    from granmix.pipeline import steps

    assert steps._config_reference_check(ROOT) == [], "run granmix pipeline run --step config-reference"
    text = (ROOT / "docs/config.md").read_text()
    assert all(f"| `{k.name}` |" in text for k in KEYS)
