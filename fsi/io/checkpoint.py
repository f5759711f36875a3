"""Checkpoint and resume of a fluid run: the full state in one file, ``OUT/checkpoint/state.npz``.

What is saved is everything a later step reads, in the storage order the solver holds it, so
that the resumed run repeats the uninterrupted one bit for bit (same thread count): the
particle arrays (``fsi.fluid.solver._ARRAYS``), the positions at the last sort (``pos_sorted``:
they decide when the next sort happens), the neighbour list (``nbr``, ``count``, ``cell``,
``start``), the counters (time, steps, interactions, MLS fallbacks, Δt figures), the loop's
next probe and snapshot times and the particle series written so far, and the probe rows.
There is nothing random to save. The file is written atomically (``fsi.io.atomic``), so a
stop at any moment leaves the previous checkpoint or the new one, whole.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from fsi.io.atomic import atomic_path

FOLDER = "checkpoint"
FILE = "state.npz"
_SOLVER_ARRAYS = ("pos", "vel", "rho", "ene", "mass", "kind", "side", "pid", "pos_sorted")
_SEARCH_ARRAYS = ("nbr", "count", "cell", "start")
_SCALARS = (
    "time",
    "n_steps",
    "interactions",
    "run_time_s",
    "n_reinit_fallback",
    "last_dt",
    "min_dt",
    "n_rebuilds",
)


def path_of(out_dir: str | Path) -> Path:
    return Path(out_dir) / FOLDER / FILE


def save(out_dir: str | Path, solver, loop: dict, rows: list[list[float]]) -> Path:
    """Write the checkpoint of ``solver`` with the loop state and probe rows; returns its path."""
    arrays = {f"s_{k}": getattr(solver, k) for k in _SOLVER_ARRAYS}
    arrays.update({f"n_{k}": getattr(solver.search, k) for k in _SEARCH_ARRAYS})
    arrays["rows"] = np.array(rows, dtype=float) if rows else np.zeros((0, 0))
    meta = {k: getattr(solver, k) for k in _SCALARS}
    meta["stale"] = bool(solver._stale)
    meta["loop"] = loop
    arrays["meta"] = np.array(json.dumps(meta))
    target = path_of(out_dir)
    with atomic_path(target) as tmp:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)
    return target


def load(out_dir: str | Path) -> dict:
    """The checkpoint as {"arrays", "search", "meta", "rows"} (plain NumPy, no pickles)."""
    with np.load(path_of(out_dir), allow_pickle=False) as z:
        data = {k: z[k] for k in z.files}
    meta = json.loads(str(data.pop("meta")))
    rows = data.pop("rows").tolist()
    return {
        "arrays": {k[2:]: v for k, v in data.items() if k.startswith("s_")},
        "search": {k[2:]: v for k, v in data.items() if k.startswith("n_")},
        "meta": meta,
        "rows": rows,
    }


def restore(solver, state: dict) -> dict:
    """Put a checkpoint into a freshly built solver of the same scene; returns the loop state."""
    for k, v in state["arrays"].items():
        cur = getattr(solver, k)
        if cur.shape != v.shape or cur.dtype != v.dtype:
            raise ValueError(f"checkpoint array {k} {v.shape} does not fit this scene {cur.shape}")
        setattr(solver, k, np.ascontiguousarray(v))
    for k, v in state["search"].items():
        setattr(solver.search, k, np.ascontiguousarray(v))
    meta = state["meta"]
    for k in _SCALARS:
        setattr(solver, k, meta[k])
    solver._stale = meta["stale"]
    solver._slot = None
    return meta["loop"]
