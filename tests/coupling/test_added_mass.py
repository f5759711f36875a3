"""Potential-flow added mass of flexible tank walls (fsi.coupling.added_mass), coarse meshes.

References: Westergaard (1933), Trans. ASCE 98:418–433 (rigid dam face, incompressible:
m_a = 0.543 ρ B H² for a semi-infinite reservoir); the finite-tank series eq. (8) and the
box separation-of-variables solution eq. (7) of the module, which share no code with the
DOLFINx fluid (:class:`FluidBox`) they check.
"""

import numpy as np
import pytest

from fsi.coupling import added_mass as am

# the paper's deformable tank (scenes/deformable_tank.toml)
L, B, H, RHO = 5.0, 5.5, 4.0, 1000.0
WALL = dict(thickness=0.11034, E=5.0e9, nu=0.3, rho=7860.0)
SUPPORTS = {"bottom": "clamped", "left": "clamped", "right": "clamped", "top": "free"}


class RigidTranslation:
    """Wall data of the rigid wall x = 0 moving by +1 along x: s = u·n = −1 (n = −x)."""

    side, k = "x-", 1

    def normal_shapes(self, yz):
        return -np.ones((len(yz), 1))


@pytest.fixture(scope="module")
def walls():
    return [
        am.dry_wall_modes(s, L, B, 8.0, supports=SUPPORTS, k=3, counts=(10, 16), **WALL)
        for s in ("x-", "x+")
    ]


@pytest.fixture(scope="module")
def fem_box():
    return am.FluidBox(L, B, H, (5, 6, 4))


def test_westergaard_semi_infinite_limit():
    # Westergaard (1933): 0.543 ρ H² per unit width; exactly 14ζ(3)/π³ = 0.54275
    m = am.rigid_wall_added_mass(np.inf, B, H, RHO, terms=20000)
    assert m / (RHO * B * H**2) == pytest.approx(0.543, abs=5e-4)
    # a far wall 50 m away is the semi-infinite reservoir to 1e-6; at L = 5 m the far wall
    # adds coth(λ₁L) − 1 = 1.6 % to the first term
    assert am.rigid_wall_added_mass(50.0, B, H, RHO) == pytest.approx(m, rel=1e-6)
    assert am.rigid_wall_added_mass(L, B, H, RHO) > 1.01 * m


@pytest.mark.parametrize("kappa", [0.0, 0.25])
def test_fem_rigid_wall_matches_series(fem_box, kappa):
    # eq. (8) (κ = 0.25 1/m: c = 62.6 m/s at 2.5 Hz, the SPH fluid); 5 x 6 x 4 Q2 cells:
    # measured −0.14 % at κ = 0, converging at about h⁻² (−0.036 % on 10 x 11 x 8)
    ref = am.rigid_wall_added_mass(L, B, H, RHO, kappa=kappa)
    Ma = fem_box.added_mass(fem_box.load_vectors([RigidTranslation()]), RHO, kappa)
    assert Ma[0, 0] == pytest.approx(ref, rel=5e-3)


def test_fem_and_series_agree_on_wall_modes(walls, fem_box):
    # the two fluids on the same dry modes: the series (converged to 1e-4 in its terms) is
    # the reference; the coarse FEM box within 1 % of the largest entry (0.50 % measured), 0.2 % in
    # frequency (0.13 % measured)
    series = am.SeriesFluid(walls, L, B, H, RHO, 30, 30)
    Ms = series.added_mass()
    Mf = fem_box.added_mass(fem_box.load_vectors(walls), RHO)
    assert np.allclose(Mf, Mf.T) and np.all(np.linalg.eigvalsh(Ms) > 0)
    assert np.abs(Mf - Ms).max() < 0.01 * np.abs(Ms).max()
    w2 = np.concatenate([(2 * np.pi * w.freqs) ** 2 for w in walls])
    fs, _ = am.solve_wet(w2, Ms)
    ff, _ = am.solve_wet(w2, Mf)
    assert np.allclose(ff[:4], fs[:4], rtol=2e-3)


