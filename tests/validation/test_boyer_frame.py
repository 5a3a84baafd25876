"""Boyer's frame: the reference's mu = tau* / p* and J = eta0* gammadot* / p*, scored against Boyer's law."""

import numpy as np
import pandas as pd
import pytest

from granmix.data.laws import boyer_mu_of_Iv
from granmix.validation.boyer_frame import reference_in_boyer_frame, score_against_boyer_law


def test_points_on_boyers_law_score_zero_and_a_factor_two_scores_log10_2():
    j = np.logspace(-5, -1, 9)
    on = pd.DataFrame({"J": j, "mu": boyer_mu_of_Iv(j)})
    assert score_against_boyer_law(on, "law")["rmse_log10_mu"] == pytest.approx(0, abs=1e-12)
    off = on.assign(mu=2 * on["mu"])
    s = score_against_boyer_law(off, "twice")
    assert s["rmse_log10_mu"] == pytest.approx(np.log10(2)) and s["bias_log10_mu"] == pytest.approx(np.log10(2))


def test_the_reference_is_put_in_boyers_frame_with_its_own_pressure():
    f = pd.DataFrame(
        {
            "eta_r": [10.0],
            "eta0_star": [2e-3],
            "shear_rate_star": [1e-4],
            "p_star": [4e-6],
            "steady": [True],
            "nu": [0.5],
        }
    )
    p = reference_in_boyer_frame(f).iloc[0]
    assert p["mu"] == pytest.approx(10.0 * 2e-3 * 1e-4 / 4e-6) and p["J"] == pytest.approx(2e-3 * 1e-4 / 4e-6)
