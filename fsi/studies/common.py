"""What the studies share: the seed scenes they build on, running their cases, and reading a
case's run folder back.

A study is a set of cases (a name, a scene, the observers that measure it) run through
`fsi.run.run`, i.e. through the one time loop `fsi.driver.drive`, each into an ordinary run
folder OUT/<name> (scene.resolved.toml, probes.csv, summary.json with the observers' results),
followed by the study's own arithmetic on what the cases measured.

The paper's deformable tank is built here from a dict through the public scene API
(`fsi.scene.from_dict`), not read from the repository's scenes/deformable_tank.toml: the package
then works wherever it is installed, and tests/test_studies_common.py keeps the two equal.
"""

from __future__ import annotations

from pathlib import Path

from fsi import scene as scenes

_WALL = {"thickness": 0.11034, "material": {"E": 5.0e9, "nu": 0.3, "density": 7860.0},
         "elements": 160}  # fmt: skip
# the paper's deformable tank (scenes/deformable_tank.toml, whose comments give the reasons)
PAPER_TANK = {
    "scene": {"name": "deformable_tank", "dimension": 3, "duration": 10.0},
    "tank": {"length": 5.0, "width": 5.5, "height": 8.0, "fill_depth": 4.0},
    "fluid": {"density": 1000.0, "viscosity": 1.0e-6, "gravity": 9.81,
              "numerics": {"spacing": 0.2, "h_ratio": 1.5, "kernel": "wendland",
                           "density_diffusion": 0.1}},
    "excitation": {"kind": "harmonic", "amplitude_g": 0.05, "frequency_ratio": 1.0,
                   "direction": "x"},
    "wall": [
        {"side": "x-", **_WALL, "supports": {"bottom": "clamped", "left": "clamped",
                                             "right": "clamped", "top": "free"}},
        {"side": "x+", **_WALL},
    ],
    "structure": {"numerics": {"analysis": "dynamic", "time_step": 0.005}},
    "probe": [
        {"name": "gauge_right", "kind": "elevation", "position": [5.0, 2.75, 0.0]},
        {"name": "wall_top_centre", "kind": "displacement", "shell": "x+",
         "position": [5.05517, 2.75, 8.0], "component": "x"},
        {"name": "wall_top_centre_left", "kind": "displacement", "shell": "x-",
         "position": [-0.05517, 2.75, 8.0], "component": "x"},
        {"name": "wall_bulge", "kind": "displacement", "shell": "x+",
         "position": [5.05517, 2.75, 3.0], "component": "x"},
        {"name": "force_right", "kind": "force", "shell": "x+", "component": "x"},
        {"name": "force_left", "kind": "force", "shell": "x-", "component": "x"},
    ],
    "output": {"interval": 0.2},
}  # fmt: skip


def paper_tank(overrides: dict | None = None) -> scenes.Scene:
    """The paper's deformable tank (5.0 × 5.5 × 8.0 m, 4 m of water, the two Table 1 walls),
    with dotted ``overrides`` (`Scene.with_overrides`)."""
    scene = scenes.from_dict(PAPER_TANK)
    return scene.with_overrides(overrides) if overrides else scene


def run_cases(cases, out_dir: Path, args=None) -> list:
    """Run a study's cases on the sweep (`fsi.sweep.run_cases`: a Dask cluster, one
    single-threaded worker per case; the cluster and --resume from the study's options
    `fsi.sweep.add_cluster_arguments`); each an ordinary run folder OUT/<name>, a complete one
    read again instead of repeated. Returns their `fsi.sweep.CaseResult`s."""
    from fsi import sweep

    cluster = sweep.cluster_from_args(args) if args is not None else None
    resume = bool(getattr(args, "resume", False))
    return sweep.run_cases(cases, out_dir, cluster=cluster, resume=resume, progress=False)


def summaries(results) -> list[dict]:
    """The summaries of cases that all ran to their end (complete, or diverged: a result);
    a case that failed or was stopped is an error that names it and says why."""
    bad = [r for r in results if r.status not in ("complete", "diverged", "skipped")]
    if bad:
        lines = "; ".join(f"{r.name}: {r.status} ({r.error})" for r in bad)
        raise RuntimeError(f"{len(bad)} of {len(results)} cases did not finish: {lines}")
    return [r.summary for r in results]
