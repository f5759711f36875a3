"""Curved shells, linear (pressurised cylinders and hemisphere, a tank wall, at small size):
quadratic cells with the director from the geometry
(fsi.structure.kinematics.curved_frame_functions)."""

from __future__ import annotations

import numpy as np
import pytest
import ufl
from dolfinx import fem

from fsi.structure import loads, meshing
from fsi.structure.shell import ShellModel

E, NU = 2.0e11, 0.3


def _beta(R, t, nu=NU):
    """Decay rate of the edge bending of a cylinder, β⁴ = 3(1-ν²)/(R t)² (Timoshenko &
    Woinowsky-Krieger, Theory of Plates and Shells, 1959, §114, eq. 275)."""
    return (3 * (1 - nu**2)) ** 0.25 / np.sqrt(R * t)


@pytest.fixture(scope="module")
def pressurised():
    """R = 1, t = 0.01, H = 2 cylinder, clamped base, free top, internal pressure p."""
    R, t, H, p = 1.0, 0.01, 2.0, 1.0e5
    sm = meshing.cylinder(R, H, 16, 48, grading=6.0)
    m = ShellModel(sm, E, NU, 7850.0, t, supports={"bottom": "clamped"})
    w = m.solve_static(loads.pressure_form(m, p))
    return m, w, R, t, p


def test_pressurised_cylinder_hoop_strain_away_from_the_base(pressurised):
    # membrane solution with free axial stretch: u_r = p R²/(E t) (hoop strain p R/(E t))
    m, w, R, t, p = pressurised
    zs = np.array([0.8, 1.2, 1.6, 1.95])
    phi = np.pi / 16 * np.array([0, 3, 10, 21])  # on nodes (16 quadratic cells around)
    pts = np.stack([R * np.cos(phi), R * np.sin(phi), zs], axis=1)
    u = m.deflection(w, pts)
    ur = np.sum(u[:, :2] * pts[:, :2], axis=1) / R
    w_inf = p * R**2 / (E * t)
    assert np.allclose(ur / w_inf, 1.0, atol=1e-3), ur / w_inf


def test_clamped_base_bending_boundary_layer_against_the_classical_solution(pressurised):
    # Timoshenko & Woinowsky-Krieger §114: w = w∞ [1 - e^{-βz}(cos βz + sin βz)],
    # base moment M0 = p/(2β²) (thin-shell theory; the Reissner-Mindlin shell differs by the
    # transverse shear of the layer, (βt)² ~ 2 %, so 1 % of w∞ and 3 % of M0)
    m, w, R, t, p = pressurised
    beta, w_inf = _beta(R, t), p * R**2 / (E * t)
    zs = np.array([0.05, 0.1, 0.2, 0.3, 0.5])
    u = m.deflection(w, np.stack([R + 0 * zs, 0 * zs, zs], axis=1))
    exact = w_inf * (1 - np.exp(-beta * zs) * (np.cos(beta * zs) + np.sin(beta * zs)))
    assert np.max(np.abs(u[:, 0] - exact)) < 0.01 * w_inf, (u[:, 0] / w_inf, exact / w_inf)
    M = m.evaluate(m.resultants(w, "DG", 2)["bending_moments"], [[R, 0.0, 0.0]])[0]
    M0 = p / (2 * beta**2)
    assert abs(M[0] - M0) < 0.03 * M0, (M[0], M0)


