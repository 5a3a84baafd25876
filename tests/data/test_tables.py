"""other authors' tabulated DEM numbers: the reader, the conversion, the shipped tables.

Expected numbers come from the files themselves (PROVENANCE.md's conversion, done by hand here)
and from the seed paper's definitions (``gammadot* = K^(-1/2)``, ``tau* = s / (K rhop d^2 gammadot^2)``).
"""

import pytest

import granmix.data as gd
from granmix.cli import main
from granmix.data.dataset import read_dataset
from granmix.data.tables import TableError, block_to_dataset, read_table_blocks
from granmix.validation.literature import compare_with_table

TWO_BLOCKS = """# d = 1, rhop = 1, e = 0.7, mu = 0.5, K = 10^8, shear rate = 1
# nu  p      s      T       I
0.500 2.7125 1.7686 0.2028 0.6072
0.500 2.6381 1.7393 0.1879 0.6157
0.540 9.3307 5.2750 0.2539 0.3274

# d = 2, rhop = 3, e = 0.9, mu = 0.1, K = 10^6, shear rate = 0.5
# nu  p  s  T
0.300 1.0 0.5 0.4
"""


def _cite():
    return dict(citation={"authors": "A", "year": 2013}, access_route={"route": "test"}, attribution="test")


def test_a_file_of_two_header_blocks_gives_two_datasets_in_the_seed_papers_variables(tmp_path):
    f = tmp_path / "two.txt"
    f.write_text(TWO_BLOCKS)
    b1, b2 = read_table_blocks(f)
    assert (b1.line, b2.line) == (1, 7)
    _, df = block_to_dataset(b2, dataset_id="x", **_cite())
    # K = k_n / (rhop d^3 gammadot^2): k_n / d = K rhop d^2 gammadot^2 = 1e6 * 3 * 4 * 0.25 = 3e6
    assert df["tau_star"][0] == pytest.approx(0.5 / 3e6)
    assert df["p_star"][0] == pytest.approx(1.0 / 3e6)
    assert df["shear_rate_star"][0] == pytest.approx(1e-3)  # K^(-1/2)
    assert df["T_scaled"][0] == pytest.approx(0.4 / (2 * 0.5) ** 2)


def test_repeated_rows_at_one_concentration_are_kept_as_separate_points_and_said_so(tmp_path):
    f = tmp_path / "t.txt"
    f.write_text(TWO_BLOCKS.split("\n\n")[0] + "\n")
    (b,) = read_table_blocks(f)
    meta, df = block_to_dataset(b, dataset_id="t", **_cite())
    assert len(df) == 3 and list(df["replicate"]) == [1, 2, 1]
    assert meta["provenance"]["duplicated_rows"] == [{"nu": 0.5, "lines": [3, 4]}]
    assert meta["uncertainty"] == {}  # none stated, none invented
    assert meta["kind"] == "tabulated"


@pytest.mark.parametrize(
    "text,message",
    [
        (
            "# d = 1, rhop = 1, e = 0.7, mu = 0.5, K = 10^8, shear rate = 1\n# nu p s T Q\n0.5 1 1 1 1\n",
            "unknown column",
        ),
        (
            "# d = 1, rhop = 1, e = 0.7, mu = 0.5, K = 10^8, shear rate = 1\n# nu p s T\n0.5 1 1 1 7 8\n",
            "6 values, the column line names 4",
        ),
        ("# d = 1, rhop = 1, e = 0.7, mu = 0.5, shear rate = 1\n# nu p s T\n0.5 1 1 1\n", "does not give K"),
        ("# d = 1, rhop = 1, e = 1.7, mu = 0.5, K = 10^8, shear rate = 1\n# nu p s T\n0.5 1 1 1\n", "restitution"),
        ("# d = 1, rhop = 1, e = 0.7, mu = 0.5, K = 10^8, shear rate = 1\n# nu p s T\n0.5 1 x 1\n", "is not a number"),
        ("0.5 1 1 1\n", "before the header"),
    ],
)
def test_malformed_tables_are_refused_naming_the_file_and_line(tmp_path, text, message):
    f = tmp_path / "bad.txt"
    f.write_text(text)
    with pytest.raises(TableError, match=message) as exc:
        read_table_blocks(f)
    assert str(f) in str(exc.value)


def test_values_beyond_the_column_line_are_read_only_when_named(tmp_path):
    f = tmp_path / "mu0.txt"
    f.write_text(
        "# d = 1, rhop = 1, e = 0.7, mu = 0, K = 10^8, shear rate = 1\n# nu  p s T I\n0.5 1.8 0.8 0.25 0.7 5.2 1e8\n"
    )
    with pytest.raises(TableError, match="name the extra values"):
        read_table_blocks(f)
    (b,) = read_table_blocks(f, extra_columns=("CN", "k"))
    _, df = block_to_dataset(b, dataset_id="m", **_cite())
    assert df["coordination_number"][0] == 5.2


