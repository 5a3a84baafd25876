"""Named parameter sets: ``granmix.presets.get(name)``.  See :mod:`granmix.model.presets`.

``for_friction(mu)`` gives a dry material for any friction in [0, 1] from granmix's own friction
laws (:mod:`granmix.data.friction_laws`).
"""

from .model.presets import SEED_PAPER, Preset, describe, get, names

__all__ = ["get", "describe", "names", "Preset", "SEED_PAPER", "for_friction"]


def for_friction(mu: float, e_n: float = 0.7, **kw) -> Preset:
    """A dry material whose ``nu_c``, ``tan_phi_ss`` and ``a0`` follow granmix's friction laws.

    See :func:`granmix.data.friction_laws.for_friction` (imported on first use).
    """
    from .data.friction_laws import for_friction as _for_friction

    return _for_friction(mu, e_n, **kw)
