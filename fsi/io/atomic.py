"""Atomic file output: write to a temporary name in the same folder, then rename.

A rename within one file system is atomic (POSIX ``rename(2)``), so a reader or an interrupted
run only ever sees the old file or the whole new one, never a partial file.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it to ``path``, else remove it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.replace(tmp_path, path)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def write_text(path: str | Path, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def write_json(path: str | Path, data) -> None:
    """JSON (indented) written atomically; NumPy scalars and arrays become plain numbers/lists."""
    import json

    write_text(path, json.dumps(data, indent=1, default=_plain) + "\n")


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


def _plain(obj):
    import numpy as np

    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")
