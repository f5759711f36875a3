"""The plastic shell and beam models (fsi.structure.plastic_shell) solved by the static Newton
solver (fsi.structure.newton): the collapse of a plate at small size."""

import numpy as np
import pytest

from fsi.structure import loads, meshing
from fsi.structure.beam import BeamModel
from fsi.structure.plastic_shell import PlasticShell, solve_static
from fsi.structure.shell import ShellModel

E, SY, T = 200e9, 250e6, 0.01
KY = 2 * SY / (E * T)  # first-yield curvature of the rectangular section
MY = SY * T**2 / 6  # first-yield moment per unit width


def _cantilever(L=1.0, n=4):
    """Narrow beam (uniaxial stress: σ22 = σ12 = 0 in every layer), ν = 0, clamped at x = 0;
    the end rotation is driven (displacement control), the end moment λ follows."""
    sm = meshing.line((0, 0, 0), (L, 0, 0), n, ("x0", "x1"), normal=(0, 0, 1))
    m = BeamModel(sm, E, 0.0, 7800.0, T, degree=2, element="reduced", supports={"x0": "clamped"})
    pl = PlasticShell(m, SY, 0.0, mode="uniaxial")
    return m, pl, m.nearest_dof((L, 0, 0), 0, sub=1)


def test_pure_bending_moment_curvature_and_residual_curvature():
    """Elastic–perfectly-plastic strip in pure bending (uniform M along a cantilever under an
    end moment): M/M_y = 3/2 − ½ (κ_y/κ)² for κ ≥ κ_y, M/M_y = κ/κ_y below (rectangular
    section, uniaxial stress; e.g. Lubliner, *Plasticity Theory*, §4.5), within 1 %. Unloading
    from κ₁ = 4 κ_y is elastic (EI), leaving κ_r = κ₁ − M(κ₁)/(EI) = κ_y (κ₁/κ_y − 3/2 +
    ½ (κ_y/κ₁)²) = 2.53125 κ_y, within 1 %."""
    L = 1.0
    m, pl, dof = _cantilever(L)
    ratios = [0.5, 1.0, 1.5, 2.0, 3.0, 4.0]
    seen = []
    w, recs, solver = solve_static(
        m,
        pl,
        None,
        np.array(ratios) * KY * L,
        point_loads=[(dof, 1.0)],
        increment=0.25 * KY * L,
        control_dof=dof,
        callback=lambda lam, w, rec: seen.append((w.x.array[dof] / L / KY, lam / MY)),
        atol=1e-9 * MY,
    )
    for (r, M), r_target in zip(seen, ratios, strict=True):
        assert r == pytest.approx(r_target, rel=1e-12)
        exact = r if r <= 1 else 1.5 - 0.5 / r**2
        assert M == pytest.approx(exact, rel=0.01), f"M/M_y at κ/κ_y = {r}"
    assert max(rec.iterations for rec in recs) <= 3, "Newton should need few iterations"
    # unload to M = 0 under load control
    rec = solver.solve([0.0])
    assert rec[-1].iterations == 1, "elastic unloading: one exact correction"
    k_res = w.x.array[dof] / L / KY
    assert k_res == pytest.approx(4.0 - 1.5 + 0.5 / 16, rel=0.01), "residual curvature"
    assert pl.section.yielded == 0
    solver.destroy()


