"""The solver's interface (contract): runner methods, snapshot, probes, coupling hooks."""

import numpy as np
import pytest

from fsi.fluid.solver import FluidSolver
from fsi.scene.cases import hydrostatic_scene, sloshing_scene


@pytest.fixture(scope="module")
def built():
    """One solver for the module (compiling is the slow part) and its state at t = 0."""
    s = FluidSolver(hydrostatic_scene(dim=2, length=0.1, depth=0.1, spacing=0.01, duration=0.1))
    return s, s.save_state()


@pytest.fixture
def solver(built):
    """The module's solver back at t = 0: no test sees what another one did to it."""
    s, initial = built
    s.restore_state(initial)
    return s


def test_runner_interface(solver):
    s = solver
    assert s.n_fluid == 100 and s.n_boundary > 0
    dt = s.step()
    assert dt > 0 and s.time == pytest.approx(dt) and s.n_steps == 1
    vals = s.probe_values()
    assert set(vals) == {"p_0.1H", "p_0.5H", "eta_mid"}
    assert vals["eta_mid"] == pytest.approx(0.1, abs=2e-3)  # gauge: absolute surface z
    pts, fields = s.snapshot()
    n = s.n_fluid + s.n_boundary
    assert pts.shape == (n, 3) and np.all(pts[:, 1] == 0.0)
    assert fields["velocity"].shape == (n, 3)
    for name in ("density", "pressure", "kind", "id"):
        assert fields[name].shape == (n,), name
    assert (fields["kind"] == 0).sum() == s.n_fluid
    np.testing.assert_array_equal(fields["id"], np.arange(n))
    summ = s.summary()
    for key in ("particles", "neighbours_per_particle", "compile_time_s", "ms_per_step"):
        assert key in summ


def test_save_restore_is_exact(solver):
    s = solver
    st = s.save_state()
    for _ in range(3):
        s.step()
    a, fa = s.snapshot()
    s.restore_state(st)
    for _ in range(3):
        s.step()
    b, fb = s.snapshot()
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(fa["density"], fb["density"])


def test_sample_pressure_and_wall_motion(solver):
    s = solver
    p = s.sample_pressure(np.array([[0.05, 0.0, 0.05], [0.05, 0.0, 0.5]]))
    assert p[0] == pytest.approx(1000 * 9.81 * 0.05, rel=0.03) and p[1] == 0.0  # dry: 0
    ids = s.wall_particles("x+")
    assert len(ids) > 0
    pos, vel = s.wall_positions(ids)
    assert np.all(pos[:, 0] > 0.1)
    s.set_wall_motion(ids, pos + [0.001, 0, 0], np.tile([0.01, 0, 0], (len(ids), 1)))
    s.step()
    pos2, vel2 = s.wall_positions(ids)
    np.testing.assert_allclose(pos2, pos + [0.001, 0, 0])  # held until set again
    np.testing.assert_allclose(vel2[:, 0], 0.01)
    with pytest.raises(ValueError):
        s.set_wall_motion(np.array([0]), pos[:1], vel[:1])  # id 0 is a fluid particle
    with pytest.raises(ValueError):
        s.wall_particles("z+")


def test_harmonic_excitation_is_a_body_force():
    exc = {"kind": "harmonic", "amplitude": 1.0, "frequency": 2.0, "phase": 1.5707963267948966}
    sc = sloshing_scene(spacing=0.05, duration=0.05, amplitude=0.0, excitation=exc)
    s = FluidSolver(sc, warmup=False)
    body = s._body(0.0)
    np.testing.assert_allclose(body, [-1.0, 0.0, -9.81])  # −a_g(t) e_x in the tank frame


def test_options_run_and_stay_finite(tmp_path):
    # every numerical option of [fluid.numerics] through a few steps (smoke, not validation)
    record = tmp_path / "acc.csv"
    record.write_text("# t [s], a [m/s2]\n0.0,0.0\n0.01,0.5\n1.0,0.5\n")
    cases = [
        dict(viscosity="laminar"),
        dict(reinit="shepard", reinit_interval=2),
        dict(energy=True, beta_visc=1.0),
        dict(kernel="wendland", density_diffusion=0.1),
    ]
    for numerics in cases:
        sc = hydrostatic_scene(dim=2, length=0.1, depth=0.1, spacing=0.02, **numerics)
        s = FluidSolver(sc, warmup=False)
        for _ in range(6):
            s.step()
        pts, fields = s.snapshot()
        assert np.isfinite(pts).all() and np.isfinite(fields["pressure"]).all(), numerics
        assert ("energy" in fields) == bool(numerics.get("energy")), numerics
    exc = {"kind": "record", "record": str(record), "direction": "x"}
    s = FluidSolver(sloshing_scene(spacing=0.05, amplitude=0.0, excitation=exc), warmup=False)
    np.testing.assert_allclose(s._body(0.5), [-0.5, 0.0, -9.81])
    s.step()
    assert np.isfinite(s.vel).all()
