"""The fluid package is a lower floor: it imports neither the scene (it reads a scene object
given to it, whose derived values the scene computed), nor the structure, nor the coupling, nor
the driver. Read from the source with `ast`, so a lazy import inside a function counts too."""

from __future__ import annotations

import ast
from pathlib import Path

import fsi.fluid

UPPER = ("fsi.scene", "fsi.structure", "fsi.coupling", "fsi.driver", "fsi.run", "fsi.cli")


def _imports(path: Path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module
            yield from (f"{node.module}.{a.name}" for a in node.names)


def test_the_fluid_package_does_not_import_upwards():
    root = Path(fsi.fluid.__file__).parent
    bad = sorted(
        f"{path.name}: {name}"
        for path in root.glob("*.py")
        for name in _imports(path)
        if name.startswith(UPPER) or name == "fsi" or name.startswith("fsi.scene")
    )
    assert not bad, f"fsi.fluid imports from an upper floor: {bad}"
