"""The granmix modules a module imports, directly or through others: a build step's code inputs.

A step is stale when any module it runs changed, including one it reaches through another; listing
them by hand misses some (the ``readme`` step once lacked 15 of the 62 modules ``granmix run``
imports). The closure is read from the source (``ast``), every ``import`` statement counted, at
module level or inside a function, so nothing is imported to compute it.
"""

from __future__ import annotations

import ast
from functools import lru_cache
from pathlib import Path

#: the package's folder; module ``granmix.a.b`` is ``a/b.py`` or ``a/b/__init__.py`` under it
PACKAGE = Path(__file__).resolve().parent.parent


def module_file(name: str, package: Path = PACKAGE) -> Path | None:
    """The source file of module ``name`` (``granmix.x.y``), or ``None`` if it is not a granmix module."""
    parts = name.split(".")
    if parts[0] != "granmix":
        return None
    base = package.joinpath(*parts[1:])
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


def _module_name(path: Path, package: Path) -> str:
    rel = path.relative_to(package.parent).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


@lru_cache(maxsize=None)
def _direct_imports(path: Path, package: Path) -> tuple[str, ...]:
    """The granmix modules ``path`` names in an import (``from m import n`` counts ``m`` and ``m.n``)."""
    name = _module_name(path, package)
    is_package = path.name == "__init__.py"
    found: list[str] = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            found += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                here = name.split(".") if is_package else name.split(".")[:-1]
                here = here[: len(here) - node.level + 1]
                base = ".".join(here + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            found.append(base)
            found += [f"{base}.{a.name}" for a in node.names]
    return tuple(f for f in found if f.split(".")[0] == "granmix")


def import_closure(modules: tuple[str, ...] | list[str], package: Path = PACKAGE) -> set[Path]:
    """The source files of ``modules`` and of every granmix module they import, at any depth, with the
    ``__init__.py`` of each package on the way (importing ``a.b`` runs ``a/__init__.py``).
    """
    seen: set[Path] = set()
    todo = list(modules)
    while todo:
        name = todo.pop()
        parts = name.split(".")
        for i in range(1, len(parts) + 1):  # the packages above it run first
            path = module_file(".".join(parts[:i]), package)
            if path is None or path in seen:
                continue
            seen.add(path)
            todo += _direct_imports(path, package)
    return seen
