"""`fsi check` (the scene's derived values) and the solver take h, c0, B and f1 from the same
functions (`fsi.fluid.scales`, `fsi.fluid.linear_theory`), so they agree, also without gravity.

References: c0 = 10 sqrt(g H) (Monaghan 1994), B = c0² ρ0 / 7 (Tait, the paper's eq. 6), the
time step at rest CFL·min(sqrt(h/g), h/c0) of eq. (12), f1 of ω² = g k tanh(kH) (Lamb 1932,
§257; 0.898 Hz for the paper's 0.8 m x 0.3 m tank), all written out here.
"""

import math

import pytest

from fsi import scene as scenes
from fsi.fluid.solver import FluidSolver
from fsi.scene.cases import hydrostatic_scene


def _no_gravity(**numerics):
    return scenes.from_dict({
        "scene": {"name": "g0", "dimension": 2, "duration": 0.01},
        "tank": {"length": 0.2, "height": 0.2, "fill_depth": 0.1},
        "fluid": {"gravity": 0.0, "numerics": {"spacing": 0.02, **numerics}},
    })  # fmt: skip


def test_check_and_solver_agree():
    scene = hydrostatic_scene(dim=2, length=0.2, depth=0.1, spacing=0.02)
    d, s = scene.derived, FluidSolver(scene, warmup=False)
    g, H, dx = 9.81, 0.1, 0.02
    assert d.h == s.h == 1.5 * dx
    assert d.c0 == s.c0 == pytest.approx(10 * math.sqrt(g * H), rel=1e-15)
    assert d.B == s.B == pytest.approx(d.c0**2 * 1000.0 / 7.0, rel=1e-15)
    assert d.dt_estimate == pytest.approx(0.3 * min(math.sqrt(d.h / g), d.h / d.c0), rel=1e-15)
    k = math.pi / 0.2
    assert d.f1 == pytest.approx(math.sqrt(g * k * math.tanh(k * H)) / (2 * math.pi), rel=1e-15)


def test_no_gravity_auto_sound_speed_is_refused_naming_the_field():
    with pytest.raises(scenes.SceneError, match="fluid.gravity"):
        _no_gravity()


def test_no_gravity_with_a_sound_speed_runs_as_checked():
    scene = _no_gravity(sound_speed=20.0)
    d = scene.derived
    assert d.c0 == 20.0 and d.dt_estimate == pytest.approx(0.3 * d.h / 20.0, rel=1e-15)
    s = FluidSolver(scene)
    assert (s.h, s.c0, s.B) == (d.h, d.c0, d.B)
    dt = s.step()
    assert 0.0 < dt <= d.dt_estimate * (1 + 1e-12)  # at rest: Δt_cv = h/c0 bounds the step
