"""Named parameter sets: ``granmix.presets.get(name)``.  See :mod:`granmix.model.presets`."""

from .model.presets import SEED_PAPER, Preset, describe, get, names

__all__ = ["get", "describe", "names", "Preset", "SEED_PAPER"]
