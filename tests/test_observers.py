"""The time loop's observers (`fsi.observers`, `fsi.driver.drive`): what they record is what
the run itself writes (probes.csv is the reference), a stop criterion ends the run where it
says, and an observer survives a checkpoint and a pickle (a sweep's worker) whole."""

import csv
import os
import pickle
import signal

import numpy as np
import pytest

from fsi import driver
from fsi.io import checkpoint
from fsi.observers import (
    ModalElevation,
    Probe,
    Recorder,
    Several,
    StepTimer,
    StopWhenBeyond,
    VelocityRelaxation,
)
from fsi.run import run
from fsi.scene.cases import hydrostatic_scene


def tiny(duration=0.02):
    # still water 0.1 m deep, dx = 0.02: a few hundred particles, tens of steps
    return hydrostatic_scene(depth=0.1, length=0.1, spacing=0.02, duration=duration, threads=1)


def probe_rows(folder):
    with open(folder / "probes.csv", newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def test_a_recorder_sees_what_the_run_writes(tmp_path):
    rec = Recorder("p", Probe(("p_0.1H", "eta_mid")), every=3, initial=True)
    summary = run(tiny(), tmp_path / "run", pictures=False, observers=[rec])
    got = summary["observers"]["p"]
    assert got["step"][0] == 0 and all(s % 3 == 0 for s in got["step"][1:])
    assert len(got["t"]) == 1 + summary["steps"] // 3
    # probes.csv holds a row every step (output.probe_interval = 0; row k after step k),
    # written rounded (to 1e-11 in t)
    rows = probe_rows(tmp_path / "run")
    assert len(rows) == summary["steps"] + 1
    for k, t, (p, eta) in zip(got["step"], got["t"], got["values"], strict=True):
        assert rows[k]["t"] == pytest.approx(t, abs=1e-10)
        assert rows[k]["p_0.1H"] == pytest.approx(p, rel=1e-8)
        assert rows[k]["eta_mid"] == pytest.approx(eta, rel=1e-8)


def test_a_stop_criterion_ends_the_run_there(tmp_path):
    # the pressure at 0.1 H is about ρ g 0.9 H = 883 Pa from the first step: a bound of 1 Pa
    # stops the run after its first step
    stop = StopWhenBeyond("bound", Probe("p_0.1H"), 1.0)
    summary = run(tiny(), tmp_path / "run", pictures=False, observers=[stop])
    assert summary["status"] == "complete" and summary["stopped_by"] == "bound"
    assert summary["steps"] == 1
    got = summary["observers"]["bound"]
    assert got["stopped"] and got["t"] == summary["time"] and got["value"] > 1.0


def test_drive_without_a_run_folder_records_the_same():
    scene = tiny()
    a = Recorder("p", Probe("p_0.5H"), every=2)
    driver.drive(driver.model_for(scene), scene, None, observers=[a])
    b = Recorder("p", Probe("p_0.5H"), every=2)
    model = driver.model_for(scene)
    driver.drive(model, scene, None, observers=[b])
    assert a.values == b.values and a.t == b.t and len(a.t) == model.steps // 2


def test_relaxation_damps_the_velocities():
    # v ← v e^(−Δt/τ) each step until `until`: the kinetic energy falls against the free run
    scene = tiny(0.03)
    free, damped = driver.model_for(scene), driver.model_for(scene)
    for m, obs in ((free, []), (damped, [VelocityRelaxation(until=1.0, tau=1e-3)])):
        driver.drive(m, scene, None, observers=obs)
    v2 = [float((m.fluid.vel**2).sum()) for m in (free, damped)]
    assert v2[1] < 0.5 * v2[0]


def test_observers_need_their_own_names():
    scene = tiny()
    with pytest.raises(ValueError, match="its own name"):
        obs = [Recorder("x", Probe("p_0.1H")), StepTimer(name="x")]
        driver.drive(driver.model_for(scene), scene, None, observers=obs)


def test_an_observer_survives_a_checkpoint_and_a_pickle(tmp_path):
    quantity = Several((Probe("eta_mid"), ModalElevation(0.8, (1, 3), wall=True)))
    rec = Recorder("m", quantity, every=5, at=(0.5,), t=[0.1, 0.2], step=[5, 10],
                   values=[[1.0, 2.0], [3.0, 4.0]])  # fmt: skip
    state = [rec, StopWhenBeyond("s", Probe("w"), 2.0), VelocityRelaxation(0.5, 0.05)]
    checkpoint.save(tmp_path, {"loop": {"observers": state}})
    back = checkpoint.load(tmp_path)["loop"]["observers"]
    assert back == state  # the dataclasses rebuilt, their records included
    assert pickle.loads(pickle.dumps(state)) == state


def test_structure_steps_are_timed():
    # the structure-alone model through the same loop: one Newmark step a record
    from fsi import scene as scenes

    edges = {e: "clamped" for e in ("x0", "x1", "y0", "y1")}
    sc = scenes.from_dict({
        "scene": {"name": "plate", "dimension": 3, "duration": 0.003},
        "shell": [{"name": "plate", "kind": "rectangle", "lx": 1.0, "ly": 1.0,
                   "thickness": 0.01, "material": {"E": 2.1e11, "nu": 0.3, "density": 7850.0},
                   "nx": 4, "ny": 4, "cell": "quadrilateral", "edges": edges}],
        "load": [{"kind": "uniform", "pressure": 1000.0}],
        "structure": {"numerics": {"analysis": "dynamic", "time_step": 0.001}},
    })  # fmt: skip
    model = driver.model_for(sc)
    timer = StepTimer()
    driver.drive(model, sc, None, observers=[timer])
    assert model.steps == 3 and len(timer.seconds) == 3 and np.all(np.array(timer.seconds) > 0)


class Interrupt:
    """Sends SIGTERM after ``step`` steps: the run writes its checkpoint and stops there."""

    name = "interrupt"

    def __init__(self, step):
        self.step = step

    def start(self, model, scene, out):
        pass

    def after_step(self, model):
        if model.steps == self.step:
            os.kill(os.getpid(), signal.SIGTERM)

    def finish(self, model):
        return {}


def test_a_resumed_run_ends_with_the_whole_record(tmp_path):
    # the reference: the same run without a stop; the resumed one repeats it bit for bit
    # (fsi.io.checkpoint), so the records must be equal, including the part before the stop
    from fsi import signals

    before = {s: signal.getsignal(s) for s in signals.SIGNALS}
    signals.install()  # as the CLI does: a signal inside the loop asks it to stop
    try:
        _stop_and_resume(tmp_path)
    finally:
        for s, handler in before.items():
            signal.signal(s, handler)


def test_an_interrupt_without_a_run_folder_reaches_the_caller():
    # a study runs in memory (out = None): a stop there must end the study, not hand it a
    # record cut short as if the run were whole
    class Stopper(Interrupt):
        def after_step(self, model):
            if model.steps == self.step:
                raise KeyboardInterrupt

    scene = tiny(0.03)
    model = driver.FluidModel(scene)
    rec = Recorder("p", Probe("p_0.1H"))
    with pytest.raises(KeyboardInterrupt):
        driver.drive(model, scene, None, observers=[rec, Stopper(5)])
    assert model.steps == 5


def _stop_and_resume(tmp_path):
    from fsi import signals
    from fsi.run import resume

    scene = tiny(0.03)
    whole = run(scene, tmp_path / "whole", pictures=False,
                observers=[Recorder("p", Probe("p_0.1H"), every=2)])  # fmt: skip
    first = run(scene, tmp_path / "stopped", pictures=False,
                observers=[Recorder("p", Probe("p_0.1H"), every=2), Interrupt(7)])  # fmt: skip
    assert first["status"] == "interrupted" and first["steps"] == 7
    assert "interrupt" not in checkpoint.load(tmp_path / "stopped")["loop"]["observers"]
    signals.install()  # a new process, as `fsi run --resume` is: no stop requested
    second = resume(tmp_path / "stopped")
    assert second["status"] == "complete"
    assert second["observers"]["p"] == whole["observers"]["p"]
