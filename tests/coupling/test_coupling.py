"""The SPH–shell coupling: transfer, hydrostatic plate, stiff walls, restart.

References, each stated where it is used: hydrostatics ρ0 g (H − z); the clamped–clamped
Timoshenko strip under water plus self-weight (Fourey et al. 2017 / shared/reference/
added_mass.md, with the shear term computed here); the rigid tank's own SPH response (a
deformable tank with stiff walls must give it); a bitwise restart.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest

import fsi.scene as scenes
from fsi.coupling.cases import fourey_reference, fourey_scene
from fsi.coupling.interface import Fluid, Structure
from fsi.driver import CoupledModel, FluidModel, drive

RHO, G = 1000.0, 9.81


class _Out:
    """In-memory stand-in for RunOutput."""

    def __init__(self, tmp_path):
        self.rows = []
        self.shell_dir = tmp_path

    def probe_row(self, t, values):
        self.rows.append((t, dict(values)))

    def particles(self, t, points, fields):
        pass

    def wait(self, raise_error=True):
        pass


def _tank2d(dx, wall, duration=0.1, **extra):
    data = {
        "scene": {"name": "coupled2d", "dimension": 2, "duration": duration},
        "tank": {"length": 0.8, "height": 0.6, "fill_depth": 0.3},
        "fluid": {"density": RHO, "gravity": G, "numerics": {"spacing": dx, "kernel": "wendland"}},
        "wall": [wall],
        "structure": {"numerics": {"analysis": "dynamic", "time_step": 1e-3}},
        "output": {"interval": 10.0},
    }
    data.update(extra)
    return scenes.from_dict(data)


STEEL = {"E": 2.1e11, "nu": 0.3, "density": 7850.0}
SIDE_WALL = {"side": "x+", "thickness": 0.02, "elements": 12, "material": STEEL,
             "supports": {"bottom": "clamped", "top": "free"}}  # fmt: skip


def test_participants_implement_the_interface():
    m = CoupledModel(_tank2d(0.05, SIDE_WALL))
    assert isinstance(m.fluid.fluid, Fluid)
    assert isinstance(m.structure.structure, Structure)


@pytest.mark.parametrize("dim", [2, 3])
def test_hydrostatic_transfer(dim):
    """The transfer alone (no time stepping): the fluid at rest against a wall. The pressure
    the wall receives against ρ0 g (H − z) per height band (the band mean's error as a fraction
    of the bottom pressure ρ0 g H), the resultant of the nodal forces
    against ρ0 g H²/2 per unit width (2D) or ρ0 g H² W/2 (3D), both within 2 %; the nodal sum
    equals ∫ p dA to round-off."""
    if dim == 2:
        scene = _tank2d(0.02, SIDE_WALL)
        width = 1.0
    else:
        edges = {"bottom": "clamped", "left": "clamped", "right": "clamped", "top": "free"}
        wall = {**SIDE_WALL, "elements": 80, "supports": edges}
        scene = scenes.from_dict(
            {
                "scene": {"name": "coupled3d", "dimension": 3, "duration": 0.1},
                "tank": {"length": 0.6, "width": 0.4, "height": 0.5, "fill_depth": 0.3},
                "fluid": {"numerics": {"spacing": 0.025, "kernel": "wendland"}},
                "wall": [wall],
                "structure": {"numerics": {"analysis": "dynamic", "time_step": 1e-3}},
            }
        )
        width = 0.4
    m = CoupledModel(scene)
    H = scene.tank.fill_depth
    s, w = m.structure.structure, m.scheme.wet[0]
    p = s.parts[-1].pressure.x.array  # the time average of the last step, at the dof points
    z = w.pressure_points.x0[:, 2]
    exact = RHO * G * np.maximum(H - z, 0.0)
    bands = np.linspace(0.0, H, 4)
    for lo, hi in zip(bands[:-1], bands[1:], strict=True):
        sel = (z >= lo) & (z < hi)
        err = abs(p[sel].mean() - exact[sel].mean()) / (RHO * G * H)  # of the bottom pressure
        print(f"{dim}D band z in [{lo:.2f}, {hi:.2f}): pressure {err:.2%} of ρ0 g H off")
        assert err < 0.02, f"band [{lo}, {hi}): mean pressure {err:.2%} off hydrostatics"
    f = s.interface_force("x+")
    F_exact = RHO * G * H**2 / 2 * width
    err = abs(abs(f["integral"][0]) / F_exact - 1)
    print(f"{dim}D resultant {f['integral'][0]:.2f} N vs {F_exact:.2f} N: {err:.2%}")
    assert err < 0.02
    assert f["integral"][0] > 0, "the liquid must push the x+ wall outward (+x)"
    assert np.allclose(f["nodal"], f["integral"], rtol=1e-12, atol=1e-9 * F_exact)


def test_fluid_force_on_the_wall_converges_to_the_transferred_force():
    """The fluid's own force on the wall particles (the DBC's, summed over them) against the
    resultant the structure receives: a discretisation error of the wall, which must fall at
    first order in dx (measured −10.2 / −5.3 / −2.3 / −1.2 % at dx = 0.04 / 0.02 / 0.01 /
    0.005, H/dx = 7.5 … 60)."""
    gaps = []
    for dx in (0.02, 0.01):
        m = CoupledModel(_tank2d(dx, SIDE_WALL))
        f = m.structure.structure.interface_force("x+")["integral"][0]
        gaps.append(abs(m.fluid.fluid.wall_force(m.scheme.wet[0].ids)[0] / f - 1))
    rate = np.log2(gaps[0] / gaps[1])
    print(f"fluid vs transferred force: {gaps[0]:.2%} -> {gaps[1]:.2%}, rate {rate:.2f}")
    assert gaps[1] < 0.03 and rate > 0.9


@pytest.mark.parametrize("dx", [0.05, pytest.param(0.025, marks=pytest.mark.slow)])
def test_hydrostatic_column_on_elastic_plate(dx, tmp_path):
    """A water column on an elastic plate: the mid-span deflection, averaged over the last
    0.15 s (the column's acoustic period 4H/c0 = 0.18 s), within 3 % of the Timoshenko value;
    stable (no growth)."""
    w_eb, w_timo = fourey_reference()
    scene = fourey_scene(dx, 0.3)
    m = CoupledModel(scene)
    out = _Out(tmp_path)
    drive(m, scene, out)
    t = np.array([r[0] for r in out.rows])
    w = -np.array([r[1]["w"] for r in out.rows])
    late = t >= 0.15
    mean = w[late].mean()
    print(f"dx = {dx}: w_mid {mean:.4e} m (Timoshenko {w_timo:.4e}: {mean / w_timo - 1:+.2%}; "
          f"Euler-Bernoulli 6.86e-5 {w_eb:.4e}: {mean / w_eb - 1:+.2%}), "
          f"oscillation ±{(w[late].max() - w[late].min()) / 2 / mean:.2%}")  # fmt: skip
    assert abs(mean / w_timo - 1) < 0.03
    assert np.ptp(w[late]) < 0.05 * mean, "the plate oscillates by more than 5 %: unstable?"


@pytest.mark.slow
def test_stiff_walls_give_the_rigid_tank(tmp_path):
    """One frame for both sides: a deformable tank whose wall is 10⁴ times stiffer than steel
    sloshes as the rigid tank under the same base excitation (wall elevation within 1 mm of a
    ~20 mm response over 1 s; both SPH, same particles)."""
    exc = {"kind": "harmonic", "amplitude": 0.5, "frequency_ratio": 1.0}
    probe = [{"name": "gauge", "kind": "elevation", "position": [0.78, 0.0, 0.0]}]
    stiff = {**SIDE_WALL, "material": {**STEEL, "E": 2.1e15}}
    rows = []
    for walls in ([stiff], []):
        data = {
            "scene": {"name": "stiff", "dimension": 2, "duration": 1.0},
            "tank": {"length": 0.8, "height": 0.6, "fill_depth": 0.3},
            "fluid": {"numerics": {"spacing": 0.02, "kernel": "wendland"}},
            "excitation": exc,
            "probe": probe,
            "structure": {"numerics": {"analysis": "dynamic", "time_step": 2e-3}},
            "output": {"interval": 10.0, "probe_interval": 0.05},
        }
        if walls:
            data["wall"] = walls
        scene = scenes.from_dict(data)
        model = CoupledModel(scene) if walls else FluidModel(scene)
        out = _Out(tmp_path)
        drive(model, scene, out)
        rows.append(np.array([[t, v["gauge"]] for t, v in out.rows]))
    times = np.arange(0.1, 1.0, 0.05)
    a, b = (np.interp(times, r[:, 0], r[:, 1]) for r in rows)
    print("deformable - rigid [mm]:", np.round(1e3 * (a - b), 2).tolist())
    assert np.abs(b - 0.3).max() > 0.01, "the excitation produced no sloshing"
    assert np.abs(a - b).max() < 1e-3


def test_restart_is_bitwise(tmp_path):
    """A coupled run stopped and restarted from its checkpoint file (fsi.io.checkpoint,
    both sides and the coupling) in a fresh model continues exactly as the uninterrupted run
    (probe values bitwise equal)."""
    from fsi.io import checkpoint

    exc = {"kind": "harmonic", "amplitude": 0.5, "frequency_ratio": 1.0}
    probes = [
        {"name": "gauge", "kind": "elevation", "position": [0.78, 0.0, 0.0]},
        {"name": "top", "kind": "displacement", "shell": "x+", "position": [0.81, 0.0, 0.6],
         "component": "x"},
    ]  # fmt: skip
    soft = {**SIDE_WALL, "material": {**STEEL, "E": 2.0e8}}
    scene = _tank2d(0.04, soft, excitation=exc, probe=probes)
    m = CoupledModel(scene)
    for _ in range(20):
        m.step()
    checkpoint.save(tmp_path, {"model": m.save_state()})
    first = []
    for _ in range(20):
        m.step()
        first.append(m.probe_values())
    fresh = CoupledModel(scene)
    fresh.restore_state(checkpoint.load(tmp_path)["model"])
    second = []
    for _ in range(20):
        fresh.step()
        second.append(fresh.probe_values())
    assert abs(first[-1]["top"]) > 0, "the wall did not move"
    assert first == second


def test_paper_tank_static_state_matches_the_structure_alone():
    """The initial state: the coupled paper tank's static wall deflection under the SPH
    pressure at t = 0 (sampled at the wet face, P1 on the wall) against the structure alone
    under the analytical hydrostatic load ρ g (4 − z), within 3 % (the maximum outward
    deflection and where it is; fluid at dx = 0.4 m to stay small). Whether the dynamic run
    then oscillates about it is measured by `fsi run scenes/deformable_tank.toml`."""
    from fsi.structure.solver import ShellSolver

    path = Path(__file__).resolve().parents[2] / "scenes" / "deformable_tank.toml"
    scene = scenes.load(path).with_overrides({"fluid.numerics.spacing": 0.4})
    m = CoupledModel(scene)
    alone = ShellSolver(scene, fake_fluid=True)
    for side in ("x-", "x+"):
        part = alone._part(side)
        ref = alone._static(part, _Out(Path(tempfile.mkdtemp())))
        got = m.static[side]
        err = got["max_deflection"] / ref["max_deflection"] - 1
        print(f"{side}: coupled {1e3 * got['max_deflection']:.3f} mm at z = "
              f"{got['max_deflection_at'][2]:.2f} m, alone {1e3 * ref['max_deflection']:.3f} mm "
              f"at z = {ref['max_deflection_at'][2]:.2f} m: {err:+.2%}")  # fmt: skip
        assert abs(err) < 0.03
        assert abs(got["max_deflection_at"][2] - ref["max_deflection_at"][2]) < 0.6


@pytest.mark.parametrize("patch", [None, 0.05])
@pytest.mark.parametrize("dim", [2, 3])
def test_particle_forces_do_the_work_of_the_particles(dim, patch):
    """load = "particle_force": the nodal loads of forces F at bound points are the transpose
    of the map that moves the points, so for any wall velocity v̇ the power f·ḋ the structure
    receives equals Σ F·v of the points (to round-off) — the transfer neither makes nor loses
    energy; so too with each point standing for the wall patch of the particle spacing about
    its foot (``patch``), whose mean motion a rigid translation of the wall leaves exact."""
    from fsi.structure.solver import ShellSolver

    if dim == 2:
        scene = _tank2d(0.05, SIDE_WALL)
    else:
        edges = {"bottom": "clamped", "left": "clamped", "right": "clamped", "top": "free"}
        scene = scenes.from_dict(
            {
                "scene": {"name": "w3", "dimension": 3, "duration": 0.1},
                "tank": {"length": 0.6, "width": 0.4, "height": 0.5, "fill_depth": 0.3},
                "fluid": {"numerics": {"spacing": 0.05}},
                "wall": [{**SIDE_WALL, "elements": 16, "supports": edges}],
            }
        )
    s = ShellSolver(scene)
    s.setup_dynamics()
    rng = np.random.default_rng(1)
    x = scene.tank.length + np.array([0.025, 0.075])
    pts = np.array([[xi, rng.uniform(0, 0.4) if dim == 3 else 0.0, rng.uniform(-0.05, 0.55)]
                    for xi in x for _ in range(40)])  # fmt: skip
    b = s.bind(pts, "x+", patch=patch)
    n = s.parts[0].integrator.d.array.size
    vel = rng.standard_normal(n)
    _, v_pts = s.surface_state(b, (np.zeros(n), vel))
    F = rng.standard_normal((len(pts), 3))
    if dim == 2:
        F[:, 1] = 0.0
    s.set_point_forces(F, b)
    work_structure = s.parts[0]._point_forces @ vel
    work_points = np.sum(F * v_pts)
    assert abs(work_structure - work_points) < 1e-10 * np.abs(F * v_pts).sum()
    assert np.allclose(s.interface_force("x+")["nodal"], F.sum(axis=0))
    V = s.parts[0].model.V
    translation = np.zeros(n)
    translation[np.asarray(V.sub(0).sub(0).collapse()[1])] = 1.0  # u_x = 1 everywhere
    x, _ = s.surface_state(b, (translation, None))
    np.testing.assert_allclose(x - b.x0, np.tile([1.0, 0.0, 0.0], (len(pts), 1)), atol=1e-9,
                               err_msg="a rigid translation does not move the points")  # fmt: skip


def test_particle_force_load_on_the_elastic_plate(tmp_path):
    """The water column on the plate with load = "particle_force": within 3 % of the Timoshenko
    value too."""
    import dataclasses

    _, w_timo = fourey_reference()
    scene = fourey_scene(0.05, 0.3)
    scene = dataclasses.replace(
        scene, coupling=dataclasses.replace(scene.coupling, load="particle_force")
    )
    out = _Out(tmp_path)
    drive(CoupledModel(scene), scene, out)
    t = np.array([r[0] for r in out.rows])
    w = -np.array([r[1]["w"] for r in out.rows])
    mean = w[t >= 0.15].mean()
    print(f"particle forces: w_mid {mean:.4e} m, {mean / w_timo - 1:+.2%} from Timoshenko")
    assert abs(mean / w_timo - 1) < 0.03
    assert np.ptp(w[t >= 0.15]) < 0.05 * mean
