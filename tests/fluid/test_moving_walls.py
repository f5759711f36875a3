"""The coupling hook `set_wall_motion` against the body-force formulation (fake partner).

A rigid tank with base acceleration a_g(t) = a0 cos(ω t), from rest, computed twice:
(A) walls fixed, body force −a_g(t) in the tank frame (what rigid-tank scenes do);
(B) every wall particle moved by the partner to X(t) = a0/ω² (1 − cos ω t) with velocity
    X'(t) before each step, no body force (inertial frame), gauges moving with the tank.
The two are the same physics (Galilean/Einstein equivalence for a rigid tank), so the
wall elevations must agree; tolerance 1 mm on a response of about 50 mm (measured: 0.2 mm).
"""

import math

import numpy as np

from fsi.fluid.linear_theory import sloshing_frequency
from fsi.fluid.solver import FluidSolver
from fsi.scene.cases import sloshing_scene


def test_moving_walls_equal_body_force():
    f = sloshing_frequency(0.8, 0.3)  # the tank of sloshing_scene
    w, a0, dx, t_end = 2 * math.pi * f, 0.5, 0.02, 1.5
    exc = {"kind": "harmonic", "amplitude": a0, "frequency": f, "phase": math.pi / 2}
    a = FluidSolver(sloshing_scene(spacing=dx, amplitude=0.0, excitation=exc, kernel="wendland"))
    b = FluidSolver(sloshing_scene(spacing=dx, amplitude=0.0, kernel="wendland"))
    ids = np.concatenate([b.wall_particles(side) for side in ("bottom", "x-", "x+")])
    p0, _ = b.wall_positions(ids)

    def x_of(t):
        return a0 / w**2 * (1 - math.cos(w * t))

    def v_of(t):
        return a0 / w * math.sin(w * t)

    rows_a, rows_b = [], []
    while a.time < t_end:
        a.step()
        rows_a.append((a.time, a.elevation(0.8), a.elevation(0.0)))
    while b.time < t_end:
        t = b.time
        b.set_wall_motion(ids, p0 + [x_of(t), 0, 0], np.tile([v_of(t), 0, 0], (len(ids), 1)))
        b.step()
        x = x_of(b.time)
        rows_b.append((b.time, b.elevation(0.8 + x), b.elevation(0.0 + x)))
    ra, rb = np.array(rows_a), np.array(rows_b)
    times = np.arange(0.25, t_end + 1e-9, 0.25)
    ea = np.array([np.interp(times, ra[:, 0], ra[:, k]) for k in (1, 2)])
    eb = np.array([np.interp(times, rb[:, 0], rb[:, k]) for k in (1, 2)])
    print("\nelevation - H [mm], body force:", np.round(1e3 * (ea - 0.3), 2).tolist())
    print("elevation - H [mm], moved walls:", np.round(1e3 * (eb - 0.3), 2).tolist())
    assert np.abs(ea - 0.3).max() > 0.03, "the excitation produced no sloshing"
    diff = np.abs(ea - eb).max()
    assert diff < 1e-3, f"moved walls and body force differ by {1e3 * diff:.2f} mm (limit 1 mm)"
