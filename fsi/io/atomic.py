"""Atomic file output: write to a temporary name in the same folder, then rename.

A rename within one file system is atomic (POSIX ``rename(2)``), so a reader or an interrupted
run only ever sees the old file or the whole new one, never a partial file. The temporary name is
``.NAME.XXXX.part``; it is removed when the write fails or is interrupted (a stop signal is an
exception, fsi.signals), and a run directory's leftovers after a ``kill -9`` are recognised by
that pattern (:data:`PART_GLOB`) and removed by the next ``--force`` or ``--resume``.

Files get the mode ``0o666 & ~umask``, as ``open()`` would give them (``mkstemp`` alone gives
``0o600``, which keeps collaborators from reading the results).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path

PART_GLOB = ".*.part"
_lock = threading.Lock()


def _umask() -> int:
    with _lock:  # os.umask can only be read by setting it
        mask = os.umask(0o022)
        os.umask(mask)
    return mask


def file_mode() -> int:
    """The mode a new file gets under the current umask (0o666 & ~umask)."""
    return 0o666 & ~_umask()


def dir_mode() -> int:
    """The mode a new folder gets under the current umask (0o777 & ~umask)."""
    return 0o777 & ~_umask()


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it to ``path``, else remove it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    tmp_path = Path(tmp)
    try:
        os.fchmod(fd, file_mode())
        os.close(fd)
        yield tmp_path
        os.replace(tmp_path, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()


def write_text(path: str | Path, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def write_json(path: str | Path, data) -> None:
    """JSON (indented) written atomically; NumPy scalars and arrays become plain numbers/lists.

    JSON has no NaN or Infinity (RFC 8259 §6): non-finite numbers are written as ``null``.
    """
    import json

    write_text(path, json.dumps(finite_json(data), indent=1, allow_nan=False) + "\n")


def finite_json(obj):
    """``obj`` as plain JSON data: NumPy values made plain, non-finite floats made ``None``."""
    import math

    import numpy as np

    if isinstance(obj, dict):
        return {str(k): finite_json(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [finite_json(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return finite_json(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, Path):
        return str(obj)
    if obj is None or isinstance(obj, str | int | bool):
        return obj
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def write_csv(path: str | Path, rows: list, header: list[str] | None = None) -> None:
    """CSV written atomically: ``rows`` are dicts (header = their keys) or sequences (give it)."""
    import csv

    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as f:
            if rows and isinstance(rows[0], dict):
                writer = csv.DictWriter(f, fieldnames=list(rows[0]))
                writer.writeheader()
            else:
                writer = csv.writer(f)
                if header:
                    writer.writerow(header)
            writer.writerows(rows)