def test_simply_supported_plate_collapse_load_coarse():
    """Simply supported (hard) square plate a = 1 m, t = 10 mm, σ_y = 250 MPa, perfectly
    plastic, uniform pressure: the load–deflection curve flattens at the collapse load, compared
    with the yield-line value p_u = 24 m_p/a², m_p = σ_y t²/4 (Johansen's square yield
    criterion; under von Mises the measured collapse load lies a few per cent above it:
    ``fsi study plastic_plate``), within 6 %.
    Coarse 4 x 4 Q2 mesh, centre deflection driven to 10 x the elastic deflection at p_u."""
    a = 1.0
    mp = SY * T**2 / 4
    pu = 24 * mp / a**2
    sm = meshing.rectangle(a, a, 4, 4, "quadrilateral")
    ss = {e: "simply_supported" for e in ("x0", "x1", "y0", "y1")}
    m = ShellModel(sm, E, 0.3, 7800.0, T, degree=2, element="reduced", supports=ss)
    pl = PlasticShell(m, SY, 0.0)
    dof = m.nearest_dof((a / 2, a / 2, 0), 2)
    load = loads.pressure_form(m, 1.0)
    w_el = m.solve_static(load).x.array[dof] * pu  # linear deflection at p_u (signed)
    curve = []
    w, recs, solver = solve_static(
        m,
        pl,
        load,
        w_el * np.array([0.5, 1.0, 2.0, 4.0, 10.0]),
        increment=0.5 * abs(w_el),
        control_dof=dof,
        callback=lambda lam, w, rec: curve.append((w.x.array[dof] / w_el, lam / pu)),
        atol=1e-9 * pu * a**2,
    )
    p = np.array([c[1] for c in curve])
    assert p[0] == pytest.approx(0.5, rel=0.01), "elastic at half the collapse load"
    assert np.all(np.diff(p) > 0), f"load–deflection must rise monotonically: {p}"
    assert (p[-1] - p[-2]) / p[-1] < 0.02, "the curve must have flattened (collapse)"
    assert p[-1] == pytest.approx(1.0, rel=0.06), f"collapse load {p[-1]:.3f} p_u"
    assert max(r.iterations for r in recs) <= 8
    solver.destroy()


def _plastic_plate_scene(pressure, **numerics):
    import fsi.scene as scenes

    material = {"E": E, "nu": 0.3, "density": 7800.0, "yield_stress": SY}
    return scenes.from_dict(
        {
            "scene": {"name": "plate"},
            "shell": [{"thickness": T, "nx": 4, "ny": 4, "material": material}],
            "load": [{"kind": "uniform", "pressure": pressure}],
            "structure": {"numerics": numerics},
        }
    )


def test_scene_with_yield_stress_runs_the_plastic_model(tmp_path):
    """A [[shell]] with a yield_stress is solved by the plastic model (no longer silently
    elastic): below first yield (0.3 p_u; first yield near 0.5 p_u on the curve above) it
    equals the linear solution to round-off with nothing dissipated; at 0.9 p_u the plate has
    yielded, dissipates energy and deflects more than the linear plate (whose deflection is
    linear in p)."""
    from fsi.io import RunOutput
    from fsi.structure.solver import ShellSolver

    pu = 24 * SY * T**2 / 4
    w = {}
    for name, p, plastic in (("el", 0.3, False), ("pl", 0.3, True), ("pl9", 0.9, True)):
        scene = _plastic_plate_scene(p * pu, load_steps=4)
        if not plastic:
            from dataclasses import replace

            sh = scene.shells[0]
            mat = replace(sh.material, yield_stress=None)
            scene = replace(scene, shells=(replace(sh, material=mat),))
        out = RunOutput(tmp_path / name, scene)
        summary = ShellSolver(scene).run(out)
        w[name] = summary["parts"]["plate"]
    w_el = w["el"]["centre_deflection"][2]
    assert w["pl"]["centre_deflection"][2] == pytest.approx(w_el, rel=1e-9)
    assert w["pl"]["dissipated_energy_J"] == 0.0 and w["pl"]["yielded_layers"] == 0.0
    assert w["pl"]["newton_iterations"] == [1, 1, 1, 1]
    assert w["pl9"]["centre_deflection"][2] / (3 * w_el) > 1.2
    assert w["pl9"]["dissipated_energy_J"] > 0 and w["pl9"]["yielded_layers"] > 0.05


def test_scene_refuses_plastic_modes():
    import fsi.scene as scenes

    with pytest.raises(scenes.SceneError, match="natural modes are elastic"):
        _plastic_plate_scene(1e3, analysis="modal")


