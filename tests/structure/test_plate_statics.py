"""Verification of the shell statics against plate theory: Navier and Timoshenko plates, no shear
locking.

References (:mod:`fsi.structure.analytic`, each series checked against its source's table):
- Navier double-sine series of a simply supported rectangular plate (Timoshenko &
  Woinowsky-Krieger, *Theory of Plates and Shells*, 2nd ed., §28-30), with the Mindlin
  (thick plate) factor 1 + D k²/(k_s G t) per term for the hard simple support, for which the
  sine series is the exact Reissner–Mindlin solution (e.g. Reddy, *Theory and Analysis of
  Elastic Plates and Shells*, §10.2);
- clamped square plate under uniform pressure: w_max = 0.00126 q a⁴/D (Timoshenko &
  Woinowsky-Krieger, Table 35, ν = 0.3).
"""

import numpy as np
import pytest

from fsi.structure import analytic, loads, meshing
from fsi.structure.shell import ShellModel

E, NU, A, Q0 = 210e9, 0.3, 1.0, 1.0e3
SS = {e: "simply_supported" for e in ("x0", "x1", "y0", "y1")}
CLAMPED = {e: "clamped" for e in ("x0", "x1", "y0", "y1")}
CENTRE = [[A / 2, A / 2, 0.0]]


def rigidity(t):
    return analytic.rigidity(E, NU, t)


def navier(t, x, y, load="uniform", mindlin=True):
    """Deflection w and moment M_x of the SS square plate (side A) at (x, y), load Q0 [Pa]
    (:func:`fsi.structure.analytic.navier_ss`, checked against T&WK's table below).

    uniform: q = Q0; triangular: q = Q0 (1 - x/A) (hydrostatic, zero at x = A).
    """
    w, mx, _ = analytic.navier_ss(E, NU, t, A, A, Q0, x, y, load=load, mindlin=mindlin)
    return w, mx


def test_navier_series_matches_timoshenko_table():
    """The Kirchhoff series reproduces T&WK Table 8 (b/a = 1, ν = 0.3): centre deflection
    0.00406 q a⁴/D and centre moments M_x = M_y = 0.0479 q a²."""
    t = 0.01 * A
    w, mx, my = analytic.navier_ss(E, NU, t, A, A, Q0, A / 2, A / 2, mindlin=False)
    assert round(w * rigidity(t) / (Q0 * A**4), 5) == 0.00406
    assert round(mx / (Q0 * A**2), 4) == round(my / (Q0 * A**2), 4) == 0.0479


def solve(n, t, supports, cell="quadrilateral", element="reduced", p=None):
    sm = meshing.rectangle(A, A, n, n, cell)
    model = ShellModel(sm, E, NU, 7800.0, t, element=element, supports=supports)
    w = model.solve_static(loads.pressure_form(model, Q0 if p is None else p(model)))
    return model, w


def test_simply_supported_uniform_navier_and_rate():
    """Thin plate t/a = 0.01, centre deflection within 0.5 %, moment within 2 %, rate fitted."""
    t = 0.01 * A
    w_ref, m_ref = navier(t, A / 2, A / 2)
    hs, errs = [], []
    for n in (2, 4, 8, 16):
        model, w = solve(n, t, SS)
        wc = -model.deflection(w, CENTRE)[0, 2]  # positive pressure pushes along -z
        hs.append(A / n)
        errs.append(abs(wc / w_ref - 1))
        print(f"n={n:3d} dofs={model.num_dofs():6d} w={wc:.6e} ref={w_ref:.6e} err={errs[-1]:.2e}")
    mx = -model.evaluate(model.resultants(w, "DG", 2)["bending_moments"], CENTRE)[0, 0]
    rate = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    print(f"M_x centre {mx:.6f} ref {m_ref:.6f} err {mx / m_ref - 1:+.3%}; fitted rate {rate:.2f}")
    assert errs[-1] < 5e-3, f"centre deflection error {errs[-1]:.2e} >= 0.5 %"
    assert abs(mx / m_ref - 1) < 0.02, f"centre moment {mx} vs series {m_ref}"
    # Q_k Lagrange elements, k >= 2, on uniform rectangular meshes: for second-order elliptic
    # problems the nodal values converge like h^(k+2) (superconvergence; Wahlbin,
    # *Superconvergence in Galerkin Finite Element Methods*, LNM 1605, 1995), so h^4 is
    # expected for Q2 (with the Mindlin system and reduced shear this is an expectation, not
    # a theorem). Measured: 4.13 fitted over the four meshes (2x2 is pre-asymptotic) and 4.02
    # between the last two.
    last = np.log(errs[-2] / errs[-1]) / np.log(hs[-2] / hs[-1])
    print(f"rate between the two finest meshes {last:.2f}")
    assert abs(rate - 4) < 0.3, f"fitted deflection error rate {rate:.2f}, expected 4 (Q2)"
    assert abs(last - 4) < 0.2, f"asymptotic deflection error rate {last:.2f}, expected 4 (Q2)"


