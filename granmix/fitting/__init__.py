"""granmix.fitting (see README)."""
