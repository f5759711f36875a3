"""Checkpoint and resume: the full state of a run in one file, ``OUT/checkpoint/state.npz``.

The state is what the driver's model gives (``model.save_state()``: the fluid's particle arrays
in storage order with its neighbour table and counters, the structure's Newmark vectors, the
coupling's last pressures and counters; everything a later step reads, so the resumed run
repeats the uninterrupted one bit for bit at the same thread count), the loop's next probe and
snapshot times, the probe rows so far and the particle series written so far. Nothing in the
model is random, so there is no generator state to save.

Format: every NumPy array of that nested state is an entry of the ``.npz``; the structure
around them (dicts, lists, numbers, strings, dataclasses of ``fsi`` modules) is one JSON entry
that names the arrays. No pickles: loading a checkpoint runs no code from the file. The file is
written atomically (``fsi.io.atomic``), so a stop at any moment leaves the previous checkpoint
or the new one, whole.
"""

from __future__ import annotations

import dataclasses
import importlib
import json
from pathlib import Path

import numpy as np

from fsi.io.atomic import atomic_path

FOLDER = "checkpoint"
FILE = "state.npz"


def path_of(out_dir: str | Path) -> Path:
    return Path(out_dir) / FOLDER / FILE


def _flatten(obj, arrays: dict):
    if isinstance(obj, np.ndarray):
        key = f"a{len(arrays)}"
        arrays[key] = obj
        return {"__array__": key}
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        cls = type(obj)
        fields = {f.name: _flatten(getattr(obj, f.name), arrays) for f in dataclasses.fields(obj)}
        return {"__dataclass__": f"{cls.__module__}:{cls.__qualname__}", "fields": fields}
    if isinstance(obj, dict):
        if not all(isinstance(k, str) for k in obj):
            raise TypeError(f"checkpoint: dict keys must be strings: {list(obj)[:3]}")
        return {"__dict__": {k: _flatten(v, arrays) for k, v in obj.items()}}
    if isinstance(obj, list | tuple):
        return {"__list__": [_flatten(v, arrays) for v in obj], "tuple": isinstance(obj, tuple)}
    if isinstance(obj, np.generic):
        return obj.item()
    if obj is None or isinstance(obj, bool | int | float | str):
        return obj
    raise TypeError(f"checkpoint: cannot save a {type(obj).__name__}")


def _unflatten(node, arrays: dict):
    if not isinstance(node, dict):
        return node
    if "__array__" in node:
        return arrays[node["__array__"]]
    if "__dict__" in node:
        return {k: _unflatten(v, arrays) for k, v in node["__dict__"].items()}
    if "__list__" in node:
        items = [_unflatten(v, arrays) for v in node["__list__"]]
        return tuple(items) if node["tuple"] else items
    if "__dataclass__" in node:
        module, _, name = node["__dataclass__"].partition(":")
        if module != "fsi" and not module.startswith("fsi."):
            raise ValueError(f"checkpoint: refusing to build {node['__dataclass__']}")
        cls = getattr(importlib.import_module(module), name)
        if not dataclasses.is_dataclass(cls):
            raise ValueError(f"checkpoint: {node['__dataclass__']} is not a dataclass")
        return cls(**{k: _unflatten(v, arrays) for k, v in node["fields"].items()})
    raise ValueError(f"checkpoint: unknown node {sorted(node)}")


def save(out_dir: str | Path, state: dict) -> Path:
    """Write ``state`` (nested dicts of arrays, numbers, dataclasses) atomically; its path."""
    arrays: dict[str, np.ndarray] = {}
    skeleton = json.dumps(_flatten(state, arrays))
    target = path_of(out_dir)
    with atomic_path(target) as tmp:
        with open(tmp, "wb") as f:
            np.savez(f, __skeleton__=np.array(skeleton), **arrays)
    return target


def load(out_dir: str | Path) -> dict:
    """The state saved by :func:`save` (arrays as NumPy arrays, no pickles)."""
    with np.load(path_of(out_dir), allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    skeleton = json.loads(str(arrays.pop("__skeleton__")))
    return _unflatten(skeleton, arrays)
