"""granmix.data (see README)."""
