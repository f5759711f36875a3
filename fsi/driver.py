"""One time loop for every scene kind: the fluid alone, the structure alone, or both coupled.

A *model* adapts a solver to the loop: it advances by its natural step (`step`), knows its time,
gives its probe values, writes its snapshots and, at the end, its summary and plots:

    FluidModel       FluidSolver; one SPH step (Δt of eq. 12)
    StructureModel   ShellSolver in dynamics; one Newmark step (structure.numerics.time_step)
    CoupledModel     FluidSolver + ShellSolver through fsi.coupling; one structure step, the
                     fluid sub-cycling inside it

`drive` runs the loop: probe rows every ``output.probe_interval`` of simulated time (0: every
step), snapshots every ``output.interval``, a progress bar, the observers of `fsi.observers`
after every step (what a study measures; one of them may end the run), and Ctrl-C stops it
cleanly with whatever was computed written whole (the particle snapshots are written by a
background thread, `fsi.io.background`, joined before the loop returns). Without an output
(``out=None``) it only steps and observes: a study's measurement that needs no run folder. With a
:class:`fsi.control.LoopControl` (``run_model`` gives one) it also guards against divergence,
stops on SIGINT/SIGTERM between two steps, flushes the probe rows every second and writes
checkpoints (``fsi run --resume``).
"""

from __future__ import annotations

import dataclasses
import logging
import sys
import time

import numpy as np

from fsi import scene as scenes
from fsi.io.plots import energy_plot, particle_side_view, probe_plots

log = logging.getLogger("fsi")


class FluidModel:
    """The SPH fluid of a rigid tank."""

    kind = "fluid"
    stopped_by: str | None = None  # the observer that ended the loop (drive)

    def __init__(self, scene, fluid=None):
        from fsi.fluid.solver import FluidSolver

        self.scene = scene
        self.fluid = fluid if fluid is not None else FluidSolver(scene)
        log.info(
            "fluid: %d fluid + %d boundary particles", self.fluid.n_fluid, self.fluid.n_boundary
        )

    @property
    def time(self) -> float:
        return self.fluid.time

    @property
    def steps(self) -> int:
        return self.fluid.n_steps

    def step(self) -> None:
        self.fluid.step()

    def work(self) -> tuple[int, int]:
        return self.fluid.work()

    def probe_values(self) -> dict[str, float]:
        return self.fluid.probe_values()

    def snapshot(self, out, t: float) -> None:
        out.particles(t, *self.fluid.snapshot())

    def close(self) -> None:
        pass

    def plots(self, out) -> list:
        points, fields = self.fluid.snapshot()
        path = out.plots_dir / "final_state.png"
        return [particle_side_view(points, fields, self.fluid.time, path)]

    def summary(self) -> dict:
        f = self.fluid
        return {
            "model": "fluid",
            "dimension": self.scene.dimension,
            "particles": f.n_fluid + f.n_boundary,
            "dofs": 0,
            **f.summary(),
        }

    def save_state(self) -> dict:
        return self.fluid.save_state()

    def restore_state(self, state: dict) -> None:
        self.fluid.restore_state(state)


class StructureModel:
    """The shells and walls of a scene in Newmark dynamics."""

    kind = "structure"
    stopped_by: str | None = None  # the observer that ended the loop (drive)

    def __init__(self, scene, structure=None, initial=None):
        """``initial(structure)`` sets the initial state instead of `setup_dynamics` (the
        coupling's hydrostatic initial state)."""
        from fsi.structure.solver import ShellSolver

        self.scene = scene
        self.structure = structure if structure is not None else ShellSolver(scene)
        (initial or ShellSolver.setup_dynamics)(self.structure)
        self.n = 0
        self._series = None
        self._e0 = {p.name: p.integrator.energies() for p in self.structure.parts}

    @property
    def time(self) -> float:
        return self.structure.time

    @property
    def steps(self) -> int:
        return self.n

    def step(self) -> None:
        self.structure.advance(self.structure.time_step)
        self.n += 1

    def probe_values(self) -> dict[str, float]:
        return self.structure.probe_values()

    def snapshot(self, out, t: float) -> None:
        from fsi.io.shell import ShellSeries

        if self._series is None:
            self._series = {
                p.name: ShellSeries(p.model, out.shell_dir, f"{p.name}.xdmf")
                for p in self.structure.parts
            }
        for p in self.structure.parts:
            extra = [p.pressure] if p.pressure is not None else []
            self._series[p.name].write(t, p.integrator.function("d"), extra)

    def close(self) -> None:
        for s in (self._series or {}).values():
            s.close()

    def series_entries(self) -> dict:
        """The (t, file) entries of each part's VTU series so far (for a checkpoint)."""
        return {k: [list(e) for e in s.vtu.entries] for k, s in (self._series or {}).items()}

    def resume_series(self, out, entries: dict) -> None:
        """Continue the VTU series of a resumed run after ``entries`` (its checkpoint's); the
        XDMF file holds the snapshots from the resume on."""
        from fsi.io.shell import ShellSeries

        self._series = {}
        for p in self.structure.parts:
            series = ShellSeries(p.model, out.shell_dir, f"{p.name}.xdmf")
            series.vtu.entries = [(float(t), str(f)) for t, f in entries.get(p.name, [])]
            self._series[p.name] = series

    def plots(self, out) -> list:
        return []

    def summary(self) -> dict:
        parts = {}
        for p in self.structure.parts:
            parts[p.name] = {
                "dofs": p.model.num_dofs(),
                "energy_initial": self._e0[p.name],
                "energy_final": p.integrator.energies(),
                "newton_iterations": p.integrator.newton_its,
            }
        return {
            "model": "structure",
            "analysis": "dynamic",
            "particles": 0,
            "dofs": self.structure.num_dofs(),
            "time_step_s": self.structure.time_step,
            "parts": parts,
        }

    def save_state(self) -> dict:
        return {"structure": self.structure.save_state(), "n": self.n}

    def restore_state(self, state: dict) -> None:
        self.structure.restore_state(state["structure"])
        self.n = state["n"]


