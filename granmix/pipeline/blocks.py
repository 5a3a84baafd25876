"""The generated blocks of a document, between ``<!-- NAME ... -->`` and ``<!-- /NAME -->``."""

from __future__ import annotations

from pathlib import Path

from granmix._atomic import write_text_atomic
from granmix._errors import GranmixError


def _span(text: str, doc: Path, name: str) -> tuple[int, int]:
    try:
        start = text.index("-->", text.index(f"<!-- {name}")) + 3
        end = text.index(f"<!-- /{name} -->")
    except ValueError:
        raise GranmixError(f"{doc}: no block '<!-- {name} ... -->' ... '<!-- /{name} -->'") from None
    return start, end


def read_block(doc: Path, name: str) -> str:
    """What block ``name`` of ``doc`` says now, stripped."""
    text = doc.read_text()
    start, end = _span(text, doc, name)
    return text[start:end].strip()


def replace_block(doc: Path, name: str, body: str) -> None:
    """Write ``body`` between the markers of block ``name`` of ``doc`` (atomically); the markers stay."""
    text = doc.read_text()
    start, end = _span(text, doc, name)
    write_text_atomic(doc, text[:start] + "\n\n" + body.strip() + "\n\n" + text[end:])
