"""granmix.reports (see README)."""
