"""Dam break on a dry bed against Martin & Moyce (1952) (issue 3, item 4).

Reference: Martin & Moyce (1952), Phil. Trans. R. Soc. A 244:312–324, column a = 2.25 in
(data in fsi/studies/dam_break.py); tolerance 10 % on Z = z/a for 1 <= T <= 3, T = t sqrt(2g/a).
Resolution a/dx = 20 and Monaghan α = 0.1 (the value of DualSPHysics' CaseDambreak); the front
speeds up with resolution (a/dx = 30: +12 % at T = 1.22, see the report), as SPH fronts without
bed friction and gate do.
"""

from fsi.studies.dam_break import KOSHIZUKA_OKA, MARTIN_MOYCE_225, compare, simulate


def test_front_position_against_martin_moyce():
    T, Z, s = simulate(a=0.1, ratio=20, t_end=3.2, alpha=0.1)
    rows = compare(T, Z, MARTIN_MOYCE_225, (1.0, 3.0))
    print("\n   T     Z_MM    Z_SPH   error")
    for tr, zr, z, e in rows:
        print(f"{tr:6.3f} {zr:7.3f} {z:7.3f} {e:+7.2%}")
    for tr, zr, z, e in compare(T, Z, KOSHIZUKA_OKA, (1.0, 3.0)):
        print(f"Koshizuka & Oka T = {tr:.3f}: Z = {zr:.3f}, SPH {z:.3f} ({e:+.2%})")
    assert len(rows) == 3
    for tr, zr, z, e in rows:
        assert abs(e) < 0.10, f"Z(T = {tr}) = {z:.3f}, Martin & Moyce {zr:.3f}: {e:+.1%} (> 10 %)"
    assert Z[0] == 1.0 and (abs(Z[-1] - Z[0]) > 1.0), "the front did not move"
