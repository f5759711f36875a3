# # Simply supported plate under uniform pressure: the Reissner–Mindlin shell against Navier
#
# **Problem.** A square plate a x a (a = 1 m), thickness t, E = 210 GPa, ν = 0.3, hard simply
# supported on all four edges (w = 0 and no twist of the edge), under a uniform pressure
# q = 1 kPa on its upper face. We solve it with the shell model of `fsi.structure` (the same
# code that models the tank walls) and compare the centre deflection and bending moment with
# the Navier double-sine series.
#
# **Strong form** (Reissner–Mindlin plate, D = E t³/(12(1-ν²)), k_s = 5/6):
#
#     div M - Q = 0,   div Q + q = 0,
#     M = D[(1-ν) κ + ν tr(κ) I],  κ = sym ∇β,   Q = k_s G t (∇w + β).
#
# **Weak form** (the shell form with membrane, bending, shear and drilling terms, 6 DOF a node;
# on a flat plate membrane and bending decouple): find (u, θ) with the supports such that
#
#     ∫ N(ε):ε(δ) + M(κ):κ(δ) dx + ∫_red Q(γ)·γ(δ) dx + ∫ m_d ε_d(δ) dx = -∫ q e3·δu dx
#
# where ∫_red is the reduced (2x2 Gauss) rule on Q2 quadrilaterals that removes shear locking.
#
# **Reference.** Navier's double sine series (Timoshenko & Woinowsky-Krieger, *Theory of
# Plates and Shells*, 2nd ed., §28–30). For hard simple supports each term times the shear
# factor 1 + D k²/(k_s G t) is the exact Mindlin solution (Reddy, *Theory and Analysis of
# Elastic Plates and Shells*, §10.2):
#
#     w(x, y) = Σ_{m,n odd} 16 q / (π² m n D k⁴) (1 + D k²/(k_s G t)) sin(mπx/a) sin(nπy/a),
#     k² = (m² + n²) π²/a²,   M_x = Σ 16 q (m² + ν n²)π²/a² / (π² m n k⁴) sin sin.
#
# **Claim.** At t/a = 0.01 the centre deflection is within 0.5 % and the centre moment within
# 2 % of the series on a 16 x 16 mesh (8 x 8 with `--quick`), and the normalised deflection
# stays within 1 % of the Mindlin value down to t/a = 1e-4 (no locking).

import argparse
import os
import time

from fsi.structure import loads, meshing
from fsi.structure.analytic import navier_ss, rigidity
from fsi.structure.shell import ShellModel

ap = argparse.ArgumentParser(description="Navier plate demo")
ap.add_argument("--quick", action="store_true", help="coarser, faster (CI)")
args = ap.parse_args()
quick = args.quick or os.environ.get("FSI_QUICK") == "1"

E, NU, A, Q = 210e9, 0.3, 1.0, 1.0e3
n = 8 if quick else 16
t0 = time.perf_counter()

# ## The mesh and the model
# A structured gmsh mesh of n x n quadrilaterals with named edges; supports are set by name.

sm = meshing.rectangle(A, A, n, n, "quadrilateral")
supports = {e: "simply_supported" for e in ("x0", "x1", "y0", "y1")}
model = ShellModel(sm, E, NU, 7800.0, 0.01 * A, degree=2, element="reduced", supports=supports)

# ## The load and the solve
# The pressure goes through the one load term -∫ p e3·δu dx (positive p pushes along -e3).

L = loads.pressure_form(model, Q)
print(f"{'t/a':>8} {'w_FE [m]':>13} {'w_series [m]':>13} {'error':>9} {'w/w_Kirchhoff':>14}")
worst = 0.0
for ta in (1e-1, 1e-2, 1e-3, 1e-4):
    model.mat.t.value = ta * A
    w = model.solve_static(L)
    wc = -model.deflection(w, [[A / 2, A / 2, 0.0]])[0, 2]
    ref = navier_ss(E, NU, ta * A, A, A, Q, A / 2, A / 2)[0]
    wk = navier_ss(E, NU, ta * A, A, A, Q, A / 2, A / 2, mindlin=False)[0]
    worst = max(worst, abs(wc / ref - 1))
    print(f"{ta:8.0e} {wc:13.6e} {ref:13.6e} {wc / ref - 1:+9.3%} {wc / wk:14.6f}")
    if ta == 1e-2:
        w_01, ref_01 = wc, ref
        mx = -model.evaluate(model.resultants(w, "DG", 2)["bending_moments"], [[A / 2] * 2 + [0]])
        mx = mx[0, 0]
        m_ref = navier_ss(E, NU, ta * A, A, A, Q, A / 2, A / 2)[1]

# ## The claim

D = rigidity(E, NU, 0.01 * A)
print(f"t/a = 0.01: w_c = {w_01:.6e} m = {w_01 * D / Q / A**4:.6f} q a^4/D (T&WK: 0.00406)")
print(f"M_x(centre) = {mx:.4f} N m/m, series {m_ref:.4f} ({mx / m_ref - 1:+.3%})")
print(f"dofs {model.num_dofs()}, wall time {time.perf_counter() - t0:.1f} s")
assert abs(w_01 / ref_01 - 1) < 5e-3, "centre deflection not within 0.5 % of Navier"
assert abs(mx / m_ref - 1) < 0.02, "centre moment not within 2 % of Navier"
assert worst < 0.01, f"locking: {worst:.2%} off the Mindlin series"
print("claim holds: deflection within 0.5 %, moment within 2 %, no locking to t/a = 1e-4")