def test_wet_pair_below_dry(walls):
    # eq. (7) for two mirror walls: opposite u_x (both bulge out, "breathing") loads the
    # fluid with coth(kL/2)/k, equal u_x (the same direction) with tanh(kL/2)/k < coth/k,
    # so the breathing mode is the lower; both below the dry 3.207 Hz (fsi study wall)
    assert walls[0].freqs[0] == pytest.approx(3.207, rel=1e-3)
    series = am.SeriesFluid(walls, L, B, H, RHO, 30, 30)
    w2 = np.concatenate([(2 * np.pi * w.freqs) ** 2 for w in walls])
    f, q = am.solve_wet(w2, series.added_mass())
    top = np.array([[B / 2, 8.0]])
    u = [am.wall_displacement(walls, q[:, p], top) for p in (0, 1)]
    assert u[0][0][0] == pytest.approx(-u[0][1][0], rel=1e-6)  # breathing
    assert u[1][0][0] == pytest.approx(u[1][1][0], rel=1e-6)  # same direction
    assert f[0] < f[1] < walls[0].freqs[0]
    # one wall against a rigid far wall: coth(kL)/k lies between the two
    f1, _ = am.solve_wet(w2[:3], am.SeriesFluid(walls[:1], L, B, H, RHO, 30, 30).added_mass())
    assert f[0] < f1[0] < f[1]


def test_compressible_fixed_point(walls, fem_box):
    # κ = ω/c: the iteration converges to a fixed point of eq. (5), which lies below the
    # incompressible frequency (the added mass grows with κ, eq. 7), and the FEM Helmholtz
    # fluid gives the same fixed point as the series within the coarse-mesh 0.2 %
    c0 = 62.64
    series = am.SeriesFluid(walls, L, B, H, RHO, 30, 30)
    w2 = np.concatenate([(2 * np.pi * w.freqs) ** 2 for w in walls])
    Ma0 = series.added_mass()
    inc = am.wet_modes(w2, Ma0, 2)
    wet = am.wet_modes(w2, Ma0, 2, lambda w: series.added_mass(w / c0))
    for p in range(2):
        f, _ = am.solve_wet(w2, series.added_mass(2 * np.pi * wet.freqs[p] / c0))
        assert f[p] == pytest.approx(wet.freqs[p], rel=1e-8)
        assert wet.freqs[p] < inc.freqs[p]
    loads = fem_box.load_vectors(walls)
    fem = am.wet_modes(
        w2,
        fem_box.added_mass(loads, RHO),
        1,
        lambda w: fem_box.added_mass(loads, RHO, w / c0),
    )
    assert fem.freqs[0] == pytest.approx(wet.freqs[0], rel=2e-3)
    assert max(wet.iterations) < 10


def test_robin_wavenumbers_limits():
    # λ tan(λH) = −ω²/g: ν → ∞ gives (2n − 1)π/(2H) (φ = 0), the roots satisfy the equation
    lam_inf = am.vertical_wavenumbers(H, 5)
    assert np.allclose(am.robin_wavenumbers(H, 1e9, 5), lam_inf, rtol=1e-6)
    lam = am.robin_wavenumbers(H, 16.0, 5)
    assert np.allclose(lam * np.tan(lam * H), -16.0, rtol=1e-8)
    assert np.all(lam > lam_inf)  # gravity stiffens the surface: larger λ, less added mass


def test_bad_side_and_resonance():
    with pytest.raises(ValueError, match="side must be one of"):
        am.dry_wall_modes("y+", L, B, 8.0, supports=SUPPORTS, k=1, **WALL)
    with pytest.raises(ValueError, match="first acoustic mode"):
        am.rigid_wall_added_mass(L, B, H, RHO, kappa=np.pi / (2 * H))


def test_wet_wall_study_quick(tmp_path):
    # the study end to end on coarse settings: its table agrees with the checks above
    import json

    from fsi.studies import wet_wall

    assert wet_wall.main(["--out", str(tmp_path), "--quick"]) == 0
    data = json.loads((tmp_path / "wet_wall.json").read_text())
    assert (tmp_path / "wet_wall.png").stat().st_size > 0
    assert (tmp_path / "wet_wall.csv").read_text().startswith("mode,kind")
    m1, m2 = data["modes"][:2]
    assert (m1["kind"], m2["kind"]) == ("breathing", "same direction")
    assert m1["wet_hz_incompressible"] < m2["wet_hz_incompressible"] < m1["dry_f1_hz"]
    # the 5 x 6 x 4 box against the series: +0.11 % measured (incompressible and c0)
    assert m1["wet_hz_fem"] == pytest.approx(m1["wet_hz_incompressible"], rel=2e-3)
    assert m1["wet_hz_c0"] < m1["wet_hz_incompressible"]
    assert data["compressible"]["fem_wet_hz"][0] == pytest.approx(m1["wet_hz_c0"], rel=2e-3)
    # a shift of 1 % needs a sound speed above the scene's (where it is larger)
    assert data["c0_for_1pct"]["mode_1"] > data["c0"]
