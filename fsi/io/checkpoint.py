"""Checkpoint and resume: the full state of a run, ``OUT/checkpoint/state.npz``, and the one
before it, ``OUT/checkpoint/state.prev.npz``.

The state is what the driver's model gives (``model.save_state()``: the fluid's particle arrays
in storage order with its neighbour table and counters, the structure's Newmark vectors, the
coupling's last pressures and counters; everything a later step reads, so the resumed run
repeats the uninterrupted one bit for bit at the same thread count), the loop's next probe and
snapshot times, the probe rows so far and the particle series written so far. Nothing in the
model is random, so there is no generator state to save.

Format: every NumPy array of that nested state is an entry of the ``.npz``; the structure
around them (dicts, lists, numbers, strings, dataclasses of ``fsi`` modules) is one JSON entry
that names the arrays. No pickles: loading a checkpoint runs no code from the file. A third
entry, ``__meta__`` (JSON), says what the checkpoint belongs to:

    step, time          the model's step count and simulated time of the state
    run_id              the run folder's id (OUT/manifest.json): a checkpoint copied from
                        another run is recognised
    scene_sha256        SHA-256 of the bytes of OUT/scene.resolved.toml
    fsi_version         fsi.__version__
    source_sha256       SHA-256 of fsi's own source (:func:`code_identity`): an edited or
                        another installed fsi is recognised even at the same version
    sha256              SHA-256 of the rest of ``__meta__``, the JSON and every array (name,
                        dtype, shape, bytes): a file damaged anywhere fails this check

Trust (:func:`save`): the new checkpoint is written whole to a temporary name, flushed to the
disk (``fsync``), read back and its checksum verified; only then is the current checkpoint
kept as the previous one (a hard link, renamed over ``state.prev.npz``) and the new one
renamed into place. At every instant ``state.npz`` is a whole, verified checkpoint (or absent
before the first), and ``state.prev.npz`` the one before it. :func:`load` verifies the
checksum and raises :class:`CheckpointError` (exit 2, with the file's name and what is
wrong) for a file that is cut short, zeroed or changed; ``fsi run --resume OUT --checkpoint
previous`` then resumes from the previous one.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import hashlib
import importlib
import json
import os
import tempfile
import zipfile
import zlib
from pathlib import Path

import numpy as np

from fsi.io.atomic import file_mode

FOLDER = "checkpoint"
FILE = "state.npz"
PREVIOUS = "state.prev.npz"
WHICH = {"latest": FILE, "previous": PREVIOUS}  # fsi run --resume OUT --checkpoint WHICH
FORMAT = 2
# what a damaged .npz raises while it is read (a short or zeroed zip, a bad CRC, a bad header)
_READ_ERRORS = (OSError, EOFError, ValueError, KeyError, zipfile.BadZipFile, zlib.error)


class CheckpointError(Exception):
    """A checkpoint that is missing, damaged or not this run's; the message says which file."""


def path_of(out_dir: str | Path, which: str = "latest") -> Path:
    return Path(out_dir) / FOLDER / WHICH[which]


@functools.cache
def code_identity() -> dict:
    """fsi's version and the SHA-256 of its source: every ``.py`` file of the package, in
    sorted order of its path relative to the package, path and bytes."""
    import fsi

    root = Path(fsi.__file__).parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode() + b"\0")
        h.update(path.read_bytes() + b"\0")
    return {"fsi_version": fsi.__version__, "source_sha256": h.hexdigest()}


