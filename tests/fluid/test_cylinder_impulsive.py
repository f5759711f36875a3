"""`fsi study cylinder_impulsive --quick` (R/dx = 6, the coarsest level of the table in
benchmarks/results/cylinder_impulsive): the rigid cylinder's base shear under a half-period
pulse against the rigid-tank theory of EN 1998-4 Annex A / Veletsos."""

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from fsi import cli
from fsi.studies import cylinder_impulsive as ci


def test_the_wall_pressure_probes_read_the_cos_theta_part_alone(tmp_path):
    """The probes stand on the liquid's outer column, Δr/2 inside the wall, at every height of
    the study; a pressure field a0 + a1 cos θ + b1 sin θ + a2 cos 2θ + a3 cos 3θ (the
    hydrostatic part, the theory's impulsive cos θ and a lattice's own harmonics) is read as
    −a1 to round-off by Fourier orthogonality over the N = 8 angles, where the two probes at
    θ = 0 and π read −(a1 + a3)."""
    record = tmp_path / "pulse.csv"
    np.savetxt(record, [[0.0, 0.0], [1.0, 0.0]], delimiter=",")
    sc = ci.impulsive_scene(ci.R / 6, 0.1, record)
    probes = {p.name: np.asarray(p.position) for p in sc.probes}
    assert len(probes) == ci.PROBES * len(ci.ZETAS)
    r = np.array([math.hypot(x[0], x[1]) for x in probes.values()])
    assert np.allclose(r, r[0]) and r[0] < ci.R
    a0, a1, b1, a2, a3 = 2000.0, -150.0, 40.0, 25.0, 30.0

    def field(x):
        th = math.atan2(x[1], x[0])
        c1, s1, c2, c3 = math.cos(th), math.sin(th), math.cos(2 * th), math.cos(3 * th)
        return a0 + a1 * c1 + b1 * s1 + a2 * c2 + a3 * c3

    fluid = SimpleNamespace(
        tank_load=lambda: (np.array([-7.0, 0.0, 0.0]), None),
        probe_values=lambda: {n: field(x) for n, x in probes.items()},
    )
    row = ci.TankLoads(tuple(ci.ZETAS))(SimpleNamespace(fluid=fluid))
    assert row[0] == 7.0
    assert np.allclose(row[1:], -a1, rtol=1e-12)


@pytest.mark.slow
def test_pulse_base_shear_against_the_rigid_tank_theory(tmp_path):
    """Reference: Q(t) = m_i A_g(t) + Σ_{n<=3} m_cn A_cn(t) (`fsi.fluid.tank_theory`, eqs. (5)–(7):
    m_i/m = 0.548 at H/R = 1, the convective oscillators at their own ω_n, undamped), its peak
    (in the pulse) within 5 % (measured +1.7 % at R/dx = 6, +4.6 % at R/dx = 8). The separated
    impulsive mass and wall pressures are the study's table; they are recorded here, not held
    (+6.2 % at R/dx = 6: benchmarks/results/cylinder_impulsive)."""
    args = ["study", "cylinder_impulsive", "--quick", "--out", str(tmp_path)]
    assert cli.main(args) == 0
    row = json.loads((tmp_path / "cylinder_impulsive.json").read_text())["rows"][0]
    assert (tmp_path / "cylinder_impulsive.png").exists()
    print(f"peak shear {row['error_peak_shear']:+.2%}, m_i {row['error_mi']:+.2%}, "
          f"beta {row['beta_convective']:.3f}")  # fmt: skip
    assert abs(row["error_peak_shear"]) < 0.05, row["error_peak_shear"]
    assert row["mi_over_m_theory"] == pytest.approx(0.548, abs=1e-3)  # EN 1998-4 Table A.2


@pytest.mark.slow
@pytest.mark.parametrize(
    "wall, error, bound",
    [("dbc", "error_peak_shear", 0.05), ("mdbc", "ci_max_error_of_peak", 0.15)],
)
def test_a_meshed_cylinder_takes_the_rigid_tank_loads(tmp_path, wall, error, bound):
    """The same reference for the same cylinder as a closed 128-gon surface mesh read as STL
    (`--tank mesh`: the liquid on the Cartesian lattice, packed against the mantle, the walls
    in shells behind the facets), at R/dx = 6: under DBC the shear's peak within 5 %, as the
    rings' (measured +3.1 %; under mDBC it reads +10.9 %, the rings +11.2 %); under mDBC the
    impulsive wall pressure C_i, the cos θ part of eight probes around the wall
    (`cylinder_impulsive.probe_angles`), within 15 % of its base value at every height
    (measured 8.6 %, the rings 11.1 %; under DBC 22.4 %, the rings 20.8 %; the two probes
    θ = 0 and π alone read 10.5 %). Before the meshed container's walls were layered and its
    liquid packed, the mDBC run read +868 % and 165 %
    (benchmarks/results/cylinder_impulsive_mesh)."""
    args = ["study", "cylinder_impulsive", "--quick", "--tank", "mesh", "--wall", wall,
            "--out", str(tmp_path)]  # fmt: skip
    assert cli.main(args) == 0
    row = json.loads((tmp_path / "cylinder_impulsive.json").read_text())["rows"][0]
    assert row["tank"] == "mesh"
    print(f"peak shear {row['error_peak_shear']:+.2%}, m_i {row['error_mi']:+.2%}, "
          f"C_i {row['ci_max_error_of_peak']:.2%}")  # fmt: skip
    assert abs(row[error]) < bound, row[error]