def _ovalised(nc: int, element: str) -> float:
    """u_r at φ = 0 over the ring solution w0 = p R⁴/(9 D), ν = 0, for a cylinder under
    p cos 2φ with only symmetry constraints (u_z = 0 at the base; u_x = 0 on x = 0; u_y = 0
    on y = 0: the exact solution satisfies them with no reaction)."""
    R, t, H, p0 = 1.0, 0.01, 0.25, 1.0e3
    sm = meshing.cylinder(R, H, nc, 1)
    m = ShellModel(sm, E, 0.0, 7850.0, t, element=element)

    def fix(comp, where):
        Vi = m.V.sub(0).sub(comp)
        Vc, _ = Vi.collapse()
        return fem.dirichletbc(fem.Function(Vc), fem.locate_dofs_geometrical((Vi, Vc), where), Vi)

    m.bcs = [
        fix(2, lambda x: x[2] < 1e-9),
        fix(0, lambda x: np.abs(x[0]) < 1e-9),
        fix(1, lambda x: np.abs(x[1]) < 1e-9),
    ]
    x = ufl.SpatialCoordinate(m.mesh)
    w = m.solve_static(
        loads.pressure_form(m, p0 * (x[0] ** 2 - x[1] ** 2) / (x[0] ** 2 + x[1] ** 2))
    )
    D = E * t**3 / 12
    return float(m.deflection(w, [[R, 0.0, H / 2]])[0, 0] / (p0 * R**4 / (9 * D)))


def test_ovalisation_converges_on_curved_cells_and_the_full_membrane_rule_locks():
    # reference: inextensional ring bending under p cos nφ, w = p R⁴ cos nφ / (D (n²-1)²)
    # (Timoshenko & Gere, Theory of Elastic Stability, §7.5), n = 2; bending-dominated, so
    # the membrane locking of curved quadratic cells shows at the full membrane rule
    errs = [abs(_ovalised(nc, "reduced") - 1.0) for nc in (4, 8, 16)]
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert errs[-1] < 1e-3 and np.all(rates > 3.0), (errs, rates)
    print(f"ovalisation errors {errs}, rates {rates}")
    locked = _ovalised(16, "full")
    print(f"full membrane rule, 16 cells: {locked:.4f} of w0")
    assert locked < 0.2, f"the full rule should lock on curved cells (got {locked:.3f} of w0)"


def test_tank_wall_hydrostatic_hoop_stress_and_base_moment():
    # a cylindrical tank wall at small height: steel wall R = 5 m, t = 10 mm, water to d = 1.6 m
    # (H = 2 m), clamped base, free top. Membrane: N_θ = ρ g (d - z) R away from the base;
    # base moment of the beam on elastic foundation (Timoshenko & Woinowsky-Krieger §117):
    # M0 = (1 - 1/(βd)) ρ g d/(2β²)
    R, t, H, d, rho_g = 5.0, 0.01, 2.0, 1.6, 1000.0 * 9.81
    sm = meshing.cylinder(R, H, 16, 40, grading=8.0)
    m = ShellModel(sm, 2.1e11, NU, 7850.0, t, supports={"bottom": "clamped"})
    L = loads.pressure_form(m, loads.hydrostatic_pressure(m, 1000.0, 9.81, d))
    w = m.solve_static(L)
    res = m.resultants(w, "DG", 2)
    z = 1.0
    N = m.evaluate(res["membrane_forces"], [[R, 0.0, z]])[0]
    hoop = rho_g * (d - z) * R
    assert abs(N[1] - hoop) < 0.02 * hoop, (N[1], hoop)
    beta = _beta(R, t)
    M0 = (1 - 1 / (beta * d)) * rho_g * d / (2 * beta**2)
    M = m.evaluate(res["bending_moments"], [[R, 0.0, 0.0]])[0]
    assert abs(M[0] - M0) < 0.03 * M0, (M[0], M0)


def test_hemisphere_and_panel_meshes_are_curved_and_closed():
    # geometry checks: nodes on the exact surface, area against the closed form
    hs = meshing.hemisphere(1.0, 6)
    x = hs.mesh.geometry.x
    assert np.allclose(np.linalg.norm(x, axis=1), 1.0, atol=1e-9)
    area = fem.assemble_scalar(fem.form(1.0 * ufl.dx(domain=hs.mesh)))
    assert abs(area - 2 * np.pi) < 1e-3 * 2 * np.pi, area
    pn = meshing.cylindrical_panel(2.0, 1.0, np.pi / 3, 6, 3)
    area = fem.assemble_scalar(fem.form(1.0 * ufl.dx(domain=pn.mesh)))
    assert abs(area - 2.0 * np.pi / 3) < 1e-4, area
    assert sorted(pn.edges) == ["bottom", "side0", "side1", "top"]


