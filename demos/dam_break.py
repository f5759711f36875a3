# # Dam break on a dry bed: the surge front against Martin & Moyce (1952)
#
# **Problem.** A water column a = 0.1 m wide and 2a high stands against the left wall of a tank
# 5a long and is released at t = 0 (2D). The front runs along the dry bed.
#
# **Model.** Weakly-compressible SPH (`fsi.fluid`), cubic spline kernel h = 1.5 dx, momentum (4)
# with Monaghan artificial viscosity α = 0.1, continuity (5), Tait (6) with c0 = 10 √(g 2a),
# MLS re-initialisation, dynamic boundary particles.
#
# **Reference.** Martin & Moyce (1952), Phil. Trans. R. Soc. A 244:312–324, column a = 2.25 in:
# non-dimensional front Z = z/a against T = t √(2g/a); Koshizuka & Oka (1996) alongside.
#
# **Claim checked at the end.** Z(T) is within 10 % of Martin & Moyce for 1 <= T <= 3 (the
# suite runs this demo as its dam-break validation; there is no second copy in tests/).

# +
import argparse
import os

from fsi.studies.dam_break import KOSHIZUKA_OKA, MARTIN_MOYCE_225, compare, simulate

ap = argparse.ArgumentParser(description=__doc__)
ap.add_argument("--quick", action="store_true", default=os.environ.get("FSI_QUICK") == "1")
args, _ = ap.parse_known_args()
# -

# Run to T = 3.2 at a/dx = 20 (the quick and the full demo alike: it takes seconds).

T, Z, solver = simulate(a=0.1, ratio=20, t_end=3.2, alpha=0.1)
print(f"{solver.n_fluid} fluid particles, {solver.n_steps} steps")

# Compare point by point.

rows = compare(T, Z, MARTIN_MOYCE_225, (1.0, 3.0))
print("   T     Z (M&M)  Z (SPH)  error")
for tr, zr, z, e in rows:
    print(f"{tr:6.3f} {zr:8.3f} {z:8.3f} {e:+7.2%}")
for tr, zr, z, e in compare(T, Z, KOSHIZUKA_OKA, (0.0, 3.2)):
    print(f"Koshizuka & Oka T = {tr:.3f}: {zr:.3f}, SPH {z:.3f} ({e:+.2%})")
worst = max(abs(r[3]) for r in rows)
assert len(rows) == 3 and Z[0] == 1.0 and Z[-1] - Z[0] > 1.0, "the front did not run out"
assert worst < 0.10, f"front off Martin & Moyce by {worst:.1%} (limit 10 %)"
print(f"claim holds: worst error {worst:.1%} for 1 <= T <= 3")
