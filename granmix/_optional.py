"""Optional dependencies, imported quietly.

ArviZ releases before its 1.0 refactor announce it with a ``FutureWarning`` at import; granmix pins
``arviz<1`` (``pyproject.toml``) and uses only the API both sides keep (``from_dict``, ``loo``,
``compare``, ``rhat``, ``ess``), so the notice says nothing to a granmix user and is not shown.
"""

from __future__ import annotations

import warnings
from types import ModuleType

__all__ = ["import_arviz"]

ARVIZ_HINT = "pip install 'granmix[arviz]'"


def import_arviz() -> ModuleType:
    """``arviz``, with its import-time ``FutureWarning`` silenced; ``ImportError`` naming the extra if missing."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        try:
            import arviz
        except ImportError:
            raise ImportError(f"this needs ArviZ: {ARVIZ_HINT}") from None
    return arviz
