"""A folded plate: two square panels meeting at 90° (an L-section of tank wall).

Pressure Q0 on the inside of the L, all outer edges hard simply supported. The L is symmetric
about the bisector plane of the fold; the rotation about the fold line is an axial vector along
a line of that plane, so the reflection reverses it and it vanishes. The membrane stiffness of
each panel holds the fold line in place (up to O((t/a)²)). Each panel therefore behaves as a
flat plate clamped along the fold and simply supported on the other three edges.

Two references:
- the same flat panel, meshed alike and solved by the same code. The discretisation errors
  are then the same, so this comparison isolates the joint;
- the Lévy series of that panel (Kirchhoff; :func:`fsi.structure.analytic.levy_ss_clamped`,
  checked here first against Timoshenko & Woinowsky-Krieger, *Theory of Plates and Shells*,
  2nd ed., ch. 6, the plate with three edges simply supported and one built in, tabulated for
  b/a = 1 as w_max = 0.00279 q a⁴/D and clamped-edge moment -0.084 q a²).

The fold transmits a bending moment from one panel to the other. A hinge would carry none, and
the panel would then deflect like the simply supported plate, 0.00406 q a⁴/D (T&WK Table 8).
"""

from fsi.structure import loads, meshing
from fsi.structure.analytic import levy_ss_clamped, rigidity
from fsi.structure.shell import ShellModel

E, NU, A, Q0, T = 210e9, 0.3, 1.0, 1.0e3, 0.01
D = rigidity(E, NU, T)


def levy_clamped_edge(x, y):
    """Kirchhoff w and M_x at (x, y) of the square panel (side A) under Q0, simply supported at
    x = 0, y = 0 and y = A and clamped at x = A (:func:`fsi.structure.analytic.levy_ss_clamped`)."""
    return levy_ss_clamped(E, NU, T, A, A, Q0, x, y)


def _solve(sm, supports):
    m = ShellModel(sm, E, NU, 7800.0, T, supports=supports)
    return m, m.solve_static(loads.pressure_form(m, Q0))


def test_levy_series_matches_timoshenko_table():
    """The series reproduces T&WK's three-digit values (w 0.00279 q a⁴/D, M -0.084 q a²)."""
    w, _ = levy_clamped_edge(A / 2, A / 2)
    _, m_edge = levy_clamped_edge(A, A / 2)
    assert round(w * D / (Q0 * A**4), 5) == 0.00279
    assert round(m_edge / (Q0 * A**2), 3) == -0.084


def test_folded_l_matches_flat_clamped_panel():
    ss = "simply_supported"
    m, w = _solve(meshing.folded(A, A, 8, 8), {"x0": ss, "z1": ss, "y0": ss, "y1": ss})
    w1 = -m.deflection(w, [[A / 2, A / 2, 0.0]])[0, 2]  # panel 1, pushed along -z
    w2 = m.deflection(w, [[A, A / 2, A / 2]])[0, 0]  # panel 2, pushed along +x
    m_fold = m.evaluate(m.resultants(w, "DG", 2)["bending_moments"], [[A, A / 2, 0.0]])[0, 0]

    flat = {"x0": ss, "x1": "clamped", "y0": ss, "y1": ss}
    mf, wf = _solve(meshing.rectangle(A, A, 8, 8), flat)
    w_flat = -mf.deflection(wf, [[A / 2, A / 2, 0.0]])[0, 2]
    m_flat = mf.evaluate(mf.resultants(wf, "DG", 2)["bending_moments"], [[A, A / 2, 0.0]])[0, 0]
    w_levy = levy_clamped_edge(A / 2, A / 2)[0]
    # the FE frame gives the clamped-edge moment the opposite sign of T&WK's (w along -e3)
    m_levy = -levy_clamped_edge(A, A / 2)[1]
    print(f"folded: w1={w1:.6e} w2={w2:.6e}; flat panel {w_flat:.6e}; Lévy {w_levy:.6e}")
    print(f"  w1 D/(q a^4) = {w1 * D / Q0 / A**4:.5f} (hinged fold, i.e. SS: 0.00406)")
    print(f"  fold moment {m_fold:.3f}, flat clamped edge {m_flat:.3f}, Lévy {m_levy:.3f} N m/m")
    # the joint against the same panel, same mesh: equal up to O((t/a)²) (measured 0.06 %)
    assert abs(w1 / w_flat - 1) < 5e-3 and abs(w2 / w_flat - 1) < 5e-3
    assert abs(m_fold / m_flat - 1) < 0.02, "the fold must transmit the clamped-edge moment"
    # against the Lévy series: the Kirchhoff value, to which Mindlin adds about 0.1 % at
    # t/a = 0.01 (measured +0.12 % at 8x8 and +0.10 % at 16x16)
    assert abs(w1 / w_levy - 1) < 5e-3, f"panel deflection {w1} vs Lévy series {w_levy}"
    # The moment on an edge from Q2 curvatures converges like h². Measured against the series:
    # -2.9 % at 8x8 and -0.8 % at 16x16, so 8x8 is checked to 4 %.
    assert abs(m_fold / m_levy - 1) < 0.04, f"fold moment {m_fold} vs Lévy series {m_levy}"
    assert w1 * D / Q0 / A**4 < 0.8 * 0.00406, "a hinged fold would deflect like the SS plate"
