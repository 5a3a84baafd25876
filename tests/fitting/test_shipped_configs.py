"""The shipped configs state their priors the one way the project has chosen."""

from pathlib import Path

import pytest

from granmix.fitting.config import DEFAULT_CONFIG, load_config, parameter_specs

SHIPPED = sorted(p.stem for p in Path(DEFAULT_CONFIG).parent.glob("*.yaml"))


@pytest.mark.parametrize("name", SHIPPED)
def test_every_discrepancy_scale_of_a_shipped_config_has_the_half_normal_prior(name):
    # a scale that few conditions bound only from above sits, under a log-uniform prior, on a plateau
    # whose mass its arbitrary lower bound sets (docs: the default config's comment); a half-normal
    # (Gelman 2006) does not depend on such a bound
    cfg = load_config(name)
    scales = {d["discrepancy"] for d in cfg["datasets"]}
    specs = {p.name: p for p in parameter_specs(cfg)}
    assert scales and scales <= set(specs)
    for s in sorted(scales):
        assert specs[s].prior_text().startswith("half-normal"), (name, s, specs[s].prior_text())