def test_plastic_dynamics_through_the_scene_save_restore_exact():
    """A plastic plate under a sudden pressure of 0.7 p_u (dynamic overshoot: it yields) run
    by ShellSolver.advance: restoring a saved state (Newmark vectors and the plastic history)
    and advancing again reproduces the same displacement bit for bit; the energy balance
    (kinetic + elastic + dissipated = external work) holds to 1 % of the work."""
    import fsi.scene as scenes
    from fsi.structure.solver import ShellSolver

    pu = 24 * SY * T**2 / 4
    dt = 5e-4  # about T1/40 of this plate
    scene = _plastic_plate_scene(0.7 * pu, analysis="dynamic", time_step=dt)
    scene = scenes.from_dict(
        {
            **scenes.to_dict(scene),
            "load": [{"kind": "uniform", "pressure": 0.7 * pu, "time": "step"}],
        }
    )
    sol = ShellSolver(scene)
    sol.setup_dynamics()
    for _ in range(12):
        sol.advance(dt)
    nm = sol.parts[0].integrator
    assert sol.parts[0].plastic.plastic_fraction() > 0, "the overshoot must yield the plate"
    saved = sol.save_state()
    for _ in range(4):
        sol.advance(dt)
    d1, e1 = nm.d.array.copy(), nm.energies()
    sol.restore_state(saved)
    for _ in range(4):
        sol.advance(dt)
    np.testing.assert_array_equal(nm.d.array, d1)
    e2 = nm.energies()
    assert e2 == e1
    assert e1["dissipated"] > 0
    assert abs(e1["balance"]) < 0.01 * e1["external_work"], e1


def _plastic_vibration(steps_per_period: int, periods: float = 2.0):
    """Cantilever (narrow beam, ν = 0, 8 P2 cells) under a tip force applied suddenly at
    t = 0 whose static root moment is 0.9 M_y: the dynamic overshoot (about 2×) yields the root
    (M_p = 1.5 M_y), after which it vibrates elastically about a bent state. Newmark average
    acceleration, Δt = T1 / steps_per_period. Returns the energies at every step."""
    from fsi.structure.plastic_shell import PlasticNewmark

    L, rho = 1.0, 7800.0
    sm = meshing.line((0, 0, 0), (L, 0, 0), 8, ("x0", "x1"), normal=(0, 0, 1))
    m = BeamModel(sm, E, 0.0, rho, T, degree=2, element="reduced", supports={"x0": "clamped"})
    pl = PlasticShell(m, SY, 0.0, mode="uniaxial")
    EI = E * T**3 / 12
    T1 = 2 * np.pi / 1.875104**2 * np.sqrt(rho * T * L**4 / EI)  # first cantilever period
    nm = PlasticNewmark(m, pl, T1 / steps_per_period)
    f = nm.d.duplicate()
    f.set(0.0)
    f.setValue(m.nearest_dof((L, 0, 0), 1), 0.9 * MY / L)
    f.assemble()
    nm.initialise()
    out = []
    for _ in range(int(periods * steps_per_period)):
        nm.step(f)
        out.append(nm.energies())
    return out, nm


def test_plastic_vibration_energy_balance():
    """Kinetic + stored elastic + dissipated (plastic work) = work of the external force
    (conservation of energy; Newmark γ = ½, β = ¼ conserves it exactly while elastic, and
    during plastic steps the trapezoidal internal work differs from the exact stored +
    dissipated energy by a time-discretisation error that falls with Δt). Measured: imbalance
    9.4e-4 W_ext at T1/50, 3.1e-4 at T1/100."""
    res = {}
    for n in (50, 100):
        e, nm = _plastic_vibration(n)
        W = max(x["external_work"] for x in e)
        bal = np.array([x["balance"] for x in e]) / W
        diss = np.array([x["dissipated"] for x in e])
        assert diss[-1] > 0.3 * W, "the root must yield and dissipate"
        elastic = np.flatnonzero(np.diff(diss) == 0) + 1  # steps without new plastic flow
        assert np.abs(np.diff(bal)[elastic - 1]).max() < 1e-9, "elastic steps conserve energy"
        res[n] = np.abs(bal).max()
        assert nm.newton_its / len(e) < 3, "Newton iterations a step"
    assert res[50] < 2e-3, f"energy imbalance {res[50]:.2e} of the external work"
    assert res[100] < res[50] / 2.5, f"imbalance must fall with Δt: {res}"


