"""The report page's own tables: what a reader sees in place of the config's raw values."""


def test_the_reports_config_tables_show_no_raw_json_and_no_python_none():
    """A mapping in the config reads as 'key: value', a missing setting as '-', and the sampling
    settings as one setting a row."""
    from types import SimpleNamespace

    from granmix.reports.html_page import config_tables

    cfg = {
        "parameters": {"a0_mu1": {"value": 0.25, "also_in": {"mean-diameter units": 1.2}}},
        "sampling": {"walkers": 32, "pool": None, "until_converged": True},
    }
    tables = config_tables(SimpleNamespace(config=cfg))
    html = "".join(t.to_html(index=False, na_rep="-") for t in tables.values())
    assert "mean-diameter units: 1.2" in html and "{" not in html and "None" not in html
    sampling = tables["sampling"].set_index("setting")["value"]
    assert sampling["pool"] == "-" and sampling["until_converged"] == "yes" and sampling["walkers"] == "32"
