"""One rule for every name that becomes a path: a plain name (no folder, not hidden, no '..')."""

from __future__ import annotations

import re

from granmix._errors import GranmixError

__all__ = ["plain_name", "PLAIN_NAME"]

#: letters, digits, '.', '_', '+' and '-', starting with a letter or digit, at most 128 characters
PLAIN_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._+-]{0,127}")


def plain_name(name: object, what: str) -> str:
    """``name`` if it is a plain name; else an error naming ``what`` and why (it names a file or folder)."""
    if not isinstance(name, str) or not PLAIN_NAME.fullmatch(name) or ".." in name:
        raise GranmixError(
            f"{what} {name!r}: use letters, digits, '.', '_', '+' and '-', starting with a letter or digit, without "
            "'..' (it names a file or folder, which must not be hidden or a path)"
        )
    return name
