"""Replace the generated block of a document between ``<!-- NAME ... -->`` and ``<!-- /NAME -->``."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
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


def write_or_print(blocks: dict[str, Callable[[], str]], argv: list[str] | None = None) -> int:
    """The ``main`` of a docs-table script: ``--docs FILE`` writes each named block into FILE, else prints them.

    ``blocks`` maps a block's marker name to the function that makes its Markdown.
    """
    argv = sys.argv[1:] if argv is None else argv
    if "--docs" in argv:
        i = argv.index("--docs") + 1
        if i >= len(argv):
            raise SystemExit("--docs needs the document to write into (docs/dem.md, say)")
        for name, make in blocks.items():
            replace_block(Path(argv[i]), name, make())
        return 0
    for make in blocks.values():
        print(make())
    return 0
