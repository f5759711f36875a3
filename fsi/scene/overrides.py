"""Dotted overrides of a scene (``fsi run SCENE --set fluid.numerics.spacing=0.01``).

A key names a field by its TOML path; list sections are addressed by index
(``probe.0.position``). The scene is written back to its plain form, the values replaced, and
the result read and validated again, so an override gets the same checks as the file.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from .schema import SceneError


def toml_value(text: str) -> Any:
    """A value in TOML syntax (``0.5``, ``[0.5, 0, 0.1]``, ``"a"``); a bare word is a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text.strip()


def parse(pairs: list[str]) -> dict[str, Any]:
    """``--set KEY=VALUE`` arguments -> {"fluid.numerics.spacing": 0.01, ...}."""
    result = {}
    for pair in pairs:
        key, sep, text = pair.partition("=")
        if not sep or not key.strip():
            raise SceneError(f"--set {pair!r}: expected KEY=VALUE, e.g. scene.duration=2.0")
        result[key.strip()] = toml_value(text)
    return result


_PAIRS = {
    "amplitude": "amplitude_g",
    "frequency": "frequency_ratio",
    "target_pga": "target_pga_g",
    "target_sa": "target_sa_g",
}
_PAIRS.update({v: k for k, v in _PAIRS.items()})


def _set_dotted(data: dict, key: str, value: Any, source: Path | None) -> None:
    """data[a][b][0][c] = value for key "a.b.0.c", or a SceneError naming the key."""
    where = f"{source}: " if source else ""
    parts = key.split(".")
    if not all(parts):
        raise SceneError(f"{where}--set {key!r}: empty part in the key")
    node: Any = data
    for depth, part in enumerate(parts):
        here = ".".join(parts[:depth]) or "the scene"
        last = depth == len(parts) - 1
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise SceneError(
                    f"{where}--set {key!r}: {here!r} is a list of {len(node)} table(s): "
                    f"the index {part!r} must be 0 to {len(node) - 1}"
                )
            if last:
                node[int(part)] = value
            else:
                node = node[int(part)]
        elif isinstance(node, dict):
            if last:
                if parts[0] == "excitation" and depth == 1 and part in _PAIRS:
                    node.pop(_PAIRS[part], None)
                node[part] = value
            else:
                node = node.setdefault(part, {})
        else:
            raise SceneError(
                f"{where}--set {key!r}: {here!r} is a value ({node!r}), not a table or a list"
            )


def apply(scene, overrides: dict[str, Any]):
    """A new, re-validated scene with dotted keys replaced: {"fluid.numerics.spacing": 0.01}.

    The excitation keeps the form it was written in (``amplitude_g``, ``frequency_ratio`` are
    resolved again against the new scene); setting one form of a pair replaces the other. The
    dependent defaults (``scene.implied``) are left out, so they follow the new scene.
    """
    from .reading import from_dict
    from .serialise import to_dict

    data = to_dict(scene)
    if scene.written_excitation:
        data["excitation"] = dict(scene.written_excitation)
    for note in scene.implied:
        *parents, name = note.path.split(".")
        table = data
        for part in parents:
            table = table.get(part, {})
        table.pop(name, None)
    for key, value in overrides.items():
        _set_dotted(data, key, value, scene.source)
    return from_dict(data, source=scene.source)
