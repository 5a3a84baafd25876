"""Material parameter ranges."""

import pytest


def test_nu_c_at_0_64_is_refused_because_table_2_correlation_length_diverges_there():
    """L of Table 2 carries 1 / (0.64 - nu): at nu_c = 0.64 (eq (1) for mu = 0) it is infinite at nu_c."""
    from granmix.model import presets
    from granmix.model.kinetic_theory import correlation_length

    with pytest.warns(RuntimeWarning):
        assert correlation_length(0.64, 1.0, 0.7, 0.7, 0.64) == float("inf")
    assert correlation_length(0.639, 1.0, 0.7, 0.7, 0.639) < float("inf")
    with pytest.raises(ValueError, match="nu_c .* = 0.64 is outside its allowed range"):
        presets.get("chialvo-2012-dry").with_params(mu=0.0, nu_c=0.64)
