"""The runner: builds only what a scene needs and drives it, writing the run's output.

    scene has                      fluid (SPH)   structure (FEM)   coupling
    rigid tank + liquid            yes           no                no
    tank with deformable walls     yes           yes               yes
    plate or shell alone           no            yes               no

The CLI, the demos and the tests all call :func:`run`.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

from fsi import scene as scenes
from fsi.io import RunOutput
from fsi.io.plots import particle_side_view, probe_plots

log = logging.getLogger("fsi")


class NotAvailableError(RuntimeError):
    """A part of the model that this version does not provide yet."""


def default_output(scene: scenes.Scene) -> Path:
    return scene.output.directory or Path("runs") / scene.name


def quick_variant(scene: scenes.Scene) -> scenes.Scene:
    """A cheap version of a scene for smoke runs: a tenth of the duration, spacing doubled."""
    overrides = {"scene.duration": max(min(scene.duration, 0.5), scene.duration / 10)}
    if scene.has_fluid:
        coarse = {**overrides, "fluid.numerics.spacing": 2 * scene.fluid.numerics.spacing}
        try:
            return scene.with_overrides(coarse)
        except scenes.SceneError:
            pass  # too coarse for this tank: keep the spacing
    return scene.with_overrides(overrides)


class Progress:
    """A progress bar over simulated time (tqdm) showing steps/s and the ETA.

    When the output is not a terminal (a log file, CI) the bar is replaced by a log line at
    every tenth of the simulated time.
    """

    def __init__(self, total: float, enabled: bool):
        self.bar = None
        self.total = total
        self.next_log = 0.1 * total
        self.start = time.perf_counter()
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(
                total=total,
                unit="s",
                mininterval=0.5,
                disable=None,  # no bar when the output is not a terminal (logs, CI)
                bar_format="{l_bar}{bar}| {n:.3f}/{total:.3f} s [{elapsed}<{remaining}{postfix}]",
            )

    def __call__(self, t: float, steps: int | None = None) -> None:
        if self.bar is None:
            return
        elapsed = time.perf_counter() - self.start
        rate = f"{steps} steps, {steps / max(elapsed, 1e-9):.0f} steps/s" if steps else ""
        if self.bar.disable:
            if t >= self.next_log:
                eta = elapsed * (self.total - t) / max(t, 1e-12)
                log.info("t = %.4g / %.4g s, %s, ETA %.0f s", t, self.total, rate, eta)
                self.next_log += 0.1 * self.total
            return
        self.bar.set_postfix_str(rate, refresh=False)
        self.bar.update(min(t, self.total) - self.bar.n)  # redraws at most every mininterval

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def run(
    scene: scenes.Scene,
    out_dir: str | Path | None = None,
    *,
    force: bool = False,
    progress: bool = False,
) -> dict:
    """Run a scene; returns the summary that is also written to OUT/summary.json."""
    if scene.is_coupled:
        raise NotAvailableError(
            "a tank with deformable walls needs the fluid-structure coupling (fsi/coupling), "
            "which is not available yet; make the walls rigid (remove [[wall]]) to run the "
            "fluid alone"
        )
    with RunOutput(out_dir or default_output(scene), scene, force=force) as out:
        if scene.has_fluid:
            return _run_fluid(scene, out, progress)
        return _run_structure(scene, out, progress)


def _run_fluid(scene: scenes.Scene, out: RunOutput, progress: bool) -> dict:
    from fsi.fluid.solver import FluidSolver

    t0 = time.perf_counter()
    solver = FluidSolver(scene)
    setup_s = time.perf_counter() - t0
    out.start()
    log.info("fluid: %d fluid + %d boundary particles", solver.n_fluid, solver.n_boundary)
    bar = Progress(scene.duration, progress)
    every, snap_every = scene.output.probe_interval, scene.output.interval
    next_probe, next_snap = 0.0, 0.0
    status = "complete"
    eps = 1e-9 * scene.duration
    t_loop = time.perf_counter()
    try:
        while True:
            t = solver.time
            if t >= next_probe - eps:
                out.probe_row(t, solver.probe_values())
                next_probe = t + every if every > 0 else t
            if t >= next_snap - eps:
                out.particles(t, *solver.snapshot())
                while next_snap <= t + eps:
                    next_snap += snap_every
            if t >= scene.duration - eps:
                break
            solver.step()
            bar(solver.time, solver.n_steps)
    except KeyboardInterrupt:
        status = "interrupted"
        log.warning("interrupted at t = %.4f s: writing what was computed", solver.time)
    finally:
        bar.close()
    loop_s = time.perf_counter() - t_loop
    points, fields = solver.snapshot()
    plots = probe_plots(out.rows, scene.probes, out.plots_dir, scene.tank.fill_depth)
    plots.append(particle_side_view(points, fields, solver.time, out.plots_dir / "final_state.png"))
    extra = {
        "status": status,
        "model": "fluid",
        "dimension": scene.dimension,
        "time": solver.time,
        "steps": solver.n_steps,
        "particles": solver.n_fluid + solver.n_boundary,
        "dofs": 0,
        "setup_time_s": setup_s,
        "loop_time_s": loop_s,
        "derived": scenes.derived_dict(scene),
        **solver.summary(),
        "plots": [str(p.relative_to(out.directory)) for p in plots],
        "probes": _with_amplitudes(out.probe_stats(), scene),
    }
    return out.finish(extra)


def _with_amplitudes(stats: dict, scene: scenes.Scene) -> dict:
    """A_max: the highest level at each elevation gauge above the still-water level."""
    for p in scene.probes:
        if p.kind == "elevation" and p.name in stats:
            stats[p.name]["A_max"] = stats[p.name]["max"] - scene.tank.fill_depth
    return stats


def _run_structure(scene: scenes.Scene, out: RunOutput, progress: bool) -> dict:
    from fsi.structure.solver import ShellSolver

    t0 = time.perf_counter()
    model = ShellSolver(scene)
    setup_s = time.perf_counter() - t0
    out.start()
    dynamic = scene.structure.analysis == "dynamic"
    bar = Progress(scene.duration, progress and dynamic)
    status = "complete"
    try:
        results = model.run(out, progress=bar)
    except KeyboardInterrupt:
        status, results = "interrupted", {}
        log.warning("interrupted: writing what was computed")
    finally:
        bar.close()
    plots = probe_plots(out.rows, scene.probes, out.plots_dir) if dynamic else []
    extra = {
        "status": status,
        "model": "structure",
        "analysis": scene.structure.analysis,
        "setup_time_s": setup_s,
        "particles": 0,
        **results,
        "plots": [str(p.relative_to(out.directory)) for p in plots],
    }
    return out.finish(extra)
