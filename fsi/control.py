"""What the time loop (``fsi.driver.drive``) does between steps besides stepping: the
divergence guard, stop signals, probe flushes and checkpoints.

    before_step   keep the state as the last good one (fluid arrays, structure displacements)
    after_step    check it (fsi.guard); a stop signal or a due checkpoint writes the checkpoint
                  of the state just reached, before its probe row (where a resumed loop starts);
                  True: stop the loop
    tick          probe rows to probes.csv at least every second of wall time
    diverged      put the last good state back and write it as the final snapshot

The checkpoint holds ``model.save_state()``, the loop's next probe and snapshot times, the
probe rows and the particle series so far, with the step, the time, the run's id and the hash
of its scene.resolved.toml that it belongs to (fsi.io.checkpoint).
"""

from __future__ import annotations

import logging
import signal
import time

import numpy as np

from fsi import guard as guards
from fsi import signals
from fsi.io import checkpoint

log = logging.getLogger("fsi")

FLUSH_S = 1.0  # probe rows reach probes.csv at least this often (wall time)


def fluid_solver(model):
    """The FluidSolver inside a driver model, or None."""
    f = getattr(model, "fluid", None)
    f = getattr(f, "fluid", f)  # CoupledModel.fluid is a FluidModel
    return f if hasattr(f, "pos") else None


def shell_model(model):
    """The driver's StructureModel inside a model (its shell output series), or None."""
    if hasattr(model, "series_entries"):
        return model
    inner = getattr(model, "structure", None)
    return inner if hasattr(inner, "series_entries") else None


def structure_solver(model):
    s = getattr(model, "structure", None)
    s = getattr(s, "structure", s)  # CoupledModel.structure is a StructureModel
    return s if hasattr(s, "parts") else None


class LoopControl:
    def __init__(self, model, scene, out):
        self.scene, self.out = scene, out
        self.fluid = fluid_solver(model)
        self.structure = structure_solver(model)
        self.guard = guards.FluidGuard(self.fluid, scene) if self.fluid is not None else None
        self._d_good: dict[str, np.ndarray] = {}
        self.ckpt_every = 60.0 * scene.output.checkpoint_interval
        self.last_flush = self.last_ckpt = time.perf_counter()
        self.error: guards.Diverged | None = None
        self.signal: str | None = None
        self.checkpoints = 0
        self.last_snapshot = -float("inf")
        self.good_time = 0.0
        self._scene_sha256: str | None = None

    # -- per step -------------------------------------------------------------------------------
    def tick(self, snapshot_time: float | None = None) -> None:
        """After the probe row and snapshot at t (``snapshot_time``: t if one was written)."""
        if snapshot_time is not None:
            self.last_snapshot = snapshot_time
        now = time.perf_counter()
        if now - self.last_flush >= FLUSH_S:
            self.out.flush_probes()
            self.last_flush = now

    def _displacements(self):
        for p in self.structure.parts if self.structure is not None else []:
            if p.integrator is not None:
                yield p, p.integrator.d.array

    def before_step(self, model) -> None:
        if self.guard is not None:
            self.guard.keep(self.fluid)
        for p, d in self._displacements():
            good = self._d_good.get(p.name)
            if good is None or good.shape != d.shape:
                self._d_good[p.name] = d.copy()
            else:
                np.copyto(good, d)
        self.good_time = model.time

    def check(self, model) -> None:
        if self.guard is not None:
            self.guard.check(self.fluid)
        for p, d in self._displacements():
            if not np.isfinite(d.sum()):
                raise guards.Diverged(
                    "nonfinite",
                    f"non-finite displacement of {p.name!r} at t = {model.time:.6g} s "
                    f"(step {model.steps})",
                    part=p.name,
                    time=float(model.time),
                    step=int(model.steps),
                    last_good_time=float(self.good_time),
                )

    def after_step(self, model, loop: dict) -> bool:
        self.check(model)
        stop = signals.requested()
        now = time.perf_counter()
        if stop is not None or (self.ckpt_every > 0 and now - self.last_ckpt >= self.ckpt_every):
            with signals.deferred():
                self.save(model, loop)
            self.last_ckpt = now
        if stop is not None:
            self.signal = signal.Signals(stop).name
            log.warning("stopped by %s at t = %.6g s: checkpoint written", self.signal, model.time)
            return True
        return False

    def save(self, model, loop: dict) -> None:
        self.out.own(checkpoint.FOLDER)
        state = {
            "model": model.save_state(),
            "loop": loop,
            # one float array, not JSON: a checkpoint's JSON stays small however long the run
            "rows": np.array(self.out.rows, dtype=np.float64),
            "pvd": self.out.pvd_entries(),
            "shell_pvd": shell_model(model).series_entries() if shell_model(model) else {},
        }
        if self._scene_sha256 is None:
            self._scene_sha256 = checkpoint.scene_sha256(self.out.directory / "scene.resolved.toml")
        checkpoint.save(
            self.out.directory,
            state,
            step=model.steps,
            time=model.time,
            run_id=getattr(self.out, "run_id", None),
            scene_sha256=self._scene_sha256,
        )
        self.checkpoints += 1

    # -- a divergence ---------------------------------------------------------------------------
    def diverged(self, model, err: guards.Diverged) -> None:
        """Record it; put the last good state back and write it as the final snapshot."""
        self.error = err
        if err.reason == "newton" and self.structure is not None:  # where the walls yield
            from fsi.structure.collapse import yielding

            plastic = [p for p in self.structure.parts if p.plastic is not None]
            if plastic:
                err.diagnostics["yielding"] = {p.name: yielding(p) for p in plastic}
        log.error("diverged: %s", err.message)
        if self.guard is not None:
            self.guard.restore_good(self.fluid)
        for p, d in self._displacements():
            if p.name in self._d_good:
                d[:] = self._d_good[p.name]
        if self.good_time > self.last_snapshot:  # not written yet (a series takes each t once)
            with signals.deferred():
                model.snapshot(self.out, self.good_time)

    def summary(self) -> dict:
        out: dict = {"checkpoints": self.checkpoints}
        if self.guard is not None:
            out["guard"] = self.guard.summary()
        if self.error is not None:
            out["status"] = "diverged"
            out["diverged"] = self.error.as_dict()
        if self.signal is not None:
            out["status"] = "interrupted"
            out["signal"] = self.signal
            out["resume"] = f"fsi run --resume {self.out.directory}"
        return out
