"""A folded plate: two square panels meeting at 90° (an L-section of tank wall), issue 4 item 4.

Pressure Q0 on the inside of the L, all outer edges hard simply supported. The L is symmetric
about the bisector plane of the fold, so the rotation about the fold line vanishes there, and
the membrane stiffness of each panel holds the fold line (up to O((t/a)²)): each panel behaves
as a flat plate clamped along the fold and simply supported on the other three edges. The
reference is that flat panel, meshed alike and solved by the same code. The fold transmits a
bending moment from one panel to the other: M at the fold equals the clamped-edge moment of the
reference (a hinge would give 0 and the simply supported deflection 0.00406 q a⁴/D, T&WK
Table 8).
"""

from fsi.structure import loads, meshing
from fsi.structure.shell import ShellModel

E, NU, A, Q0, T = 210e9, 0.3, 1.0, 1.0e3, 0.01
D = E * T**3 / (12 * (1 - NU**2))


def _solve(sm, supports):
    m = ShellModel(sm, E, NU, 7800.0, T, supports=supports)
    return m, m.solve_static(loads.pressure_form(m, Q0))


def test_folded_l_matches_flat_clamped_panel():
    ss = "simply_supported"
    m, w = _solve(meshing.folded(A, A, 8, 8), {"x0": ss, "z1": ss, "y0": ss, "y1": ss})
    w1 = -m.deflection(w, [[A / 2, A / 2, 0.0]])[0, 2]  # panel 1, pushed along -z
    w2 = m.deflection(w, [[A, A / 2, A / 2]])[0, 0]  # panel 2, pushed along +x
    m_fold = m.evaluate(m.resultants(w, "DG", 2)["bending_moments"], [[A, A / 2, 0.0]])[0, 0]

    flat = {"x0": ss, "x1": "clamped", "y0": ss, "y1": ss}
    mf, wf = _solve(meshing.rectangle(A, A, 8, 8), flat)
    w_ref = -mf.deflection(wf, [[A / 2, A / 2, 0.0]])[0, 2]
    m_ref = mf.evaluate(mf.resultants(wf, "DG", 2)["bending_moments"], [[A, A / 2, 0.0]])[0, 0]
    print(f"folded: w1={w1:.6e} w2={w2:.6e} flat clamped-edge panel: {w_ref:.6e}")
    print(f"  w1 D/(q a^4) = {w1 * D / Q0 / A**4:.5f} (simply supported: 0.00406)")
    print(f"  fold moment {m_fold:.3f} N m/m, flat clamped-edge moment {m_ref:.3f} N m/m")
    assert abs(w1 / w_ref - 1) < 5e-3 and abs(w2 / w_ref - 1) < 5e-3
    assert abs(m_fold / m_ref - 1) < 0.02, "the fold must transmit the clamped-edge moment"
    assert abs(m_fold) > 0.05 * Q0 * A**2
    assert w1 * D / Q0 / A**4 < 0.8 * 0.00406, "a hinged fold would deflect like the SS plate"