def scene_sha256(path: str | Path) -> str:
    """SHA-256 of a scene file's bytes (OUT/scene.resolved.toml)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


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


def _digest(meta: dict, skeleton: str, arrays) -> str:
    """SHA-256 of the header (less its own checksum), the JSON and the arrays in name order;
    ``arrays``: a mapping, read one entry at a time (an open .npz reads each on access)."""
    h = hashlib.sha256()
    body = {k: v for k, v in meta.items() if k != "sha256"}
    h.update(json.dumps(body, sort_keys=True).encode() + b"\0")
    h.update(skeleton.encode() + b"\0")
    for key in sorted(arrays):
        a = np.ascontiguousarray(arrays[key])
        h.update(f"{key}:{a.dtype.str}:{a.shape}\0".encode())
        h.update(a.data if a.size else b"")
    return h.hexdigest()


class _Entries:
    """The arrays of an open .npz but its two JSON entries, read when accessed."""

    def __init__(self, z):
        self.z = z
        self.keys = [k for k in z.files if k not in ("__meta__", "__skeleton__")]

    def __iter__(self):
        return iter(self.keys)

    def __getitem__(self, key):
        return self.z[key]


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):  # not every file system lets a folder be fsync'ed
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def save(
    out_dir: str | Path,
    state: dict,
    *,
    step: int = 0,
    time: float = 0.0,
    run_id: str | None = None,
    scene_sha256: str | None = None,
) -> Path:
    """Write ``state`` (nested dicts of arrays, numbers, dataclasses) as the new checkpoint,
    verified before it replaces the current one, which becomes the previous (module
    docstring); returns its path."""
    arrays: dict[str, np.ndarray] = {}
    skeleton = json.dumps(_flatten(state, arrays))
    meta = {
        "format": FORMAT,
        "step": int(step),
        "time": float(time),
        "run_id": run_id,
        "scene_sha256": scene_sha256,
        **code_identity(),
    }
    meta["sha256"] = _digest(meta, skeleton, arrays)
    target = path_of(out_dir)
    folder = target.parent
    folder.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{FILE}.", suffix=".part", dir=folder)
    tmp = Path(tmp)
    try:
        os.fchmod(fd, file_mode())
        with os.fdopen(fd, "wb") as f:
            head = {"__meta__": np.array(json.dumps(meta)), "__skeleton__": np.array(skeleton)}
            np.savez(f, **head, **arrays)
            f.flush()
            os.fsync(f.fileno())
        read_verified(tmp, keep=False)  # what is on the disk, not what was meant to be
        if target.exists():  # keep the current one as the previous, then put the new one
            link = folder / f".{PREVIOUS}.{os.getpid()}.part"
            with contextlib.suppress(FileNotFoundError):
                link.unlink()
            os.link(target, link)
            os.replace(link, folder / PREVIOUS)
        os.replace(tmp, target)
        _fsync_dir(folder)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
    return target


def read_verified(path: str | Path, keep: bool = True) -> tuple[dict | None, dict]:
    """(state, meta) of the checkpoint file ``path``, its checksum verified; a
    :class:`CheckpointError` saying what is wrong otherwise (never a zip or NumPy error).
    ``keep=False``: verify only (state None; one array in memory at a time)."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"{path}: no such checkpoint")
    try:
        with np.load(path, allow_pickle=False) as z:
            if "__meta__" not in z.files or "__skeleton__" not in z.files:
                raise CheckpointError(
                    f"{path} has no checksum (written by an fsi before checkpoint format "
                    f"{FORMAT}, or not a checkpoint): it cannot be trusted"
                )
            meta = json.loads(str(z["__meta__"]))
            skeleton = str(z["__skeleton__"])
            entries = _Entries(z)
            arrays = {k: entries[k] for k in entries} if keep else entries
            ok = isinstance(meta, dict) and meta.get("sha256") == _digest(meta, skeleton, arrays)
    except _READ_ERRORS + (TypeError,) as err:
        size = path.stat().st_size
        raise CheckpointError(
            f"{path} is damaged ({size:,} bytes, not a whole checkpoint: "
            f"{type(err).__name__}: {err})"
        ) from None
    if not ok:
        raise CheckpointError(
            f"{path} is damaged: its SHA-256 does not match its content (changed after it "
            "was written)"
        )
    if not keep:
        return None, meta
    try:
        return _unflatten(json.loads(skeleton), arrays), meta
    except (ValueError, TypeError, KeyError, AttributeError, ImportError) as err:
        raise CheckpointError(f"{path} cannot be read by this fsi ({err})") from None


def load(out_dir: str | Path, which: str = "latest") -> dict:
    """The state saved by :func:`save`, its checksum verified (arrays as NumPy arrays)."""
    return read_verified(path_of(out_dir, which))[0]
