# # The deformable tank wall under 4 m of water, and its first modes in air
#
# **Problem.** The wall of the paper's deformable tank that faces the excitation: 5.5 m wide,
# 8.0 m high, t = 0.11034 m, E = 5 GPa, ν = 0.3, ρ = 7860 kg/m³, clamped at the bottom and
# along both vertical edges, free at the top. The liquid at rest (water, 4.0 m deep) loads it
# with the hydrostatic pressure p(z) = ρ_w g max(4.0 - z, 0), pushing it outward.
#
# **Model.** The Reissner–Mindlin shell of `fsi.structure` (6 DOF a node, Q2 quadrilaterals
# with selective reduced shear integration), 160 elements (10 x 16) as in the paper; the load
# enters through the same pressure term the coupling uses (-∫ p e3·δu dA).
#
# **Claim.** The 160-element mesh is converged: its maximum deflection and first frequency are
# within 0.5 % of those of a mesh with 4x as many elements, and a different element (P3
# triangles) gives the same deflection within 0.5 %, so the figures below are the model's, not
# the mesh's.

import argparse
import os

from fsi.studies.wall import analyse

ap = argparse.ArgumentParser(description="tank wall demo")
ap.add_argument("--quick", action="store_true")
quick = ap.parse_args().quick or os.environ.get("FSI_QUICK") == "1"

# ## The paper's mesh and a finer one
coarse = analyse((10, 16))
fine = analyse((20, 32), modes=1)
tri = analyse((10, 16), modes=1, cell="triangle")
rows = [("160 Q2", coarse), ("640 Q2", fine), ("320 P3 tri", tri)]
if not quick:
    rows.append(("2560 Q2", analyse((40, 64), modes=1)))

for name, r in rows:
    print(
        f"{name:>11}: max outward deflection {1e3 * r['max_deflection']:.3f} mm at "
        f"z = {r['max_at'][2]:.2f} m, top {1e3 * r['top_centre_displacement']:+.3f} mm, "
        f"f1 = {r['frequencies_hz'][0]:.4f} Hz ({r['dofs']} dofs)"
    )

# ## The claim
d_mesh = coarse["max_deflection"] / fine["max_deflection"] - 1
d_freq = coarse["frequencies_hz"][0] / fine["frequencies_hz"][0] - 1
d_elem = tri["max_deflection"] / fine["max_deflection"] - 1
print(f"160 vs 640 elements: deflection {d_mesh:+.3%}, f1 {d_freq:+.3%}; P3 vs Q2 {d_elem:+.3%}")
assert abs(d_mesh) < 5e-3 and abs(d_freq) < 5e-3, "160 elements are not converged"
assert abs(d_elem) < 5e-3, "the two element families disagree"
print("claim holds: the 160-element wall is converged to 0.5 %")
