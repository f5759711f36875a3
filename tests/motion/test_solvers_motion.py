"""Every component of a ground motion reaches the solvers: the fluid's body force −a_g(t) in the
tank frame and the structure's ground load −Σ_i a_i(t) M r_i, horizontal and vertical."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import fsi.scene as scenes


def _two_column_csv(path):
    t = 0.01 * np.arange(301)
    np.savetxt(path, np.stack([t, 0.3 * np.sin(5 * t), 0.2 * np.cos(7 * t)], axis=1),
               delimiter=",", header="t,h,v", comments="")  # fmt: skip
    return path


def test_fluid_body_force_has_the_horizontal_and_the_vertical_component(tmp_path):
    from fsi.fluid.solver import FluidSolver
    from fsi.scene.cases import sloshing_scene

    csv = _two_column_csv(tmp_path / "hv.csv")
    exc = {"kind": "record", "components": [
        {"file": str(csv), "direction": "x", "units": "g", "column": "h"},
        {"file": str(csv), "direction": "z", "units": "g", "column": "v"}]}  # fmt: skip
    s = FluidSolver(sloshing_scene(spacing=0.05, amplitude=0.0, excitation=exc), warmup=False)
    t, g0 = 1.0, 9.80665
    ax, az = 0.3 * np.sin(5.0) * g0, 0.2 * np.cos(7.0) * g0
    np.testing.assert_allclose(s._body(t), [-ax, 0.0, -s.g - az], rtol=1e-9)
    s.step()
    assert np.isfinite(s.vel).all()


def test_fluid_refuses_y_in_2d_even_when_built_without_a_scene_check(tmp_path):
    # the scene check refuses a y component in 2D (tests/motion/test_scene_motion.py); the
    # solver refuses it too rather than dropping it
    from fsi.fluid.solver import FluidSolver
    from fsi.scene.cases import sloshing_scene

    sc = sloshing_scene(spacing=0.05, amplitude=0.0)
    exc = scenes.Excitation(kind="harmonic", amplitude=1.0, frequency=1.0, direction="y")
    with pytest.raises(ValueError, match="only be excited along x and z"):
        FluidSolver(dataclasses.replace(sc, excitation=exc), warmup=False)


def test_structure_ground_load_sums_every_axis(tmp_path):
    from fsi.structure.solver import ShellSolver

    csv = _two_column_csv(tmp_path / "hv.csv")
    exc = {"kind": "record", "components": [
        {"file": str(csv), "direction": "x", "units": "m/s2", "column": "h"},
        {"file": str(csv), "direction": "y", "units": "m/s2", "column": "v"},
        {"file": str(csv), "direction": "z", "units": "m/s2", "column": "v"}]}  # fmt: skip
    scene = scenes.from_dict({
        "scene": {"name": "plate", "dimension": 3, "duration": 0.02},
        "shell": [{"name": "plate", "lx": 1.0, "ly": 1.0, "thickness": 0.01, "nx": 2, "ny": 2,
                   "material": {"E": 2.1e11, "nu": 0.3, "density": 7800.0}}],
        "excitation": exc,
        "structure": {"numerics": {"analysis": "dynamic", "time_step": 1e-3}},
    })  # fmt: skip
    solver = ShellSolver(scene)
    solver.setup_dynamics(static=False)
    part = solver.parts[0]
    t = 1.234
    f = solver._force(part, t).array.copy()
    ax, ay, az = scene.excitation.acceleration_vector(t)
    assert ax != 0 and ay != 0 and az != 0
    nm = part.integrator
    want = part._f_loads.array.copy()
    for a, axis in ((ax, "x"), (ay, "y"), (az, "z")):
        want -= a * nm.ground_load(axis).array
    np.testing.assert_allclose(f, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
    # the z load is the plate's mass: Σ (M r_z) over free and supported nodes alike is
    # ρ t A for a unit translation (here the supported rows are zeroed, so it is less)
    total = nm.ground_load("z").array.sum()
    assert 0 < total <= 7800.0 * 0.01 * 1.0 * (1 + 1e-9)


def test_vertical_ground_acceleration_scales_the_hydrostatic_pressure(tmp_path):
    # In the tank frame a vertical ground acceleration a_z adds to gravity: a quasi-static
    # a_z (a ramp over 0.5 s, far slower than the tank's acoustic period) gives
    # p = ρ (g + a_z)(H − z) (hydrostatics in the accelerated frame). Checked as the ratio to
    # the same tank at rest (the SPH's own bias cancels), mean over 1.0-1.5 s, within 2 %.
    from fsi.fluid.solver import FluidSolver
    from fsi.scene.cases import hydrostatic_scene

    t = 0.005 * np.arange(401)
    az = 0.5 * np.where(t < 0.5, 0.5 * (1 - np.cos(np.pi * t / 0.5)), 1.0)  # in g
    path = tmp_path / "up.csv"
    np.savetxt(path, np.stack([t, az], axis=1), delimiter=",")
    exc = scenes.Excitation(kind="record", components=(
        scenes.RecordComponent(file=str(path), direction="z", units="g"),))  # fmt: skip
    rest = hydrostatic_scene(dim=2, spacing=0.02, kernel="wendland", duration=1.5)
    means = []
    for sc in (rest, dataclasses.replace(rest, excitation=exc)):
        s = FluidSolver(sc)
        p = []
        while s.time < sc.duration:
            s.step()
            if s.time >= 1.0 and s.n_steps % 5 == 0:
                p.append(s.probe_values()["p_0.1H"])
        means.append(np.mean(p))
    g = rest.fluid.gravity
    want = (g + 0.5 * 9.80665) / g
    print(f"\np(0.1H) under a_z = 0.5 g / at rest = {means[1] / means[0]:.4f} (exact {want:.4f})")
    assert means[1] / means[0] == pytest.approx(want, rel=0.02), (means, want)
