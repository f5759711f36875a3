"""The hard simple support of a curved edge (``ShellModel.twist_form``: u = 0 by Dirichlet
conditions, θ·n_e = 0 node by node by a penalty) on the circular plate, the bottom disc's O-grid
of :func:`fsi.structure.meshing.disc` (a = 1 m, t = 20 mm: a/t = 50, steel).

References (Kirchhoff, Timoshenko & Woinowsky-Krieger, *Theory of Plates and Shells*, 1959):

- uniform q (§15), with Mindlin's shear term (κ = 5/6):
  w = q (a² − r²) ((5 + ν)/(1 + ν) a² − r²) / (64 D) + q (a² − r²) / (4 κ G t);
- the linearly varying load q = q₁ (r/a) cos φ (§20, what a tank bottom gets under a lateral
  acceleration): w = q₁ r (a² − r²) ((7 + ν) a² − (3 + ν) r²) cos φ / (192 a D (3 + ν)),
  derived here as f(r) cos φ with L f = f'' + f'/r − f/r², L L f = q₁ r/(a D): the particular
  part q₁ r⁵/(192 a D) (L r⁵ = 24 r³, L r³ = 8 r) plus A r + B r³, A and B from w(a) = 0 and
  M_r = −D (f'' + ν (f'/r − f/r²)) = 0 at r = a (checked with sympy in
  :func:`test_reference_solves_the_plate_problem`). Its shear term, built as the uniform
  case's, ψ/(κ G t) with ∇²ψ = −q, ψ(a) = 0: ψ = q₁ r (a² − r²) cos φ / (8 a), is 1.3e-3 …
  1.7e-3 of w here (3e-4 … 4e-4 at a/t = 100); with it the hard support converges to within
  3e-5 at 1024 cells, so it holds to 2 % of itself (the edge-zone terms it leaves out are of
  higher order in t/a).

Mesh error of the hard support (w at r = a/4, a/2, 3a/4 on φ = 0 against the reference,
measured): linear load −9.7e-4 … −3.6e-3 at 64 cells, −9e-6 … −2.6e-4 at 256, −4e-6 … +2.9e-5
at 1024; uniform −3e-4 … −1.3e-3, −2e-5 … −8e-5, −1e-6 … −5e-6. The soft support (θ free)
under the linear load stays +1.9e-3 … +2.0e-3 off at 256 cells and +1.6e-3 … +2.0e-3 at 1024:
its edge zone, where the Kirchhoff twisting moment M_rφ of the rim, which the hard support
carries, is released; under the uniform load M_rφ = 0 and the two agree. At a/t = 100 the soft
offset halves (+0.9e-3 … +1.0e-3 at 1024 cells: the edge zone's O(t/a)) and the hard error is
−1.9e-4 … −5.1e-4 at 256 cells, −1.5e-5 … −2.9e-5 at 1024.
"""

from __future__ import annotations

import numpy as np
import pytest
import ufl

from fsi.structure import analytic, meshing
from fsi.structure.modal import natural_modes
from fsi.structure.shell import ShellModel

E, NU, RHO, A, T = 210e9, 0.3, 7800.0, 1.0, 0.02
Q1 = 1.0e3  # Pa
D = E * T**3 / (12 * (1 - NU**2))
HARD, SOFT = "simply_supported", "soft_simply_supported"
RADII = np.array([0.25, 0.5, 0.75]) * A


def w_linear(r, phi=0.0):
    """Kirchhoff + shear term of the linearly varying load (module docstring)."""
    return analytic.circular_ss_linear_load(E, NU, T, A, Q1, r, phi)


def w_uniform(r):
    return analytic.circular_ss_uniform(E, NU, T, A, Q1, r)


def disc_model(rim, elements=256, cell="quadrilateral", **kw) -> ShellModel:
    n_circ, n_radial = meshing.disc_counts(elements)
    sm = meshing.disc(A, n_circ, n_radial, cell)
    return ShellModel(sm, E, NU, RHO, T, supports={"rim": rim}, **kw)


def load(m, kind):
    x = ufl.SpatialCoordinate(m.mesh)
    q = Q1 * x[0] / A if kind == "linear" else Q1 + 0 * x[0]  # q₁ (r/a) cos φ = q₁ x/a
    return m.traction_form(ufl.as_vector([0, 0, q]))


def deflections(m, w, radii, phi=0.0) -> np.ndarray:
    pts = np.c_[radii * np.cos(phi), radii * np.sin(phi), 0 * radii]
    return m.deflection(w, pts)[:, 2]


