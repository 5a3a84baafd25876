"""granmix.reports: the self-contained HTML report, its Markdown summary, and figures (PNG, SVG)."""

from .report import make_report, summary_lines, validate_results

__all__ = ["make_report", "validate_results", "summary_lines"]
