"""The cases of a sweep: the product of grids over scene fields, each case a named scene.

A grid is ``KEY=V1,V2,...`` with KEY a dotted scene key (the keys ``fsi run --set`` takes:
``excitation.frequency_ratio``, ``fluid.numerics.spacing``, ``probe.0.position``) and each
value in TOML syntax (a bare word is a string; a list ``[0.5, 0, 0.1]`` keeps its commas).
The sweep is the Cartesian product of its grids, the first grid varying slowest.

A case is named for its values only, ``frequency_ratio-0.8__record_scale-1.5``: the name of a
case does not depend on where it stands in the grid, so a sweep extended by further values
finds its earlier cases complete under the same names and skips them.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fsi import scene as scenes
from fsi.scene.overrides import toml_value


@dataclass(frozen=True)
class Case:
    """One run of a sweep: its folder OUT/<name> and its scene (observers built on the worker)."""

    name: str
    scene: scenes.Scene
    observers: Callable[[], list] | None = None


def _split_values(text: str) -> list[str]:
    """Split on the commas that are outside brackets and quotes."""
    parts, depth, quote, start = [], 0, None, 0
    for i, ch in enumerate(text):
        if quote:
            quote = None if ch == quote else quote
        elif ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return [p.strip() for p in parts]


def parse_grid(text: str) -> tuple[str, list[Any]]:
    """``"excitation.frequency_ratio=0.8,1"`` -> ("excitation.frequency_ratio", [0.8, 1])."""
    key, sep, values = text.partition("=")
    key = key.strip()
    if not sep or not key or not values.strip():
        raise scenes.SceneError(
            f"--grid {text!r}: expected KEY=V1,V2,..., e.g. excitation.frequency_ratio=0.8,1,1.2"
        )
    items = _split_values(values)
    if any(not v for v in items):
        raise scenes.SceneError(f"--grid {text!r}: an empty value in the list")
    parsed = [toml_value(v) for v in items]
    if len({repr(v) for v in parsed}) != len(parsed):
        raise scenes.SceneError(f"--grid {text!r}: a value is given twice")
    return key, parsed


def grid_points(grids: list[tuple[str, list[Any]]]) -> list[dict[str, Any]]:
    """The product of the grids as {key: value} dicts, the first grid varying slowest."""
    keys = [k for k, _ in grids]
    if len(set(keys)) != len(keys):
        twice = sorted({k for k in keys if keys.count(k) > 1})
        raise scenes.SceneError(f"--grid: the key {twice[0]!r} is given twice")
    combos = itertools.product(*(values for _, values in grids))
    return [dict(zip(keys, combo, strict=True)) for combo in combos]


def _label(value: Any) -> str:
    if isinstance(value, str | Path) and ("/" in str(value) or "." in Path(str(value)).suffix):
        value = Path(str(value)).stem  # a file: its name without folder and suffix
    if isinstance(value, float):
        value = f"{value:g}"
    if isinstance(value, list | tuple):
        value = "_".join(_label(v) for v in value)
    return re.sub(r"[^A-Za-z0-9.+-]+", "_", str(value)).strip("_") or "_"


def case_name(point: dict[str, Any]) -> str:
    """``{"excitation.frequency_ratio": 0.8}`` -> ``frequency_ratio-0.8``: each key by its last
    part (its whole dotted path where two keys share a last part), joined by ``__``."""
    lasts = [k.rsplit(".", 1)[-1] for k in point]
    names = []
    for key, last in zip(point, lasts, strict=True):
        short = last if lasts.count(last) == 1 else key.replace(".", "_")
        names.append(f"{short}-{_label(point[key])}")
    return "__".join(names) or "base"


def make_cases(
    scene: scenes.Scene,
    grids: list[tuple[str, list[Any]]],
    observers: Callable[[], list] | None = None,
    fixed: dict[str, Any] | None = None,
) -> tuple[list[Case], list[dict[str, Any]]]:
    """The cases of the grids' product over ``scene`` and their grid values, every case's scene
    validated here (a bad value is refused before anything runs, naming the case).

    ``fixed``: overrides of every case (``--set``), applied together with the case's grid
    values, so that a --set may need the grid to be valid (a harmonic excitation set on a
    scene without one, its frequency ratio from the grid)."""
    fixed = fixed or {}
    points = grid_points(grids)
    both = sorted(set(fixed) & {k for k, _ in grids})
    if both:
        raise scenes.SceneError(f"--set {both[0]!r} is also a --grid key: give it once")
    cases = []
    for point in points:
        name = case_name(point)
        try:
            cases.append(Case(name, scene.with_overrides({**fixed, **point}), observers))
        except scenes.SceneError as err:
            raise scenes.SceneError(f"case {name}: {err}") from None
    names = [c.name for c in cases]
    if len(set(names)) != len(names):
        twice = next(n for n in names if names.count(n) > 1)
        raise scenes.SceneError(f"two cases would share the folder {twice!r}: give distinct values")
    return cases, points
