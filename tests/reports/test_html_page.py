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


def test_each_citation_is_numbered_once_in_first_seen_order_for_the_page_and_the_summary():
    """Three datasets, two sharing a citation, and one unreadable: two sources, numbered 1 and 2
    in the order they first appear; the unreadable one has no citation and takes no number."""
    from types import SimpleNamespace

    from granmix.reports.sections import numbered_sources

    a, b = SimpleNamespace(citation_text="Ness & Sun 2015"), SimpleNamespace(citation_text="Chialvo 2012")
    datasets = {"x": (a, "fitted"), "u": (None, "unreadable: bad"), "y": (b, "not used"), "z": (a, "fitted")}
    sources, number = numbered_sources(datasets)
    assert sources == ["Ness & Sun 2015", "Chialvo 2012"]
    assert number == {"Ness & Sun 2015": 1, "Chialvo 2012": 2}
