"""Replace the generated block of a document between ``<!-- NAME ... -->`` and ``<!-- /NAME -->``."""

from __future__ import annotations

import os
from pathlib import Path


def replace_block(doc: Path, name: str, body: str) -> None:
    """Write ``body`` between the markers of block ``name`` of ``doc`` (atomically); the markers stay."""
    text = doc.read_text()
    try:
        start = text.index("-->", text.index(f"<!-- {name}")) + 3
        end = text.index(f"<!-- /{name} -->")
    except ValueError:
        raise SystemExit(f"{doc}: no block '<!-- {name} ... -->' ... '<!-- /{name} -->'") from None
    tmp = doc.with_name(doc.name + ".tmp")
    tmp.write_text(text[:start] + "\n\n" + body.strip() + "\n\n" + text[end:])
    os.replace(tmp, doc)