class CoupledModel:
    """The fluid and the deformable walls of a tank, coupled (`fsi.coupling.scheme`)."""

    kind = "coupled"
    stopped_by: str | None = None  # the observer that ended the loop (drive)

    def __init__(self, scene):
        from fsi.coupling.scheme import CoupledScheme
        from fsi.fluid.solver import FluidSolver
        from fsi.structure.parts import joined
        from fsi.structure.solver import ShellSolver

        self.scene = scene
        self.fluid = FluidModel(scene, FluidSolver(scene))
        structure = ShellSolver(scene)
        sides = [w.side for w in scene.walls]
        joins = {}
        if joined(scene):  # a cylinder tank's wall and bottom: one shell, one wet surface
            sides = [s for s in sides if s != "bottom"]
            joins = {"wall": ("wall", "bottom")}
        both = [wp.name for wp in scene.wet_parts]  # wet on both faces (fsi.coupling.transfer)
        self.scheme = CoupledScheme(
            self.fluid.fluid, structure, sides + both, scene.coupling, both=both,
            spacing=scene.fluid.numerics.spacing, joins=joins,
        )  # fmt: skip
        self.structure = StructureModel(
            scene, structure, initial=lambda _: self.scheme.initialise()
        )
        parts = structure.parts
        self.static = {
            p.name: self.structure.structure._describe(p, p._w0) for p in parts if p._w0 is not None
        }
        self.conservation: list[dict] = []
        self._forces = {}

    @property
    def time(self) -> float:
        return self.scheme.time

    @property
    def steps(self) -> int:
        return self.scheme.steps

    def step(self) -> None:
        self.scheme.step()
        self.structure.n += 1
        self._forces = {}

    def work(self) -> tuple[int, int]:
        return self.fluid.work()

    def _force_values(self) -> dict:
        if not self._forces:
            self._forces = self.scheme.forces()
        return self._forces

    def probe_values(self) -> dict[str, float]:
        vals = {**self.fluid.probe_values(), **self.structure.probe_values()}
        forces = [p for p in self.scene.probes if p.kind == "force"]
        if forces:
            fr = self._force_values()
            for p in forces:
                side = p.shell or self.scene.walls[0].side
                vec = fr[side]["integral"]
                comp = {"x": 0, "y": 1, "z": 2}.get(p.component)
                vals[p.name] = float(np.linalg.norm(vec) if comp is None else vec[comp])
        return vals

    def snapshot(self, out, t: float) -> None:
        self.fluid.snapshot(out, t)
        self.structure.snapshot(out, t)
        fr = self._force_values()
        self.conservation.append(
            {"t": t, **{s: {k: v.tolist() for k, v in f.items()} for s, f in fr.items()}}
        )

    def close(self) -> None:
        self.structure.close()

    def plots(self, out) -> list:
        return self.fluid.plots(out)

    def summary(self) -> dict:
        sch = self.scheme
        timers = dict(sch.timers)
        total = sum(timers.values())
        split = {k: v / total for k, v in timers.items()} if total > 0 else {}
        fl = self.fluid.summary()
        st = self.structure.summary()
        return {
            **fl,
            "model": "coupled",
            "dofs": st["dofs"],
            "scheme": self.scene.coupling.scheme,
            "structure_time_step_s": sch.dt,
            "structure_steps": sch.steps,
            "implicit_iterations": _stats(sch.iterations),
            "cost_s": timers,
            "cost_fraction": split,
            "coupling_setup_s": sch.setup_s,
            "static_initial_state": self.static,
            "structure_parts": st["parts"],
            "force_balance": _force_balance(self.conservation),
        }

    def save_state(self) -> dict:
        return {"scheme": self.scheme.save_state(), "n": self.structure.n}

    def restore_state(self, state: dict) -> None:
        self.scheme.restore_state(state["scheme"])
        self.structure.n = state["n"]
        self._forces = {}