def test_a_written_quadratic_mesh_reads_back_curved(tmp_path):
    # the meshes/ scripts path: write_msh then from_file keeps the quadratic geometry and
    # the named edges; the same pressurised panel answer from both meshes
    path = tmp_path / "panel.msh"
    a = meshing.write_msh(path, meshing.cylindrical_panel, 1.0, 1.0, np.pi / 2, 4, 4)
    b = meshing.from_file(path, normal=meshing._radial(-1.0), e1=(0.0, 0.0, 1.0))
    assert sorted(b.edges) == sorted(a.edges)
    assert np.allclose(np.sort(a.mesh.geometry.x, axis=0), np.sort(b.mesh.geometry.x, axis=0))
    sup = {"bottom": "clamped", "top": "clamped", "side0": "clamped", "side1": "clamped"}
    u = []
    for sm in (a, b):
        m = ShellModel(sm, E, NU, 7850.0, 0.01, supports=sup)
        assert m.curved
        w = m.solve_static(loads.pressure_form(m, 1.0e4))
        u.append(m.deflection(w, [[np.cos(0.0), 0.0, 0.5]])[0])
    assert np.allclose(u[0], u[1], rtol=1e-8, atol=1e-14), u


def test_cylinder_tank_study_classical_solution_and_coarse_mesh():
    # the study's closed form satisfies its own boundary conditions (w = w' = 0 at the base,
    # M(0) = M0, membrane w far up), and the scene-size wall on its coarsest mesh is near it
    from fsi.studies import cylinder_tank as ct

    z = np.array([0.0, 1e-6, 5.0])
    w, M = ct.classical(z)
    b = ct.beta()
    M0 = (1 - 1 / (b * ct.D)) * ct.RHO_G * ct.D / (2 * b**2)
    # slope at the base, against the scale β w∞ of the layer
    assert w[0] == 0 and abs(w[1] / 1e-6) < 1e-4 * b * w[2] and abs(M[0] / M0 - 1) < 1e-12
    assert abs(w[2] / (ct.RHO_G * (ct.D - 5.0) * ct.R**2 / (ct.E * ct.T)) - 1) < 1e-9
    r = ct.analyse(16, 15, 40.0)
    assert r["hoop_stress_error_max"] < 0.01 and abs(r["base_moment_error"]) < 0.03, r