def rim_twist(m, w) -> float:
    """max over the rim nodes of |θ·n_e| over max |θ| on the plate."""
    n = m.edge_normal_field("rim").x.array.reshape(-1, 3)
    _, dmap = m.V.sub(1).collapse()
    th = w.x.array[np.asarray(dmap)].reshape(-1, 3)
    on = np.linalg.norm(n, axis=1) > 0.5
    return float(np.abs(np.sum(th[on] * n[on], axis=1)).max() / np.abs(th).max())


def test_edge_normal_field_is_the_geometry_normal():
    """The nodal n_e of the penalty: on the disc's rim (64 cells, 40 rim nodes on the circle)
    the radial unit vector within 1e-8 (measured 4.5e-10: at a vertex the two facets'
    normals, mirror images, average to it; at a mid node the parabola's normal is the circle's
    by symmetry); on a cylinder's rings ∓z to round-off (measured 7e-15)."""
    m = disc_model(HARD, 64)
    nf = m.edge_normal_field("rim")
    x = nf.function_space.tabulate_dof_coordinates()
    n = nf.x.array.reshape(-1, 3)
    on = np.linalg.norm(n, axis=1) > 0.5
    assert on.sum() == 40
    er = x[on] / np.linalg.norm(x[on], axis=1)[:, None]
    assert np.linalg.norm(n[on] - er, axis=1).max() < 1e-8
    assert np.all(np.linalg.norm(n[~on], axis=1) == 0.0), "a normal off the rim"
    sm = meshing.cylinder(1.0, 1.0, 16, 8)
    cyl = ShellModel(sm, E, NU, RHO, 0.01, supports={"bottom": HARD, "top": HARD})
    for edge, nz in (("bottom", -1.0), ("top", 1.0)):
        n = cyl.edge_normal_field(edge).x.array.reshape(-1, 3)
        on = np.linalg.norm(n, axis=1) > 0.5
        assert on.sum() == 32 and np.abs(n[on] - [0.0, 0.0, nz]).max() < 1e-12


def test_reference_solves_the_plate_problem():
    """The §20 deflection satisfies ∇⁴w = q/D, w = 0 and M_r = 0 at r = a (sympy)."""
    sp = pytest.importorskip("sympy")
    r, phi, a, nu, q1, d = sp.symbols("r phi a nu q1 D", positive=True)
    w = q1 * r * (a**2 - r**2) * ((7 + nu) * a**2 - (3 + nu) * r**2) * sp.cos(phi)
    w = w / (192 * a * d * (3 + nu))

    def lap(f):
        return sp.diff(f, r, 2) + sp.diff(f, r) / r + sp.diff(f, phi, 2) / r**2

    assert sp.simplify(lap(lap(w)) - q1 * r / a * sp.cos(phi) / d) == 0
    assert sp.simplify(w.subs(r, a)) == 0
    m_r = -d * (sp.diff(w, r, 2) + nu * (sp.diff(w, r) / r + sp.diff(w, phi, 2) / r**2))
    assert sp.simplify(m_r.subs(r, a)) == 0
    f = sp.lambdify((r, phi), w.subs({a: A, nu: NU, q1: Q1, d: D}))
    for rr, pp in ((0.3, 0.0), (0.7, 1.0)):  # the code's Kirchhoff part is this expression
        code = analytic.circular_ss_linear_load(E, NU, T, A, Q1, rr, pp, mindlin=False)
        assert code == pytest.approx(f(rr, pp), rel=1e-12)


def test_hard_rim_linear_load_is_the_kirchhoff_plate():
    """Hard support: w at r = a/4, a/2, 3a/4 within 5e-4 of the reference (256 cells; the mesh
    error measured there is at most 2.6e-4, module docstring), on φ = 0 and φ = π/3 (the
    cos φ shape); the twist left at the rim nodes below 5e-5 of max |θ| (estimate h/(β a) =
    6e-6, measured 8.5e-6). The soft support is off by more than 1e-3 at every radius and
    its rim twists by more than 1e-2 of max |θ|: the test tells the two apart."""
    out = {}
    for rim in (HARD, SOFT):
        m = disc_model(rim)
        w = m.solve_static(load(m, "linear"))
        out[rim] = [deflections(m, w, RADII, p) / w_linear(RADII, p) - 1 for p in (0, np.pi / 3)]
        out[rim + "_twist"] = rim_twist(m, w)
    hard, soft = np.abs(out[HARD]), np.array(out[SOFT])
    assert hard.max() < 5e-4, f"hard rim off the Kirchhoff plate by {out[HARD]}"
    assert out[HARD + "_twist"] < 5e-5, f"hard rim twists by {out[HARD + '_twist']:.2e}"
    assert soft.min() > 1e-3, f"soft rim not told apart: {soft}"
    assert out[SOFT + "_twist"] > 1e-2


