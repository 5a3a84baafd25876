"""The project's error class: an error in what the user gave (a value, a file, a config).

The command line prints a :class:`GranmixError` as one line ``granmix: error: ...`` and exits
with status 2; any other exception is a bug and keeps its traceback (exit 1). It subclasses
``ValueError``, so code that catches ``ValueError`` around granmix calls goes on working.
"""

from __future__ import annotations

__all__ = ["GranmixError"]


class GranmixError(ValueError):
    """Bad input: a value out of range or of the wrong type, a malformed or wrongly shaped file."""