def test_pressurised_hemisphere_takes_the_membrane_expansion():
    # doubly curved, unstructured quadratic quads, the frame through the pole: under internal
    # pressure a sphere expands uniformly by δ = p R² (1 - ν)/(2 E t) (membrane state,
    # N = p R/2; Timoshenko & Woinowsky-Krieger §105). The equator rests on rollers (u_z = 0)
    # and symmetry planes fix the rigid motions: the membrane state meets them exactly.
    R, t, p = 1.0, 0.01, 1.0e5
    sm = meshing.hemisphere(R, 8)
    m = ShellModel(sm, E, NU, 7850.0, t)

    def fix(comp, where):
        Vi = m.V.sub(0).sub(comp)
        Vc, _ = Vi.collapse()
        return fem.dirichletbc(fem.Function(Vc), fem.locate_dofs_geometrical((Vi, Vc), where), Vi)

    m.bcs = [
        fix(2, lambda x: np.abs(x[2]) < 1e-9),
        fix(0, lambda x: np.abs(x[0]) < 1e-9),
        fix(1, lambda x: np.abs(x[1]) < 1e-9),
    ]
    w = m.solve_static(loads.pressure_form(m, p))
    delta = p * R**2 * (1 - NU) / (2 * E * t)
    X = m.mesh.geometry.x[:: max(1, len(m.mesh.geometry.x) // 40)]
    u = m.deflection(w, X)
    ur = np.sum(u * X, axis=1) / np.linalg.norm(X, axis=1)
    print(f"hemisphere u_r / δ in [{ur.min() / delta:.5f}, {ur.max() / delta:.5f}]")
    assert np.allclose(ur / delta, 1.0, atol=0.01), (ur.min() / delta, ur.max() / delta)


def test_nonlinear_curved_shell_tends_to_the_linear_one_and_is_stress_free_at_rest():
    # linear limit on curved cells: at u_r/R ~ 5e-5 the total-Lagrangian shell is the linear one
    # (a reference frame that is not orthonormal at the quadrature points would prestress it)
    R, t, p = 1.0, 0.01, 1.0e5
    sm = meshing.cylinder(R, 1.0, 8, 8, grading=2.0)
    u = {}
    for g in ("linear", "nonlinear"):
        m = ShellModel(sm, E, NU, 7850.0, t, supports={"bottom": "clamped"}, geometry=g)
        if g == "nonlinear":
            at_rest = fem.assemble_vector(fem.form(m.internal_force_form(m.function())))
            assert np.abs(at_rest.array).max() < 1e-6 * p * R, "residual stress at rest"
        w = m.solve_static(loads.pressure_form(m, p), steps=1)
        u[g] = m.deflection(w, np.array([[R, 0, 0.8], [R, 0, 0.1]]))[:, 0]
    assert np.allclose(u["nonlinear"] / u["linear"], 1.0, atol=1e-3), u


def test_closed_tank_with_bottom_and_roof_under_internal_pressure():
    # a closed surface with its normals all inward: ∫ e3 dA = 0. Under internal pressure the
    # closed ends load the wall with N_x = p R/2 and the hoop force is N_θ = p R (equilibrium;
    # Timoshenko & Woinowsky-Krieger §114): both as circumferential means at mid-height, where
    # the end load has come through the flat plates and the folds (directors kept apart there,
    # kinematics.FOLD_ANGLE_DEG). The means, because the unstructured plates are not
    # axisymmetric and excite low-n wall modes that reach mid-height (u_r varies by ±30 %
    # around; measured means 0.9994 and 0.9998).
    R, t, H, p = 1.0, 0.01, 2.0, 1.0e5
    sm = meshing.cylinder(R, H, 16, 24, bottom=True, roof=True)
    assert sm.edges == {}
    m = ShellModel(sm, E, NU, 7850.0, t)
    net = [fem.assemble_scalar(fem.form(m.e3[i] * m.dx_load)) for i in range(3)]
    assert np.allclose(net, 0.0, atol=1e-6), net

    def fix(comp, where):
        Vi = m.V.sub(0).sub(comp)
        Vc, _ = Vi.collapse()
        return fem.dirichletbc(fem.Function(Vc), fem.locate_dofs_geometrical((Vi, Vc), where), Vi)

    m.bcs = [  # symmetry planes x = 0, y = 0, z = H/2 (the exact solution needs no reaction)
        fix(0, lambda x: np.abs(x[0]) < 1e-9),
        fix(1, lambda x: np.abs(x[1]) < 1e-9),
        fix(2, lambda x: np.abs(x[2] - H / 2) < 1e-9),
    ]
    w = m.solve_static(loads.pressure_form(m, p))
    ph = np.arange(32) * np.pi / 16
    X = np.stack([R * np.cos(ph), R * np.sin(ph), H / 2 + 0 * ph], axis=1)
    N = m.evaluate(m.resultants(w, "DG", 2)["membrane_forces"], X)
    assert abs(N[:, 0].mean() / (p * R / 2) - 1) < 0.01, N[:, 0].mean() / (p * R / 2)
    assert abs(N[:, 1].mean() / (p * R) - 1) < 0.01, N[:, 1].mean() / (p * R)