def test_simply_supported_hydrostatic():
    """Triangular pressure Q0 (1 - x/a) (hydrostatic, level = a along x): 1 %."""
    t = 0.01 * A
    model, w = solve(
        8, t, SS, p=lambda m: loads.hydrostatic_pressure(m, Q0 / 9.81 / A, 9.81, A, "x")
    )
    for x in (0.25, 0.5, 0.75):
        ref = navier(t, x * A, A / 2, load="triangular")[0]
        wc = -model.deflection(w, [[x * A, A / 2, 0.0]])[0, 2]
        print(f"x/a={x}: w={wc:.6e} series={ref:.6e} err={wc / ref - 1:+.3%}")
        assert abs(wc / ref - 1) < 0.01, f"hydrostatic deflection at x/a={x}: {wc} vs {ref}"


def test_clamped_uniform_timoshenko():
    """Clamped square plate, w_c = 0.00126 q a⁴/D (T&WK Table 35) within 1 %.

    T&WK give three digits, so 1 % is also about what their table can resolve. The precise
    value 0.00126532 q a⁴/D (Taylor & Govindjee, Commun. Numer. Meth. Engng 20 (2004) 757,
    Table I) is checked to 0.2 %. That covers the 8x8 discretisation error (measured +0.05 %)
    and the Mindlin correction at t/a = 1e-3 (O(1e-5)).
    """
    t = 0.001 * A  # thin: the tabulated value is Kirchhoff's
    model, w = solve(8, t, CLAMPED)
    wc = -model.deflection(w, CENTRE)[0, 2]
    for alpha, tol in ((0.00126, 0.01), (0.00126532, 0.002)):
        ref = alpha * Q0 * A**4 / rigidity(t)
        print(f"clamped: w={wc:.6e} ref {alpha} q a^4/D = {ref:.6e} err={wc / ref - 1:+.3%}")
        assert abs(wc / ref - 1) < tol, f"clamped centre deflection vs {alpha} q a^4/D"


@pytest.mark.parametrize(
    "cell, element, degree",
    [("quadrilateral", "reduced", 2), ("quadrilateral", "mitc", 2), ("triangle", "reduced", 3)],
)
def test_thickness_sweep_no_locking(cell, element, degree):
    """No shear locking: t/a = 1e-1..1e-4 on a fixed 8x8 mesh, w/w_Kirchhoff within 1 % of
    Mindlin's."""
    sm = meshing.rectangle(A, A, 8, 8, cell)
    model = ShellModel(sm, E, NU, 7800.0, 0.1, degree, element=element, supports=SS)
    L = loads.pressure_form(model, Q0)
    print(f"\n{cell} P{degree} {element}: 8 x 8 cells, {model.num_dofs()} dofs")
    print(f"{'t/a':>8} {'FE/Kirchhoff':>13} {'Mindlin/Kirchhoff':>18} {'error':>9}")
    worst = 0.0
    for ta in (1e-1, 1e-2, 1e-3, 1e-4):
        model.mat.t.value = ta * A
        w = model.solve_static(L)
        wc = -model.deflection(w, CENTRE)[0, 2]
        wk = navier(ta * A, A / 2, A / 2, mindlin=False)[0]
        wm = navier(ta * A, A / 2, A / 2)[0]
        err = (wc / wk) / (wm / wk) - 1
        worst = max(worst, abs(err))
        print(f"{ta:8.0e} {wc / wk:13.6f} {wm / wk:18.6f} {err:+9.3%}")
    assert worst < 0.01, f"locking: worst deviation from Mindlin {worst:.2%}"


def test_soft_support_and_free_edges():
    """Soft simple support is softer than hard (boundary layer) and close to it when thin;
    a cantilever plate (x0 clamped, the rest free) has its tip deflection between the plate-strip
    value q L⁴/(8D) and the beam value q L⁴/(8 E t³/12) (anticlastic bending, ν = 0.3)."""
    t = 0.01 * A
    soft = {e: "soft_simply_supported" for e in SS}
    m_h, w_h = solve(8, t, SS)
    m_s, w_s = solve(8, t, soft)
    wh = -m_h.deflection(w_h, CENTRE)[0, 2]
    ws = -m_s.deflection(w_s, CENTRE)[0, 2]
    print(f"hard SS {wh:.6e}, soft SS {ws:.6e} ({ws / wh - 1:+.3%})")
    assert wh <= ws < 1.02 * wh
    cant = {"x0": "clamped", "x1": "free", "y0": "free", "y1": "free"}
    m_c, w_c = solve(8, t, cant)
    tip = -m_c.deflection(w_c, [[A, A / 2, 0.0]])[0, 2]
    lo = Q0 * A**4 / (8 * rigidity(t))
    hi = Q0 * A**4 / (8 * E * t**3 / 12)
    print(f"cantilever tip {tip:.6e}: plate strip {lo:.6e}, beam {hi:.6e}")
    assert lo < tip < hi