def _stats(values: list[int]) -> dict:
    if not values:
        return {}
    a = np.asarray(values)
    return {"mean": float(a.mean()), "max": int(a.max()), "total": int(a.sum())}


def _force_balance(records: list[dict]) -> dict:
    """Worst relative gaps over the snapshots: nodal vs integral (round-off) and structure vs
    fluid (the discretisation error of the wall pressure), per side."""
    out = {}
    for rec in records:
        for side, f in rec.items():
            if side == "t":
                continue
            nodal, integ, fluid = (np.asarray(f[k]) for k in ("nodal", "integral", "fluid"))
            scale = max(np.linalg.norm(integ), 1e-300)
            o = out.setdefault(side, {"nodal_vs_integral": 0.0, "structure_vs_fluid": 0.0})
            o["nodal_vs_integral"] = max(
                o["nodal_vs_integral"], np.linalg.norm(nodal - integ) / scale
            )
            o["structure_vs_fluid"] = max(
                o["structure_vs_fluid"], np.linalg.norm(integ - fluid) / scale
            )
            o["last"] = {"t": rec["t"], "structure": integ.tolist(), "fluid": fluid.tolist()}
    return out


def model_for(scene):
    """The cheapest model that represents the scene (design.md's table)."""
    if scene.is_coupled:
        return CoupledModel(scene)
    if scene.has_fluid:
        return FluidModel(scene)
    return StructureModel(scene)


def drive(
    model, scene, out, progress=None, control=None, loop=None, observers=(), threads=None
) -> str:
    """The time loop (module docstring); returns "complete", "interrupted" or "diverged".
    Without a run folder ``out`` (a study's run in memory) an interrupt is raised on to the
    caller: the observers' records stop short, and a study would take them for the whole run.

    ``loop``: the next probe and snapshot times of a resumed run (from its checkpoint).
    ``observers``: `fsi.observers.Observer`s, started here and called after every step; one
    that returns True ends the run there ("complete": the study has what it asked for, its
    name in ``model.stopped_by``). Their results: `observed`.
    ``threads``: the `fsi.threads.ThreadPolicy` that sets the Numba thread count of every
    step (default: the scene's ``fluid.numerics.threads``); the count before is given back.
    """
    from contextlib import nullcontext

    from fsi import guard, signals
    from fsi import threads as thread_policy

    policy = thread_policy.for_scene(scene) if threads is None else threads
    writer = getattr(out, "writer", None)  # the snapshot writer's steps time it, not the machine
    if writer is not None:
        policy.busy = lambda: writer.pending() > 0
    policy.work = getattr(model, "work", None)  # steps classed by their rebuilds (fsi.threads)
    policy.start()

    every, snap_every = scene.output.probe_interval, scene.output.interval
    next_probe, next_snap = (loop["next_probe"], loop["next_snap"]) if loop else (0.0, 0.0)
    if out is None:  # no run folder: no probe rows, no snapshots
        next_probe = next_snap = float("inf")
    eps = 1e-9 * scene.duration
    status = "complete"
    names = [o.name for o in observers]
    if len(set(names)) != len(names):
        raise ValueError(f"observers {names}: each needs its own name (summary['observers'])")
    for o in observers:
        o.start(model, scene, out)
    # a checkpoint rebuilds the dataclasses of fsi modules only (fsi.io.checkpoint): the
    # others are not in it, and a resumed run goes on without them
    kept = [o for o in observers
            if dataclasses.is_dataclass(o) and type(o).__module__.startswith("fsi.")]  # fmt: skip
    try:
        with signals.polling() if control is not None else nullcontext():
            while True:
                t = model.time
                if t >= next_probe - eps:
                    out.probe_row(t, model.probe_values())
                    next_probe = t + every if every > 0 else t
                snapped = None
                if t >= next_snap - eps:
                    model.snapshot(out, t)
                    snapped = t
                    while next_snap <= t + eps:
                        next_snap += snap_every
                if control is not None:
                    control.tick(snapped)
                if t >= scene.duration - eps or model.stopped_by is not None:
                    break
                if control is not None:
                    control.before_step(model)
                try:
                    policy.step(model.step)
                except RuntimeError as err:
                    failure = guard.newton_failure(err, model.time)
                    if failure is None or control is None:
                        raise
                    raise failure from None
                if progress is not None:
                    progress(model.time, model.steps)
                for o in observers:
                    if o.after_step(model) and model.stopped_by is None:
                        model.stopped_by = o.name
                        log.info("stopped by the observer %r at t = %.6g s", o.name, model.time)
                # a checkpoint keeps the observers with what they measured (fsi.observers)
                state = {"next_probe": next_probe, "next_snap": next_snap, "observers": kept}
                if control is not None and control.after_step(model, state):
                    status = "interrupted"
                    break
    except guard.Diverged as err:
        status = "diverged"
        control.diverged(model, err)
    except KeyboardInterrupt:
        if out is None:  # nothing to write, and the caller must not take the part for the whole
            raise
        status = "interrupted"
        log.warning("interrupted at t = %.4f s: writing what was computed", model.time)
    finally:
        policy.stop()
        model.close()
        if out is not None:  # the snapshots on disk; a failed write is the run's error,
            failing = sys.exc_info()[0] is not None  # unless it already has one
            with signals.deferred() if control is not None else nullcontext():
                out.wait(raise_error=not failing)
    return status


