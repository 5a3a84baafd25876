"""configs are checked for type and range before any work."""

import pytest

from granmix.fitting import ConfigError, load_config, problem_from_config, sample_posterior


def _cfg(**changes):
    cfg = load_config()
    cfg.pop("_path")
    for path, value in changes.items():
        node = cfg
        keys = path.split(".")
        for k in keys[:-1]:
            node = node[int(k)] if isinstance(node, list) else node[k]
        node[keys[-1] if not isinstance(node, list) else int(keys[-1])] = value
    return cfg


@pytest.mark.parametrize(
    "path,value,message",
    [
        ("datasets.0.nu_above_nu_c", "yes", "is not true or false"),
        ("datasets.0.nu_above_nu_c", "true", "is not true or false"),
        ("parameters.a0_dry", {"value": 0.2, "vary": "no", "min": 0, "max": 1}, "vary: 'no' is not true or false"),
        ("sampling.walkers", "many", "walkers: 'many' is not a whole number"),
        ("sampling.walkers", 3, "below the smallest allowed"),
        ("sampling.walkers", 0, "below the smallest allowed"),
        ("sampling.walkers", 33, "must be even"),
        ("sampling.steps", 0, "sampling.steps: 0 is below"),
        ("sampling.steps", "abc", "not a whole number"),
        ("sampling.seed", "x", "sampling.seed: 'x' is not a whole number"),
        ("sampling.until_converged", "false", "is not true or false"),
        ("sampling.pool", "threads", "not none, processes or mpi"),
        ("datasets", "granmix-dem-dry", "datasets must be a list"),
    ],
)
def test_a_wrong_config_value_is_refused_naming_the_key(path, value, message):
    with pytest.raises(ConfigError, match=message):
        problem_from_config(_cfg(**{path: value}))


def test_a_dataset_listed_twice_is_refused():
    cfg = _cfg()
    cfg["datasets"].append(dict(cfg["datasets"][0]))
    with pytest.raises(ConfigError, match="listed twice"):
        problem_from_config(cfg)


def test_an_unknown_sampling_keyword_is_an_error_not_ignored():
    prob = problem_from_config(_cfg())
    with pytest.raises(TypeError, match="walker"):
        sample_posterior(prob, {}, {}, walker=64)
