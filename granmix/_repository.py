"""The source checkout: where the campaigns, ``docs/`` and the README are, for the build steps.

granmix installed from a wheel has no campaigns; the build steps (``granmix pipeline``) and the
readings of raw campaign files work only in a checkout, and :func:`require_checkout` says so in one
line rather than failing on a missing file deep in a step.
"""

from __future__ import annotations

from pathlib import Path

from granmix._errors import GranmixError

#: the folder above the package: the checkout's root in an editable install or a clone
ROOT = Path(__file__).resolve().parent.parent


def require_checkout(root: Path = ROOT) -> Path:
    """``root`` if it is a granmix source checkout (``pyproject.toml``, ``campaigns/``, ``docs/``), else a
    one-line error naming it.
    """
    missing = [n for n in ("pyproject.toml", "campaigns", "docs") if not (root / n).exists()]
    if missing:
        raise GranmixError(
            f"{root}: not a granmix source checkout (no {', '.join(missing)}); the build steps rebuild the "
            "shipped data from the campaigns of a clone (git clone, then pip install -e .)"
        )
    return root
