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

from fsi import driver, signals
from fsi import scene as scenes
from fsi.io import RunOutput
from fsi.io.report import PICTURE_ENTRIES, make_pictures

log = logging.getLogger("fsi")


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
    pictures: bool = True,
    observers=(),
) -> dict:
    """Run a scene; returns the summary that is also written to OUT/summary.json
    (``pictures``: then make the renders, the animation and report.html; ``observers``:
    `fsi.observers` the loop calls after every step, their results in summary["observers"]).

    The output is written beside OUT until the model is built (``RunOutput.start``), so a run
    that fails during set-up leaves an earlier run in OUT as it was.
    """
    with RunOutput(out_dir or default_output(scene), scene, force=force) as out:
        if not scene.has_fluid and scene.structure.analysis != "dynamic":
            if observers:
                raise scenes.SceneError(
                    f"{scene.name}: observers watch a time loop; structure.numerics.analysis = "
                    f"{scene.structure.analysis!r} has none (use 'dynamic')"
                )
            return _pictures(_run_structure_analysis(scene, out), out)
        t0 = time.perf_counter()
        model = driver.model_for(scene)
        setup_s = time.perf_counter() - t0
        # from the moment the run is in place a signal only asks the loop to stop (it then
        # writes the summary): raised there, it would leave a run folder without one
        with signals.polling():
            out.start()
            bar = Progress(scene.duration, progress)
            try:
                summary = driver.run_model(model, scene, out, bar, setup_s, observers=observers)
            finally:
                bar.close()
        return _pictures(summary, out) if pictures else summary


def _pictures(summary: dict, out: RunOutput) -> dict:
    """The renders, the animation and report.html of the finished run (fsi.io.report), made
    from its files; recorded in the manifest first, so that --force may replace them."""
    for name in PICTURE_ENTRIES:
        out.own(name)
    return {**summary, "pictures": make_pictures(out.directory, quiet=True)}


def resume(out_dir: str | Path, progress: bool = False) -> dict:
    """Continue a stopped run from OUT/checkpoint (fsi.io.checkpoint) to the scene's end."""
    from fsi.io import checkpoint

    out_dir = Path(out_dir)
    if not checkpoint.path_of(out_dir).is_file():
        raise scenes.SceneError(
            f"{out_dir}: no {checkpoint.FOLDER}/{checkpoint.FILE} to resume from (a run writes "
            "it when stopped by a signal and every output.checkpoint_interval minutes)"
        )
    scene = scenes.load(out_dir / "scene.resolved.toml")
    state = checkpoint.load(out_dir)
    out = RunOutput.resume(out_dir, scene, state["rows"], state["pvd"])
    t0 = time.perf_counter()
    model = driver.model_for(scene)
    model.restore_state(state["model"])
    setup_s = time.perf_counter() - t0
    log.info("resumed %s at t = %.6g s (step %d)", scene.name, model.time, model.steps)
    bar = Progress(scene.duration, progress)
    try:
        summary = driver.run_model(model, scene, out, bar, setup_s, loop=state["loop"])
    finally:
        bar.close()
    return _pictures(summary, out)


def _run_structure_analysis(scene: scenes.Scene, out: RunOutput) -> dict:
    """Statics or natural modes of the shells alone (no time loop)."""
    from fsi.structure.solver import ShellSolver

    t0 = time.perf_counter()
    model = ShellSolver(scene)
    setup_s = time.perf_counter() - t0
    out.start()
    status = "complete"
    try:
        results = model.run(out)
    except KeyboardInterrupt as err:
        status, results = "interrupted", {}
        if getattr(err, "signum", None) is not None:  # fsi.signals.Stop
            results["signal"] = err.args[0]
        log.warning("interrupted: writing what was computed")
    extra = {
        "status": status,
        "model": "structure",
        "analysis": scene.structure.analysis,
        "setup_time_s": setup_s,
        "particles": 0,
        **results,
        "plots": [],
    }
    return out.finish(extra)
