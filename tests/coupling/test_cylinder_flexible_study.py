"""The arithmetic of `fsi study cylinder_flexible` on known signals: the free-vibration fit and
the code's impulsive histories (the study's coupled run itself is in benchmarks/results)."""

from __future__ import annotations

import math

import numpy as np

from fsi.studies import cylinder_flexible as study


def test_free_frequency_recovers_a_damped_cosine_on_a_drift():
    """u = A e^(−ζωτ) cos(ωτ + φ) + B + D τ at 12.7 Hz, ζ = 1 %, sampled every ms over 0.25 s:
    the fit's frequency within 1e-4 and its damping within 1e-3."""
    t = np.arange(0.0, 0.3, 1e-3)
    w, zeta = 2 * math.pi * 12.7, 0.01
    tau = t - 0.05
    u = 1e-4 * np.exp(-zeta * w * tau) * np.cos(w * tau + 0.7) + 2e-5 + 3e-5 * tau
    fit = study.free_frequency(t, u, 0.05)
    assert abs(fit["frequency_Hz"] / 12.7 - 1) < 1e-4, fit
    assert abs(fit["damping_ratio"] - zeta) < 1e-3, fit


def test_code_histories_follow_the_ground_for_a_slow_pulse():
    """A pulse 20 impulsive periods long: the oscillator follows the ground, S → A_g (to
    (T/T_p)² ≈ 0.25 %), so the code's shear is −m_i A_g with m_i/m = 0.705 at H/R = 1.6 (the
    rigid tank's, EN 1998-4 A.2.1.2)."""
    ts, acc = study.pulse(1.0, 1.5, 2.0)
    t = np.linspace(0.0, 2.0, 401)
    code = study.code_histories(t, ts, acc, 13.3)
    R, H = study.C["R"], study.C["H"]
    m = 1000.0 * math.pi * R * R * H
    mid = np.argmin(np.abs(t - 0.75))
    assert abs(code["S"][mid] - 1.0) < 5e-3, code["S"][mid]
    assert abs(-code["shear"][mid] / m - 0.705) < 5e-3, code["shear"][mid] / m


def test_cos_theta_part_leaves_out_the_other_orders():
    """u_r = a cos θ + b cos 3θ + c cos 2θ + d, with a tangential part: the ring's coefficient
    is a (to rounding); the two points θ = 0, π read a + b (the odd orders come in)."""
    theta = 2 * math.pi * np.arange(study.RING_POINTS) / study.RING_POINTS
    a, b, c, d = 2e-4, 1.5e-3, -7e-4, 3e-4
    ur = a * np.cos(theta) + b * np.cos(3 * theta) + c * np.cos(2 * theta) + d
    ut = 5e-4 * np.sin(2 * theta)
    c, s = np.cos(theta), np.sin(theta)
    u = np.column_stack([ur * c - ut * s, ur * s + ut * c, np.zeros_like(theta)])
    assert abs(study.cos_theta_part(theta, u) - a) < 1e-15, study.cos_theta_part(theta, u)
    half = study.RING_POINTS // 2
    assert abs(0.5 * (u[0, 0] + u[half, 0]) - (a + b)) < 1e-15


def test_rings_read_a_prescribed_wall_displacement():
    """The study's wall (192 quadratic cells) under u = (a cos θ + b cos 3θ)(z/10 m) e_r:
    the rings at z = H and the top read a H/10 m and a within 0.1 % of a (measured 0.003 %;
    the quadratic interpolation of cos 3θ on 24 cells around aliases onto a1)."""
    from dolfinx import fem

    from fsi.coupling.cases import cylinder_tank_scene
    from fsi.structure.parts import wall_part

    scene = cylinder_tank_scene(elements=192, grading=10.0)
    part = wall_part(scene.walls[0], scene, "reduced", fake_fluid=True)
    a, b, top = 2e-4, 1.5e-3, study.C["height"]

    def field(p):
        th = np.arctan2(p[1], p[0])
        ur = (a * np.cos(th) + b * np.cos(3 * th)) * p[2] / top
        return np.vstack([ur * np.cos(th), ur * np.sin(th), 0 * p[0]])

    w = fem.Function(part.model.V)
    w.sub(0).interpolate(field)
    got = study.Rings(part, (study.C["H"], top))(w.x.array)
    want = [a * study.C["H"] / top, a]
    print("ring coefficients / a:", np.array(got) / a)
    assert np.allclose(got, want, rtol=0, atol=1e-3 * a), (got, want)


def test_wall_particles_read_the_walls_compliance_through_their_patches():
    """The study's wall (768 cells) under the pressure p = cos θ (1 − z/H) on z < H, once as the
    consistent traction (the shell's own load, ∫ p δu_r dA) and once as forces p dx² on a lattice
    of points on the wet face at R/dx = 6, the particles' layout: the work Σ F·u the points read
    (through the same binding that loads the wall: `fsi.structure.binding`) against the
    traction's ∫ p u_r dA. Each point standing for its patch of one spacing square: within 1 %
    (measured +0.3 %; +0.7 % on 1564 cells); at their feet the wall dimples under each point
    and reads 1.82 times as compliant (2.77 on 1564 cells)."""
    import ufl

    from fsi.coupling.cases import cylinder_tank_scene
    from fsi.structure import binding
    from fsi.structure.linear_solvers import checked_solve
    from fsi.structure.parts import wall_part

    R, H = study.C["R"], study.C["H"]
    scene = cylinder_tank_scene(elements=768, grading=10.0)
    part = wall_part(scene.walls[0], scene, "reduced", fake_fluid=True)
    m = part.model
    K = m.assemble_matrix("stiffness", diagonal=1.0)
    ksp = m.solver(K, "test_patch_")
    rhs, sol = K.createVecRight(), K.createVecRight()

    def solve(f):
        rhs.array[:] = f
        for bc in m.bcs:
            rhs.array[bc.dof_indices()[0]] = 0.0
        checked_solve(ksp, rhs, sol, "patch compliance")
        return sol.array.copy()

    x = ufl.SpatialCoordinate(m.mesh)
    r = ufl.sqrt(x[0] ** 2 + x[1] ** 2)
    du, _ = ufl.split(ufl.TestFunction(m.V))
    p = x[0] / r * ufl.conditional(ufl.lt(x[2], H), 1.0 - x[2] / H, 0.0)
    f = m.assemble_vector(p * (x[0] * du[0] + x[1] * du[1]) / r * m.dx_load).array.copy()
    work_traction = f @ solve(f)
    dx = R / 6
    n = int(round(2 * math.pi * R / dx))
    th, z = np.meshgrid(2 * math.pi * (np.arange(n) + 0.5) / n, np.arange(dx / 2, H, dx))
    th, z = th.ravel(), z.ravel()
    pts = np.column_stack([R * np.cos(th), R * np.sin(th), z])
    er = np.column_stack([np.cos(th), np.sin(th), 0 * th])
    F = (np.cos(th) * (1 - z / H) * 2 * math.pi * R / n * dx)[:, None] * er
    ratio = {}
    for patch in (dx, None):
        b = binding.bind(part, pts, patch=patch)
        u = solve(binding.point_loads(part, b, F)[0])
        ratio[patch] = np.sum(F * (binding.surface_state(part, b, (u, None))[0] - b.x0))
        ratio[patch] /= work_traction
    ksp.destroy()
    print("work read / traction's:", ratio)
    assert abs(ratio[dx] - 1) < 0.01, ratio
    assert ratio[None] > 1.5, ratio