def test_import_table_command_writes_one_dataset_per_block_and_refuses_bad_input_with_exit_2(tmp_path, capsys):
    f = tmp_path / "two.txt"
    f.write_text(TWO_BLOCKS)
    args = [
        "data",
        "import-table",
        str(f),
        "--id",
        "lit",
        "--out",
        str(tmp_path / "ds"),
        "--citation",
        "A 2013",
        "--access-route",
        "repo@commit:path",
        "--attribution",
        "attributed by file name",
    ]
    assert main(args) == 0
    assert read_dataset(tmp_path / "ds" / "lit-b1").table.shape[0] == 3
    assert read_dataset(tmp_path / "ds" / "lit-b2").material.mu == pytest.approx(0.1)
    assert (tmp_path / "ds" / "lit-b1" / "source" / "two.txt").read_text() == TWO_BLOCKS
    (tmp_path / "bad.txt").write_text("# nu p s\n")
    assert main(args[:2] + [str(tmp_path / "bad.txt")] + args[3:]) == 2
    assert "bad.txt:1" in capsys.readouterr().err


def test_the_fifteen_chialvo_sundaresan_tables_are_shipped_as_tabulated_with_their_provenance():
    rows = [r for r in gd.list_datasets() if r["id"].startswith("chialvo-sundaresan-2013-")]
    assert len(rows) == 15 and {r["kind"] for r in rows} == {"tabulated"}
    ds = gd.load("chialvo-sundaresan-2013-mu0.5-e0.7")
    prov = ds.metadata["provenance"]
    assert prov["access_route"]["commit"] == "93acda90788513650f4a464089b46363635b6d3d"
    assert "attributed by file name" in prov["attribution"]
    assert prov["duplicated_rows"][0]["nu"] == 0.5  # PROVENANCE.md: one row appears twice at nu = 0.500
    # first row of the file: nu = 0.010, s = 0.4757 in rhop d^2 gammadot^2 with K = 1e8
    first = ds.table.iloc[0]
    assert first["tau_star"] == pytest.approx(0.4757e-8) and first["shear_rate_star"] == pytest.approx(1e-4)
    assert not ds.has_uncertainties


def test_our_dry_dem_agrees_with_the_literature_table_of_the_same_material_below_jamming():
    """granmix-dem-dry (mu = 0.5, e_n = 0.7, diameters 1 +- 5 %, 1000 spheres) against Chialvo &
    Sundaresan (monodisperse) at gammadot* = 1e-4. Tolerance: tau* rises steeply near jamming (the
    table's d ln tau*/d nu is 80 at nu = 0.565), so a shift of the jamming point by 0.003 between
    the two packings (polydispersity, box size) moves tau* by 27 %; T (slope 25) by 8 %."""
    cmp = compare_with_table(gd.load("granmix-dem-dry"), gd.load("chialvo-sundaresan-2013-mu0.5-e0.7"))
    assert list(cmp["nu"]) == [0.50, 0.54, 0.56, 0.57]
    assert cmp["tau_ratio"].between(1 / 1.3, 1.3).all(), cmp[["nu", "tau_ratio"]]
    assert cmp["T_ratio"].between(1 / 1.15, 1.15).all(), cmp[["nu", "T_ratio"]]
    with pytest.raises(ValueError, match="different materials"):
        compare_with_table(gd.load("granmix-dem-dry"), gd.load("chialvo-sundaresan-2013-mu0.1-e0.7"))


def test_a_fit_on_a_table_without_uncertainties_must_say_it_uses_the_discrepancy_alone():
    from granmix.fitting import ConfigError, fit_least_squares, problem_from_config

    cfg = {
        "name": "t",
        "datasets": [{"id": "chialvo-sundaresan-2013-mu0.5-e0.7", "parameters": {}, "discrepancy": "s"}],
        "parameters": {"s": {"value": 0.1, "min": 0.001, "max": 3}},
    }
    with pytest.raises(ConfigError, match="error_model: discrepancy-only"):
        problem_from_config(cfg).prepare()
    cfg["datasets"][0]["error_model"] = "discrepancy-only"
    prob = problem_from_config(cfg).prepare()
    assert (prob.terms[0].rel_u == 0).all()
    lsq = fit_least_squares(prob)
    # with no stated errors the maximum-likelihood discrepancy is the RMS of the log residuals
    import numpy as np

    r = np.log(prob.terms[0].y) - np.log(prob.terms[0].model({}, False))
    assert lsq.best["s"] == pytest.approx(np.sqrt(np.mean(r**2)), rel=1e-3)