@pytest.mark.parametrize("axis", [0, 1])
def test_anisotropic_shell_strip_yields_at_hill_stress(axis):
    """Membrane tension of a flat shell strip (2 x 1 m, 4 x 2 Q2 cells, t = 10 mm, ν = 0.3)
    along x (the local e1 of the generated rectangle) or y (e2), lateral edges free so the
    stress is uniaxial and uniform: with perfect plasticity the end force levels off at
    σ_y/√α1 · t · width along e1 and σ_y/√α2 · t · width along e2 (eq. 19; the α reach the
    shell through the layered section). The end displacement is driven."""
    import ufl
    from dolfinx import fem
    from dolfinx.mesh import meshtags
    from petsc4py import PETSc

    alpha = (1.3, 0.8, 0.9, 1.2)
    lx, ly = (2.0, 1.0) if axis == 0 else (1.0, 2.0)
    sm = meshing.rectangle(lx, ly, 4 if axis == 0 else 2, 2 if axis == 0 else 4)
    m = ShellModel(sm, E, 0.3, 7800.0, T, degree=2, element="reduced", supports={})
    pl = PlasticShell(m, SY, 0.0, alpha)
    msh, V = m.mesh, m.V
    fdim = msh.topology.dim - 1
    msh.topology.create_connectivity(fdim, 0)
    start, end = ("x0", "x1") if axis == 0 else ("y0", "y1")

    def fix(sub, comp, dofs):
        return fem.dirichletbc(PETSc.ScalarType(0), dofs, V.sub(sub).sub(comp))

    bcs = [fix(0, axis, fem.locate_dofs_topological(V.sub(0).sub(axis), fdim, sm.facets(start)))]
    for c in range(3):  # membrane test: no bending, no drilling
        Vc, _ = V.sub(1).sub(c).collapse()
        everywhere = fem.locate_dofs_geometrical((V.sub(1).sub(c), Vc), lambda x: x[0] > -1)
        bcs.append(fem.dirichletbc(PETSc.ScalarType(0), everywhere[0], V.sub(1).sub(c)))
    Vz, _ = V.sub(0).sub(2).collapse()
    allz = fem.locate_dofs_geometrical((V.sub(0).sub(2), Vz), lambda x: x[0] > -1)[0]
    bcs.append(fem.dirichletbc(PETSc.ScalarType(0), allz, V.sub(0).sub(2)))
    other = 1 - axis
    Vo, _ = V.sub(0).sub(other).collapse()
    corner = fem.locate_dofs_geometrical(
        (V.sub(0).sub(other), Vo), lambda x: np.isclose(x[0], 0) & np.isclose(x[1], 0)
    )[0]
    bcs.append(fem.dirichletbc(PETSc.ScalarType(0), corner, V.sub(0).sub(other)))
    m.bcs = bcs
    # unit end traction along the axis on the far edge: ∫ δu_axis ds over that edge

    facets = np.sort(sm.facets(end))
    mt = meshtags(msh, fdim, facets, np.ones(len(facets), dtype=np.int32))
    du, _ = ufl.split(ufl.TestFunction(V))
    load = du[axis] * ufl.ds(domain=msh, subdomain_data=mt, subdomain_id=1)
    length = lx if axis == 0 else ly
    far = (lx, ly / 2, 0.0) if axis == 0 else (lx / 2, ly, 0.0)
    dof = m.nearest_dof(far, axis)
    ey = SY / E
    w, recs, solver = solve_static(
        m,
        pl,
        load,
        np.array([0.5, 2.0, 6.0]) * ey * length,
        increment=0.5 * ey * length,
        control_dof=dof,
        atol=1e-9 * SY * T,
    )
    expected = SY / np.sqrt(alpha[axis]) * T  # N/m of edge
    assert float(solver.lam.value) == pytest.approx(expected, rel=1e-6)
    solver.destroy()


