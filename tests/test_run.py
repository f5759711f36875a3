"""The runner against fake partner solvers: what it builds, what it writes, how it stops.

The real solvers are tested on their own in tests/fluid and tests/structure; here a fake
FluidSolver / ShellSolver with known output checks the runner's side of the contract.
"""

from __future__ import annotations

import json
import math
import sys
import types

import meshio
import numpy as np
import pytest

from fsi import run as runner
from fsi import scene as scenes
from fsi.io import read_pvd
from fsi.structure.analytic import navier_ss


class FakeFluid:
    """Steps of 0.01 s; the gauge reads H + 0.01 sin(2π t); interrupts at step `stop_at`."""

    stop_at = None

    def __init__(self, scene):
        self.scene, self.time, self.n_steps = scene, 0.0, 0
        self.n_fluid, self.n_boundary = 10, 5
        # the state the divergence guard (fsi.guard) reads: 15 particles at rest in the tank
        self.pos = self.snapshot()[0] + [0.0, 0.0, 0.1]
        self.vel, self.rho = np.zeros((15, 3)), np.full(15, 1000.0)
        self.ene, self.mass = np.zeros(15), np.ones(15)
        self.kind = np.r_[np.zeros(10), np.ones(5)].astype(np.int8)
        self.side, self.pid = np.zeros(15, np.int8), np.arange(15)
        self.rho0, self.B, self.gamma, self.g = 1000.0, 1.0e5, 7.0, 9.81  # read by fsi.energy
        self.last_dt = self.last_dt_allowed = 0.01

    def step(self):
        if self.n_steps == self.stop_at:
            raise KeyboardInterrupt
        self.time += 0.01
        self.n_steps += 1
        return 0.01

    def work(self):  # list rebuilds, re-initialisations (fsi.threads): every step alike
        return 0, 0

    def probe_values(self):
        H = self.scene.tank.fill_depth
        return {"gauge_right": H + 0.01 * math.sin(2 * math.pi * self.time), "p_bottom": 1.0}

    def snapshot(self):
        pts = np.zeros((15, 3))
        pts[:, 0] = np.linspace(0, 0.8, 15)
        return pts, {"pressure": np.full(15, self.time), "kind": np.r_[np.zeros(10), np.ones(5)]}

    def summary(self):
        return {"neighbours_per_particle": 20.0}


@pytest.fixture
def fake_fluid(monkeypatch):
    module = types.ModuleType("fsi.fluid.solver")
    module.FluidSolver = FakeFluid
    monkeypatch.setitem(sys.modules, "fsi.fluid.solver", module)
    FakeFluid.stop_at = None
    return FakeFluid


def test_fluid_run_writes_the_contract(tmp_path, rigid_2d, fake_fluid):
    rigid_2d["scene"]["duration"] = 1.0
    rigid_2d["output"] = {"interval": 0.25}
    scene = scenes.from_dict(rigid_2d)
    summary = runner.run(scene, tmp_path / "out")
    out = tmp_path / "out"
    assert summary["status"] == "complete" and summary["steps"] == 100
    assert summary == json.loads((out / "summary.json").read_text())
    # snapshots every 0.25 s from 0 to 1 s inclusive
    times = [t for t, _ in read_pvd(out / "particles" / "particles.pvd")]
    assert times == pytest.approx([0.0, 0.25, 0.5, 0.75, 1.0], abs=1e-9)
    last = meshio.read(read_pvd(out / "particles" / "particles.pvd")[-1][1])
    np.testing.assert_allclose(last.point_data["pressure"], 1.0, atol=1e-9)
    rows = np.loadtxt(out / "probes.csv", delimiter=",", skiprows=1)
    assert rows.shape == (101, 3)  # every step, t = 0 included
    # A_max: highest level above still water; the fake gauge peaks at H + 0.01 (t = 0.25)
    g = summary["probes"]["gauge_right"]
    assert g["A_max"] == pytest.approx(0.01, rel=1e-6) and g["t_at_max"] == pytest.approx(0.25)
    assert (out / "plots" / "elevation.png").stat().st_size > 0
    assert (out / "plots" / "final_state.png").stat().st_size > 0


def test_interrupted_run_keeps_whole_files(tmp_path, rigid_2d, fake_fluid):
    rigid_2d["scene"]["duration"] = 1.0
    rigid_2d["output"] = {"interval": 0.1}
    fake_fluid.stop_at = 37
    summary = runner.run(scenes.from_dict(rigid_2d), tmp_path / "out")
    assert summary["status"] == "interrupted" and summary["steps"] == 37
    rows = np.loadtxt(tmp_path / "out" / "probes.csv", delimiter=",", skiprows=1)
    assert rows[-1, 0] == pytest.approx(0.37)
    assert not list((tmp_path / "out").rglob("*.part"))


def test_probe_interval_thins_the_rows(tmp_path, rigid_2d, fake_fluid):
    rigid_2d["output"] = {"probe_interval": 0.05}
    summary = runner.run(scenes.from_dict(rigid_2d), tmp_path / "out")
    rows = np.loadtxt(tmp_path / "out" / "probes.csv", delimiter=",", skiprows=1)
    assert len(rows) == 5 and summary["steps"] == 20  # t = 0, 0.05, ..., 0.2 s


def test_quick_variant_is_coarser_and_shorter(rigid_2d):
    rigid_2d["scene"]["duration"] = 10.0
    scene = scenes.from_dict(rigid_2d)
    quick = runner.quick_variant(scene)
    assert quick.duration == pytest.approx(1.0)
    assert quick.fluid.numerics.spacing == pytest.approx(0.04)
    assert quick.derived.n_fluid < scene.derived.n_fluid / 3


def test_plate_scene_runs_fem_only_and_matches_navier(root, tmp_path):
    # Navier's double sine series for a simply supported plate under uniform q (Timoshenko &
    # Woinowsky-Krieger 1959, §30, eq. 131; fsi.structure.analytic.navier_ss, checked against
    # their Table 8 in tests/structure/test_plate_statics.py). Tolerance 0.5 %.
    scene = scenes.load(root / "scenes/plate_navier.toml")
    sh = scene.shells[0]
    E, nu, t, q = sh.material.E, sh.material.nu, sh.thickness, scene.shells[0].loads[0].pressure
    w_navier = navier_ss(E, nu, t, sh.lx, sh.ly, q, sh.lx / 2, sh.ly / 2, mindlin=False)[0]
    summary = runner.run(scene, tmp_path / "out")
    assert summary["model"] == "structure" and summary["particles"] == 0 and summary["dofs"] > 0
    w = -summary["probes"]["w_centre"]["final"]  # pressure pushes along -z
    assert w == pytest.approx(w_navier, rel=5e-3)
    assert (tmp_path / "out" / "shell" / "plate.xdmf").is_file()