def test_hard_rim_uniform_load_equals_the_soft_one():
    """Uniform load: the rim does not twist by symmetry, so hard = soft within 1e-4 (measured
    4e-5 at 256 cells), and each within 3e-4 of the Mindlin plate (measured −2e-5 … −1.2e-4)
    at r = 0, a/2, 3a/4."""
    radii = np.array([0.0, 0.5, 0.75]) * A
    ws = {}
    for rim in (HARD, SOFT):
        m = disc_model(rim)
        ws[rim] = deflections(m, m.solve_static(load(m, "uniform")), radii)
        err = ws[rim] / w_uniform(radii) - 1
        assert np.abs(err).max() < 3e-4, f"{rim}: off the Mindlin plate by {err}"
    diff = np.abs(ws[HARD] / ws[SOFT] - 1).max()
    assert diff < 1e-4, f"hard and soft rims differ by {diff:.1e} under a uniform load"


def _square(hide: bool) -> tuple[ShellModel, np.ndarray]:
    """The square plate (8 x 8 Q2, a/t = 50) simply supported on its four sides under the
    linear load q₁ x/a; ``hide``: the edges' normal axes hidden, as a curved edge's are, so
    the twist penalty holds θ·n = 0 instead of the Dirichlet condition θ_n = 0."""
    sm = meshing.rectangle(A, A, 8, 8)
    if hide:
        for e in sm.edges.values():
            e.tangent = e.normal = -1
    m = ShellModel(sm, E, NU, RHO, T, supports={e: HARD for e in sm.edges})
    assert bool(m.twist_edges) == hide
    return m, m.solve_static(load(m, "linear")).x.array.copy()


def test_penalty_on_a_straight_edge_is_the_dirichlet_condition(monkeypatch):
    """Both hold θ·n = 0 node by node, so the penalty differs from the Dirichlet condition by
    its consistency error only, ~ h/(β a) = 1.25e-5 at β = 1e4: measured 1.17e-5 of max |u|
    in u and 3.2e-5 of max |θ| in θ (tolerances 3e-5 and 1e-4), and 100 times less at
    β = 1e6 (1.17e-7, 3.19e-7: the O(1/β) of a penalty, checked within 10 %)."""
    m, exact = _square(False)
    du, dt = (np.asarray(m.V.sub(i).collapse()[1]) for i in (0, 1))

    def diffs(w):
        return [np.abs(w[d] - exact[d]).max() / np.abs(exact[d]).max() for d in (du, dt)]

    e4 = diffs(_square(True)[1])
    assert e4[0] < 3e-5 and e4[1] < 1e-4, f"penalty against Dirichlet at β = 1e4: {e4}"
    monkeypatch.setattr(ShellModel, "TWIST_PENALTY", 1e6)
    e6 = diffs(_square(True)[1])
    ratio = np.array(e4) / np.array(e6)
    assert np.all(np.abs(ratio / 100 - 1) < 0.1), f"not O(1/β): {e4} at 1e4, {e6} at 1e6"


