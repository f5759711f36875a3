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


def resume(out_dir: str | Path, progress: bool = False) -> dict:
    """Continue a stopped fluid run from OUT/checkpoint (see fsi.io.checkpoint)."""
    from fsi.io import checkpoint

    out_dir = Path(out_dir)
    if not checkpoint.path_of(out_dir).is_file():
        raise scenes.SceneError(
            f"{out_dir}: no {checkpoint.FOLDER}/{checkpoint.FILE} to resume from (only a fluid "
            "run that was stopped, or ran past output.checkpoint_interval, has one)"
        )
    scene = scenes.load(out_dir / "scene.resolved.toml")
    state = checkpoint.load(out_dir)
    out = RunOutput.resume(out_dir, scene, state["rows"], state["meta"]["loop"]["pvd"])
    return _run_fluid(scene, out, progress, state=state)


_FLUSH_S = 1.0  # probe rows reach probes.csv at least this often (wall time)


def _run_fluid(scene: scenes.Scene, out: RunOutput, progress: bool, state=None) -> dict:
    """The fluid time loop: probes, snapshots, the divergence guard, signals, checkpoints.

    Order within one pass: probe row and snapshot at t; stop at the end; keep the state as the
    last good one, step, check it (fsi.guard); then a stop signal or a due checkpoint writes
    the checkpoint of the state just reached, before its probe row, which is where the loop of
    a resumed run starts.
    """
    from fsi import guard as guards
    from fsi import signals
    from fsi.fluid.solver import FluidSolver
    from fsi.io import checkpoint

    t0 = time.perf_counter()
    solver = FluidSolver(scene)
    every, snap_every = scene.output.probe_interval, scene.output.interval
    next_probe, next_snap = 0.0, 0.0
    if state is not None:
        loop = checkpoint.restore(solver, state)
        next_probe, next_snap = loop["next_probe"], loop["next_snap"]
        log.info("resumed at t = %.6g s (step %d)", solver.time, solver.n_steps)
    setup_s = time.perf_counter() - t0
    out.start()
    log.info("fluid: %d fluid + %d boundary particles", solver.n_fluid, solver.n_boundary)
    bar = Progress(scene.duration, progress)
    guard = guards.FluidGuard(solver, scene)
    status, diverged, stop = "complete", None, None
    eps = 1e-9 * scene.duration
    t_loop = last_flush = last_ckpt = time.perf_counter()
    ckpt_every = 60.0 * scene.output.checkpoint_interval

    def save_checkpoint():
        loop = {"next_probe": next_probe, "next_snap": next_snap, "pvd": out.pvd_entries()}
        out.own(checkpoint.FOLDER)
        checkpoint.save(out.directory, solver, loop, out.rows)

    try:
        with signals.polling():
            while True:
                t = solver.time
                if t >= next_probe - eps:
                    out.probe_row(t, solver.probe_values())
                    next_probe = t + every if every > 0 else t
                if t >= next_snap - eps:
                    out.particles(t, *solver.snapshot())
                    while next_snap <= t + eps:
                        next_snap += snap_every
                now = time.perf_counter()
                if now - last_flush >= _FLUSH_S:
                    out.flush_probes()
                    last_flush = now
                if t >= scene.duration - eps:
                    break
                guard.keep(solver)
                solver.step()
                guard.check(solver)
                bar(solver.time, solver.n_steps)
                stop = signals.requested()
                if stop is not None or (ckpt_every > 0 and now - last_ckpt >= ckpt_every):
                    with signals.deferred():
                        save_checkpoint()
                    last_ckpt = now
                if stop is not None:
                    status = "interrupted"
                    log.warning("stopped at t = %.4f s: checkpoint written", solver.time)
                    break
    except guards.Diverged as err:
        status, diverged = "diverged", err
        log.error("diverged: %s", err.message)
        guard.restore_good(solver)
    except KeyboardInterrupt:  # a library caller without fsi.signals.install()
        status = "interrupted"
        log.warning("interrupted at t = %.4f s: writing what was computed", solver.time)
    finally:
        bar.close()
    loop_s = time.perf_counter() - t_loop
    with signals.deferred():
        points, fields = solver.snapshot()
        if diverged is not None:  # the last good state as the final snapshot
            out.particles(solver.time, points, fields)
        plots = probe_plots(out.rows, scene.probes, out.plots_dir, scene.tank.fill_depth)
        final = out.plots_dir / "final_state.png"
        plots.append(particle_side_view(points, fields, solver.time, final))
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
            "guard": guard.summary(),
            "plots": [str(p.relative_to(out.directory)) for p in plots],
            "probes": _with_amplitudes(out.probe_stats(), scene),
            "directory": str(out.directory),
        }
        if diverged is not None:
            extra["diverged"] = diverged.as_dict()
        if stop is not None:
            extra["signal"] = _signal_name(stop)
            extra["resume"] = f"fsi run --resume {out.directory}"
        return out.finish(extra)


def _signal_name(signum: int) -> str:
    import signal

    return signal.Signals(signum).name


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
    status, diverged = "complete", None
    try:
        results = model.run(out, progress=bar)
    except KeyboardInterrupt as err:
        status, results = "interrupted", {}
        if getattr(err, "signum", None) is not None:
            results["signal"] = _signal_name(err.signum)
        log.warning("interrupted: writing what was computed")
    except RuntimeError as err:
        from fsi.guard import newton_failure

        diverged = newton_failure(err, getattr(model, "t", None))
        if diverged is None:
            raise
        status, results = "diverged", {"diverged": diverged.as_dict()}
        log.error("diverged: %s", diverged.message)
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
