"""granmix.reports: the self-contained HTML report, its Markdown summary, and figures (PNG, SVG).

Imported on first use (PEP 562): the command line starts without loading matplotlib.
"""

from granmix._lazy import lazy_attributes

__all__ = ["make_report", "summary_lines"]


__getattr__ = lazy_attributes(__name__, {"make_report": "report", "summary_lines": "markdown"}, globals())