def test_cylinder_rings_penalty_is_the_dirichlet_condition():
    """A cylinder (R = H = 1 m, t = 10 mm, 16 x 8 quadratic cells) simply supported at both
    rings under the radial load 1 kPa cos 2φ: each ring is curved, but its in-plane normal is
    ∓z everywhere, so the Dirichlet condition θ_z = 0 (the rings' normal axis given) is the
    exact constraint to compare the penalty with on a curved mesh. Measured: 9.3e-7 of max |u|
    in u and 5.0e-5 of max |θ| in θ (tolerances 1e-5, 2e-4); the soft rings differ by 5.7e-4
    and 1.8e-2."""
    res = {}
    for mode in ("dirichlet", "penalty", "soft"):
        sm = meshing.cylinder(1.0, 1.0, 16, 8)
        if mode == "dirichlet":
            sm.edges["bottom"].normal = sm.edges["top"].normal = 2
        rim = SOFT if mode == "soft" else HARD
        m = ShellModel(sm, E, NU, RHO, 0.01, supports={"bottom": rim, "top": rim})
        assert m.twist_edges == (("bottom", "top") if mode == "penalty" else ())
        x = ufl.SpatialCoordinate(m.mesh)
        r = ufl.sqrt(x[0] ** 2 + x[1] ** 2)
        f = 1e3 * (x[0] ** 2 - x[1] ** 2) / r**2 * ufl.as_vector([x[0] / r, x[1] / r, 0])
        res[mode] = m.solve_static(m.traction_form(f)).x.array.copy()
    du, dt = (np.asarray(m.V.sub(i).collapse()[1]) for i in (0, 1))
    ex = res["dirichlet"]

    def diffs(w):
        return np.array([np.abs(w[d] - ex[d]).max() / np.abs(ex[d]).max() for d in (du, dt)])

    assert np.all(diffs(res["penalty"]) < [1e-5, 2e-4]), diffs(res["penalty"])
    assert np.all(diffs(res["soft"]) > [1e-4, 1e-2]), diffs(res["soft"])


def _linear_hard_rim() -> np.ndarray:
    lin = disc_model(HARD, 64)
    return deflections(lin, lin.solve_static(load(lin, "linear")), RADII)  # w(a/2) = 2.5e-5 m


# 2 s run, 90 s of form compilation on a cold cache (the nonlinear residual and tangent)
@pytest.mark.slow
def test_hard_rim_in_the_nonlinear_path():
    """The Newton path of geometry = 'nonlinear' takes the twist penalty through its energy
    (residual and tangent by ufl.derivative): under the linear load (w ~ t/800) it gives the
    linear hard-rim deflection within 3e-5 (measured −2.8e-6, the geometric nonlinearity
    ~ (w/t)²); with a soft rim it is 3.3e-3 … 4.8e-3 off (64 cells), so a path without the
    penalty fails."""
    w_lin = _linear_hard_rim()
    nl = disc_model(HARD, 64, geometry="nonlinear")
    assert nl.twist_edges == ("rim",)
    w_nl = deflections(nl, nl.solve_static(load(nl, "linear"), steps=1), RADII)
    assert np.abs(w_nl / w_lin - 1).max() < 3e-5, f"Newton {w_nl} against linear {w_lin}"


def test_hard_rim_in_the_plastic_path():
    """The layered plastic section in its elastic range takes the twist penalty in its
    elastic rest (residual and tangent): the linear hard-rim deflection within 1e-9 (measured
    5e-13: the Lobatto rule through the thickness is exact for the elastic section); with a
    soft rim 3.3e-3 … 4.8e-3 off (64 cells)."""
    from fsi.structure.plastic_shell import PlasticShell, solve_static

    w_lin = _linear_hard_rim()
    pm = disc_model(HARD, 64)
    pl = PlasticShell(pm, 1e12)  # never yields
    w_pl, _, solver = solve_static(pm, pl, load(pm, "linear"), [1.0])
    solver.destroy()
    w_pl = deflections(pm, w_pl, RADII)
    assert np.abs(w_pl / w_lin - 1).max() < 1e-9, f"plastic {w_pl} against linear {w_lin}"


@pytest.mark.parametrize(
    "kind",
    # nonlinear: 0.6 s run, 80 s of form compilation on a cold cache (its energy, force, tangent)
    ["linear", "plastic", pytest.param("nonlinear", marks=pytest.mark.slow)],
)
def test_hard_rim_in_newmark(kind):
    """The Newmark integrators take the penalty in their stiffness (linear) or their internal
    force and tangent (nonlinear geometry; the plastic section in its elastic range): one step
    of the average-acceleration rule from rest (a0 = 0) under the linear load with Δt = 4 s,
    100 periods of the lowest mode (24.7 Hz), solves (K + 4M/Δt²) d = f, the static state to
    (ω₁Δt)⁻² = 4e-7 in the lowest mode: within 1e-4 of the linear static hard-rim deflection
    (measured −1.4e-6 linear and plastic, −4.3e-6 nonlinear); the soft rim is 3.3e-3 …
    4.8e-3 off it (64 cells)."""
    from fsi.structure.dynamics import Newmark
    from fsi.structure.plastic_shell import PlasticNewmark, PlasticShell

    static = _linear_hard_rim()
    m = disc_model(HARD, 64, geometry="nonlinear" if kind == "nonlinear" else "linear")
    if kind == "plastic":
        nm = PlasticNewmark(m, PlasticShell(m, 1e12), dt=4.0)  # never yields
    else:
        nm = Newmark(m, dt=4.0)
    nm.initialise()
    nm.step(m.assemble_vector(load(m, "linear")))
    err = deflections(m, nm.function("d"), RADII) / static - 1
    assert np.abs(err).max() < 1e-4, f"Newmark ({kind}) off the static hard rim by {err}"


