"""The parts depend one way: model <- data <- dem <- fitting, validation <- reports <- cli."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "granmix"
#: a part may import only the parts listed for it (and the package's private helpers)
ALLOWED = {
    "model": set(),
    "data": {"model"},
    "dem": {"model", "data"},
    "fitting": {"model", "data", "dem"},
    "validation": {"model", "data", "dem"},
    "reports": {"model", "data", "dem", "fitting", "validation"},
}


def _imports(path: Path, package: str):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against the module's package
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(parts + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            yield base
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield a.name


def test_no_part_imports_a_part_above_it():
    bad = []
    for part, allowed in ALLOWED.items():
        for path in (ROOT / part).rglob("*.py"):
            rel = path.relative_to(ROOT.parent).with_suffix("")
            package = ".".join(rel.parts[:-1])
            for name in _imports(path, package):
                if not name.startswith("granmix."):
                    continue
                target = name.split(".")[1]
                if target.startswith("_") or target == "presets" or target == part:
                    continue
                if target not in allowed:
                    bad.append(f"{rel}: imports {name}")
    assert not bad, "\n".join(bad)