def test_wide_strip_cylindrical_bending_limit_moment():
    """The 2D beam of a wall is a wide strip in cylindrical bending (ε22 = 0, mode
    "plane_stress"): elastic it is the beam's E/(1 − ν²) model exactly; fully plastic the flow
    has ε̇p22 = 0, so ∂φ/∂σ22 = 0 → σ22 = σ11/2 (von Mises) and φ = (√3/2) σ11 = σ_y: the
    limit moment is M_p = (2/√3) σ_y t²/4 (plane-strain bending, e.g. Hill, *The Mathematical
    Theory of Plasticity*, 1950, ch. VI), approached within 1 % at κ = 30 κ_y."""
    L, nu = 1.0, 0.3
    sm = meshing.line((0, 0, 0), (L, 0, 0), 4, ("x0", "x1"), normal=(0, 0, 1))
    m = BeamModel(sm, E, nu, 7800.0, T, degree=2, element="reduced", supports={"x0": "clamped"})
    pl = PlasticShell(m, SY, 0.0)
    dof = m.nearest_dof((L, 0, 0), 0, sub=1)
    seen = []
    ky = 2 * SY * (1 - nu**2) / (E * T)  # a curvature scale near first yield
    w, recs, solver = solve_static(
        m,
        pl,
        None,
        np.array([0.2, 30.0]) * ky * L,
        point_loads=[(dof, 1.0)],
        increment=0.5 * ky * L,
        control_dof=dof,
        callback=lambda lam, w, rec: seen.append(lam),
        atol=1e-9 * MY,
    )
    D = E * T**3 / (12 * (1 - nu**2))
    assert seen[0] == pytest.approx(D * 0.2 * ky, rel=1e-9), "elastic: the E/(1 − ν²) beam"
    assert seen[1] == pytest.approx(2 / np.sqrt(3) * SY * T**2 / 4, rel=0.01), "limit moment"
    solver.destroy()


@pytest.mark.slow
def test_load_above_collapse_is_reported(tmp_path):
    """A static scene loaded past its collapse load (1.2 p_u; the 4 x 4 plate above collapses
    at 1.037 p_u) stops with a message naming the load factor it carried, λ ≈ 1.037/1.2."""
    from fsi.io import RunOutput
    from fsi.structure.newton import NewtonDivergence
    from fsi.structure.solver import ShellSolver

    pu = 24 * SY * T**2 / 4
    scene = _plastic_plate_scene(1.2 * pu, load_steps=4, newton_max_it=12)
    with pytest.raises(NewtonDivergence) as err:
        ShellSolver(scene).run(RunOutput(tmp_path / "run", scene))
    msg = str(err.value)
    assert "carries at most about" in msg
    lam = float(msg.split("λ = ")[1].split(" ")[0])
    assert lam == pytest.approx(1.037 / 1.2, rel=0.02)


@pytest.mark.parametrize(
    "cell, element",
    [("quadrilateral", "reduced"), ("quadrilateral", "mitc"), ("triangle", "reduced")],
)
def test_elastic_range_equals_the_linear_shell(cell, element):
    """Below yield the plastic model's residual and tangent are the linear ShellModel's K w and
    K (to round-off) for each element choice: the quadrature-space layout (points, dof order,
    Voigt factors) is right on quadrilaterals and triangles and the elastic shear/drilling
    terms are those of the element."""
    import dolfinx.fem.petsc
    from dolfinx import fem

    sm = meshing.rectangle(1.0, 1.0, 2, 2, cell)
    ss = {"x0": "clamped"}
    m = ShellModel(sm, E, 0.3, 7800.0, T, degree=2, element=element, supports=ss)
    pl = PlasticShell(m, SY, 0.0)
    w = m.function()
    w.x.array[:] = np.random.default_rng(7).normal(size=len(w.x.array)) * 1e-6
    pl.update(w)
    assert pl.section.yielded == 0
    K = m.assemble_matrix(m.stiffness_form())
    J = m.assemble_matrix(pl.tangent_form())
    Kd = K.convert("dense").getDenseArray()
    Jd = J.convert("dense").getDenseArray()
    np.testing.assert_allclose(Jd, Kd, rtol=0, atol=1e-12 * np.abs(Kd).max())
    r = dolfinx.fem.petsc.assemble_vector(fem.form(pl.residual_form(w)))
    K0 = dolfinx.fem.petsc.assemble_matrix(fem.form(m.stiffness_form()))
    K0.assemble()
    Kw = K0.createVecLeft()
    K0.mult(w.vector, Kw)
    np.testing.assert_allclose(r.array, Kw.array, rtol=0, atol=1e-11 * np.abs(Kw.array).max())
