"""The output directory of one run (the contract in design.md, "What a run writes")::

    OUT/scene.resolved.toml   the scene with every default filled in (re-runnable as it is)
    OUT/summary.json          scene, version, wall time, steps, sizes, probe statistics, ...
    OUT/probes.csv            t, then one column per probe
    OUT/particles/*.vtu + particles.pvd
    OUT/shell/                written by the structure solver
    OUT/plots/*.png

Every file is written atomically. ``probes.csv`` is rewritten whole at each snapshot, so an
interrupted run keeps every row up to its last snapshot.
"""

from __future__ import annotations

import json
import math
import shutil
import time
from pathlib import Path

import numpy as np

import fsi
from fsi import scene as scenes
from fsi.io import toml_writer
from fsi.io.atomic import atomic_path, write_json, write_text
from fsi.io.vtk import PvdSeries


class OutputExistsError(FileExistsError):
    pass


class RunOutput:
    def __init__(self, directory: str | Path, scene: scenes.Scene, force: bool = False):
        self.directory = Path(directory)
        if self.directory.exists() and any(self.directory.iterdir()):
            if not force:
                raise OutputExistsError(
                    f"output directory {self.directory} exists and is not empty: "
                    "pass --force to overwrite it"
                )
            shutil.rmtree(self.directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.scene = scene
        self.started = time.perf_counter()
        self.probe_names = [p.name for p in scene.probes]
        self.rows: list[list[float]] = []
        self._particles: PvdSeries | None = None
        write_text(self.directory / "scene.resolved.toml", resolved_toml(scene))

    # -- time series ---------------------------------------------------------------------
    def probe_row(self, t: float, values: dict[str, float]) -> None:
        """One row of probes.csv: t and the value of every probe of the scene (NaN if absent)."""
        self.rows.append([float(t)] + [float(values.get(n, math.nan)) for n in self.probe_names])

    def flush_probes(self) -> None:
        with atomic_path(self.directory / "probes.csv") as tmp:
            with open(tmp, "w") as f:
                f.write(",".join(["t"] + self.probe_names) + "\n")
                for row in self.rows:
                    f.write(",".join(f"{v:.9g}" for v in row) + "\n")

    def particles(self, t: float, points: np.ndarray, fields: dict[str, np.ndarray]) -> Path:
        if self._particles is None:
            self._particles = PvdSeries(self.directory / "particles", "particles")
        path = self._particles.add(t, points, fields)
        self.flush_probes()
        return path

    # -- folders for the solvers -----------------------------------------------------------
    @property
    def shell_dir(self) -> Path:
        path = self.directory / "shell"
        path.mkdir(exist_ok=True)
        return path

    @property
    def plots_dir(self) -> Path:
        path = self.directory / "plots"
        path.mkdir(exist_ok=True)
        return path

    def atomic_path(self, path: str | Path):
        return atomic_path(path)

    # -- the end ---------------------------------------------------------------------------
    def probe_stats(self) -> dict[str, dict[str, float]]:
        if not self.rows:
            return {}
        data = np.array(self.rows)
        stats = {}
        for j, name in enumerate(self.probe_names, start=1):
            col, ok = data[:, j], np.isfinite(data[:, j])
            if not ok.any():
                continue
            t, v = data[ok, 0], col[ok]
            k = int(np.argmax(v))
            stats[name] = {
                "min": float(v.min()),
                "max": float(v.max()),
                "final": float(v[-1]),
                "t_at_max": float(t[k]),
            }
        return stats

    def finish(self, extra: dict) -> dict:
        """Write probes.csv and summary.json; returns the summary."""
        self.flush_probes()
        summary = {
            "scene": self.scene.name,
            "version": fsi.__version__,
            "wall_time_s": time.perf_counter() - self.started,
            "probes": self.probe_stats(),
            **extra,
        }
        write_json(self.directory / "summary.json", summary)
        return summary


def resolved_toml(scene: scenes.Scene) -> str:
    head = (
        f"# Resolved scene written by fsi {fsi.__version__}: every default filled in.\n"
        f"# Derived: {json.dumps(scenes.derived_dict(scene))}\n"
    )
    return head + toml_writer.dumps(scenes.to_dict(scene))
