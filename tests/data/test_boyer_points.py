"""Boyer et al. (2011) Fig. 3(b), the third party's 51 points: shipped as digitised, and on the paper's own law."""

import numpy as np

import granmix.data as gd


def test_the_51_digitised_points_are_shipped_as_digitised_with_their_access_route_and_no_invented_errors():
    ds = gd.load("boyer-2011-fig3b")
    assert ds.kind == "digitised" and len(ds.table) == 51
    assert ds.metadata["uncertainty"] == {}  # none stated, none invented
    assert ds.metadata["provenance"]["access_route"]["commit"].startswith("6de13860")
    assert (ds.path / "source" / "figure_data.csv").exists()


def test_boyers_law_with_the_papers_constants_passes_through_the_points_to_0_035_rms():
    """mu(J) = mu1 + (mu2 - mu1) / (1 + I0 / J) + J + 5/2 phi_m J^(1/2), mu1 = 0.32, mu2 = 0.7, I0 = 0.005,
    phi_m = 0.585 (Boyer et al. 2011): the provenance note's RMS residual of 0.035 in mu, largest 0.13."""
    t = gd.load("boyer-2011-fig3b").table
    j = t["viscous_number"].to_numpy()
    law = 0.32 + (0.7 - 0.32) / (1 + 0.005 / j) + j + 2.5 * 0.585 * np.sqrt(j)
    r = t["friction_coefficient"].to_numpy() - law
    assert np.sqrt(np.mean(r**2)) < 0.04 and np.abs(r).max() < 0.14