def observed(observers, model) -> dict:
    """What each observer measured (its ``finish``), by name: summary.json["observers"]."""
    return {o.name: o.finish(model) for o in observers}


def with_amplitudes(stats: dict, scene: scenes.Scene) -> dict:
    """A_max: the highest level at each elevation gauge above the still-water level."""
    for p in scene.probes:
        if p.kind == "elevation" and p.name in stats:
            stats[p.name]["A_max"] = stats[p.name]["max"] - scene.tank.fill_depth
    return stats


def run_model(
    model, scene, out, progress=None, setup_s: float = 0.0, loop=None, observers=()
) -> dict:
    """Drive a model (guarded, see fsi.control) and write its summary and plots. A resumed run
    (``loop`` from its checkpoint) goes on with the observers saved there."""
    from fsi import signals
    from fsi import threads as thread_policy
    from fsi.control import LoopControl

    if loop and loop.get("observers"):
        observers = loop["observers"]
    observers = with_accounts(observers)

    control = LoopControl(model, scene, out)
    policy = thread_policy.for_scene(scene)
    t_loop = time.perf_counter()
    status = drive(model, scene, out, progress, control, loop, observers, threads=policy)
    loop_s = time.perf_counter() - t_loop
    with signals.deferred():  # a further signal now: noted, the summary is still written
        return _finish(model, scene, out, status, control, setup_s, loop_s, policy, observers)


def with_accounts(observers) -> list:
    """The observers, the run's energy balance (`fsi.energy`) and its response peaks
    (`fsi.responses`): one of each, whoever made it."""
    from fsi.energy import EnergyBalance
    from fsi.responses import ResponsePeaks

    observers = list(observers)
    for cls in (EnergyBalance, ResponsePeaks):
        if not any(isinstance(o, cls) for o in observers):
            observers.append(cls())
    return observers


def _finish(model, scene, out, status, control, setup_s, loop_s, policy, observers=()) -> dict:
    from fsi.energy import EnergyBalance, csv_text
    from fsi.responses import ResponsePeaks

    energy = next(o for o in observers if isinstance(o, EnergyBalance))
    peaks = next(o for o in observers if isinstance(o, ResponsePeaks))
    observers = [o for o in observers if o is not energy and o is not peaks]
    out.own("energy.csv")
    with out.atomic_path(out.directory / "energy.csv") as tmp:
        tmp.write_text(csv_text(energy.rows))
    level = scene.tank.fill_depth if scene.has_fluid else None
    plots = probe_plots(out.rows, scene.probes, out.plots_dir, level)
    plots += model.plots(out)
    plots.append(energy_plot(energy.rows, out.plots_dir / "energy.png"))
    extra = {
        "status": status,
        "time": model.time,
        "steps": model.steps,
        "setup_time_s": setup_s,
        "loop_time_s": loop_s,
        **model.summary(),
        **policy.summary(),
        "plots": [str(p.relative_to(out.directory)) for p in plots],
    }
    if scene.has_fluid:
        extra["derived"] = scenes.derived_dict(scene)
    extra.update(control.summary(), directory=str(out.directory))
    extra["probes"] = with_amplitudes(out.probe_stats(), scene)
    extra["energy"] = energy.finish(model)
    extra["responses"] = peaks.finish(model)
    if observers:
        extra["observers"] = observed(observers, model)
        if model.stopped_by is not None:
            extra["stopped_by"] = model.stopped_by
    return out.finish(extra)
