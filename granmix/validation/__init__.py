"""granmix.validation (see README)."""