def _ss_frequency_parameter(n: int, nu: float) -> float:
    """λ² of the lowest mode with n nodal diameters of the simply supported Kirchhoff circular
    plate: the first root of J_{n+1}(λ)/J_n(λ) + I_{n+1}(λ)/I_n(λ) = 2λ/(1 − ν) (Leissa,
    *Vibration of Plates*, NASA SP-160, 1969, eq. 2.13; tabulated λ² = 4.935 (n = 0) and
    13.898 (n = 1) for ν = 0.3, Table 2.3)."""
    from scipy.optimize import brentq
    from scipy.special import iv, jn_zeros, jv

    def f(x):
        return jv(n + 1, x) / jv(n, x) + iv(n + 1, x) / iv(n, x) - 2 * x / (1 - nu)

    return brentq(f, 1.0, jn_zeros(n, 1)[0] - 1e-9) ** 2  # below J_n's first zero, a pole


def test_hard_rim_modes_are_the_mindlin_plate():
    """The stiffness of the dynamics (modal analysis and Newmark assemble the same form)
    carries the penalty: the lowest axisymmetric (n = 0) and one-diameter (n = 1, a pair)
    frequencies of the hard-rim disc (256 cells) against Leissa's Kirchhoff λ² lowered by
    shear and rotary inertia to first order, f = f_K (1 − λ² (t/a)² (1 + 2/(κ(1 − ν)))/24)
    (Mindlin 1951, J. Appl. Mech. 18, exact for a hard simply supported rectangle, with
    k² = λ²/a²): −3.6e-4 and −1.03e-3 here, within 3e-4 (measured −3.2e-4 and −8.9e-4 at 256
    cells, −3.4e-4 and −9.9e-4 at 1024). The soft rim's n = 1 mode is −1.9e-3 off, outside."""
    lam = {n: _ss_frequency_parameter(n, NU) for n in (0, 1)}
    assert lam[0] == pytest.approx(4.935, abs=2e-3) and lam[1] == pytest.approx(13.898, abs=2e-3)
    shear = (T / A) ** 2 * (1 + 2 / (5 / 6 * (1 - NU))) / 24
    f_ref = {
        n: lam[n] / (2 * np.pi * A**2) * np.sqrt(D / (RHO * T)) * (1 - lam[n] * shear)
        for n in (0, 1)
    }
    freqs = {rim: natural_modes(disc_model(rim), 3)[0] for rim in (HARD, SOFT)}
    err = [freqs[HARD][i] / f_ref[n] - 1 for i, n in ((0, 0), (1, 1), (2, 1))]
    assert np.abs(err).max() < 3e-4, f"hard rim off the Mindlin plate by {err}"
    assert freqs[SOFT][1] / f_ref[1] - 1 < -3e-4, f"soft rim {freqs[SOFT]} not told apart"


def test_a_fold_takes_no_hard_support():
    """The junction ring of a tank shell (wall and bottom, one mesh) joins two cells on each
    facet: its in-plane normal is not one, so the hard support is refused there."""
    sm = meshing.tank_shell(1.0, 1.0, 16, 3, 4)
    with pytest.raises(ValueError, match="fold"):
        ShellModel(sm, E, NU, RHO, T, supports={"ring": HARD, "top": "free"})


def test_hard_rim_on_triangles():
    """P3 triangles (the 'reduced' element's triangle; each quadrilateral of the 256-cell
    O-grid split in two): the linear-load reference within 5e-4 (measured +1e-5 … −6.4e-5;
    −1.8e-3 at 64 cells), the soft rim more than 1e-3 off (measured +2.8e-3 … +3.5e-3)."""
    for rim, ok in ((HARD, lambda e: np.abs(e).max() < 5e-4), (SOFT, lambda e: e.min() > 1e-3)):
        m = disc_model(rim, 256, "triangle")
        w = m.solve_static(load(m, "linear"))
        err = deflections(m, w, RADII) / w_linear(RADII) - 1
        assert ok(err), f"{rim} on triangles off by {err}"
    assert rim_twist(m, w) > 1e-2  # the soft rim's
