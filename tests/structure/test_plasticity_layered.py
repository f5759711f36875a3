"""Through-thickness integration (fsi.structure.layered): elastic resultants, the section
tangent, the uniaxial moment–curvature curve of an elastic–perfectly-plastic section, residual
curvature and exact save/restore."""

import numpy as np
import pytest

from fsi.structure.layered import LayeredSection, lobatto, simpson
from fsi.structure.plasticity import HillPlasticity

E, SY, T = 200e9, 250e6, 0.01
KY = 2 * SY / (E * T)  # curvature at first yield of the uniaxial section
MY = SY * T**2 / 6  # first-yield moment per unit width


@pytest.mark.parametrize("rule", [lobatto, simpson])
def test_thickness_rules(rule):
    """Weights sum to 1, both surfaces sampled, ∫ζ² = 1/12 exact (n ≥ 3)."""
    z, w = rule(7)
    assert w.sum() == pytest.approx(1.0, rel=1e-14)
    assert z[0] == -0.5 and z[-1] == 0.5
    assert (w * z**2).sum() == pytest.approx(1 / 12, rel=1e-13)


def test_elastic_section_is_exact():
    """Elastic: N = t C e, M = t³/12 C k, tangent blockdiag(t C, t³/12 C) (any n_z ≥ 3)."""
    m = HillPlasticity(E, 0.3, SY, 1e9)
    rng = np.random.default_rng(3)
    e = rng.normal(size=(20, 3)) * 0.1 * SY / E
    k = rng.normal(size=(20, 3)) * 0.1 * KY
    S = LayeredSection(m, T, 20, n_z=5)
    N, M, Dg = S.update(e, k)
    np.testing.assert_allclose(N, T * e @ m.C.T, rtol=1e-12)
    np.testing.assert_allclose(M, T**3 / 12 * k @ m.C.T, rtol=1e-12)
    ref = np.zeros((6, 6))
    ref[:3, :3], ref[3:, 3:] = T * m.C, T**3 / 12 * m.C
    np.testing.assert_allclose(Dg, np.broadcast_to(ref, Dg.shape), rtol=1e-12, atol=1e-9)
    assert S.yielded == 0


@pytest.mark.parametrize("mode", ["plane_stress", "uniaxial"])
def test_section_tangent_against_finite_differences(mode):
    """The section tangent (A, B, D_b) against central differences of (N, M) in (e, k),
    anisotropic hardening material from a plastic history: relative error ≤ 1e-6."""
    m = HillPlasticity(E, 0.3, SY, 2e9, (1.3, 0.8, 0.9, 1.2))
    rng = np.random.default_rng(4)
    nq = 30
    S = LayeredSection(m, T, nq, n_z=7, mode=mode)
    S.update(rng.normal(size=(nq, 3)) * 2 * SY / E, rng.normal(size=(nq, 3)) * 2 * KY)
    S.commit()
    x = np.concatenate(
        [rng.normal(size=(nq, 3)) * 2 * SY / E, rng.normal(size=(nq, 3)) * 3 * KY], 1
    )
    S.update(x[:, :3], x[:, 3:])
    D = S.Dg.copy()
    assert S.yielded > nq, "the sample should be plastic"
    scale = np.array([SY / E] * 3 + [KY] * 3) * 1e-6
    fd = np.empty_like(D)
    for j in range(6):
        xp, xm = x.copy(), x.copy()
        xp[:, j] += scale[j]
        xm[:, j] -= scale[j]
        rp = np.concatenate(S.update(xp[:, :3], xp[:, 3:])[:2], 1)
        rm = np.concatenate(S.update(xm[:, :3], xm[:, 3:])[:2], 1)
        fd[:, :, j] = (rp - rm) / (2 * scale[j])
    cols = [0, 3] if mode == "uniaxial" else list(range(6))
    for i in cols:
        for j in cols:
            norm = np.sqrt(np.abs(D[:, i, i] * D[:, j, j]))
            err = np.abs(fd[:, i, j] - D[:, i, j]) / norm
            assert err.max() < 1e-6, f"tangent entry ({i}, {j}) off by {err.max():.2e}"


def uniaxial_bending(kappas, n_z=15, rule="lobatto"):
    """M(κ) of the uniaxial-stress section (σ22 = σ12 = 0) of an elastic–perfectly-plastic
    material, N = 0 (membrane strain solved by Newton), κ followed step by step."""
    S = LayeredSection(HillPlasticity(E, 0.3, SY, 0.0), T, 1, n_z=n_z, rule=rule, mode="uniaxial")
    e, out = np.zeros((1, 3)), []
    for kap in kappas:
        k = np.array([[kap, 0.0, 0.0]])
        for _ in range(30):
            N, M, D = S.update(e, k)
            if abs(N[0, 0]) <= 1e-10 * SY * T:
                break
            e[0, 0] -= N[0, 0] / D[0, 0, 0]
        S.commit()
        out.append(M[0, 0])
    return np.array(out), S


def test_uniaxial_moment_curvature_within_one_percent():
    """M/M_y = 3/2 − ½ (κ_y/κ)² for κ ≥ κ_y (elastic–perfectly-plastic rectangular section,
    e.g. Lubliner, *Plasticity Theory*, §4.5), within 1 % with the default 15 Lobatto points at
    κ/κ_y from 1 to 20; 5 points miss it by several per cent (the interface ±ζ_y is not
    resolved)."""
    ratios = np.linspace(0.1, 20, 200)
    exact = np.where(ratios < 1, ratios, 1.5 - 0.5 / np.maximum(ratios, 1) ** 2)
    M, _ = uniaxial_bending(ratios * KY)
    err = np.abs(M / MY / exact - 1)
    assert err.max() < 0.01, f"M–κ error {err.max():.3%} at κ/κ_y = {ratios[err.argmax()]:.2f}"
    M5, _ = uniaxial_bending(ratios * KY, n_z=5)
    assert np.abs(M5 / MY / exact - 1).max() > 0.05


def test_residual_curvature_after_unloading():
    """Load to κ₁ = 4 κ_y, unload to M = 0: elastic unloading with EI gives the residual
    curvature κ_r = κ₁ − M(κ₁)/(E I) = κ_y [κ₁/κ_y − 3/2 + ½ (κ_y/κ₁)²] (M_y = E I κ_y),
    here 2.53125 κ_y; the Newton on κ at M = 0 returns it within 1 % of κ_y's scale."""
    k1 = 4.0
    M, S = uniaxial_bending(np.linspace(0, k1, 41)[1:] * KY)
    k = np.array([[k1 * KY, 0.0, 0.0]])
    e = np.zeros((1, 3))
    for _ in range(30):  # find κ with M = 0 (unloading is elastic, one Newton step suffices)
        N, Mq, D = S.update(e, k)
        r = np.array([N[0, 0], Mq[0, 0]])
        if np.abs(r).max() <= 1e-12 * MY:
            break
        dx = np.linalg.solve(D[0][np.ix_([0, 3], [0, 3])], r)
        e[0, 0] -= dx[0]
        k[0, 0] -= dx[1]
    assert S.yielded == 0, "unloading from a bending state must be elastic"
    exact = k1 - 1.5 + 0.5 / k1**2
    assert k[0, 0] / KY == pytest.approx(exact, rel=0.01), "residual curvature"


def test_history_save_restore_exact():
    """state()/restore() bring back the committed history bit for bit."""
    m = HillPlasticity(E, 0.3, SY, 1e9)
    rng = np.random.default_rng(5)
    S = LayeredSection(m, T, 10)
    S.update(rng.normal(size=(10, 3)) * 3 * SY / E, rng.normal(size=(10, 3)) * 3 * KY)
    S.commit()
    saved = S.state()
    x = rng.normal(size=(10, 6))
    N1 = S.update(x[:, :3] * SY / E, x[:, 3:] * KY)[0].copy()
    S.update(5 * x[:, :3] * SY / E, 5 * x[:, 3:] * KY)
    S.commit()
    S.restore(saved)
    N2 = S.update(x[:, :3] * SY / E, x[:, 3:] * KY)[0]
    np.testing.assert_array_equal(N1, N2)
    for key, v in S.state().items():
        np.testing.assert_array_equal(v, saved[key], err_msg=key)


def test_plastic_section_study_quick(tmp_path):
    """`fsi study plastic_section --quick` writes its table; 15 Lobatto points stay within 1 %
    of the exact M–κ curve and the error falls with n_z."""
    import json

    from fsi.studies import plastic_section

    assert plastic_section.main(["--out", str(tmp_path), "--quick"]) == 0
    rows = json.loads((tmp_path / "plastic_section.json").read_text())["rows"]
    assert (tmp_path / "plastic_section.png").stat().st_size > 0
    lob = {
        r["n_z"]: r["max_abs_error"]
        for r in rows
        if r["rule"] == "lobatto" and r["mode"] == "uniaxial"
    }
    assert lob[15] < 0.01 and lob[5] > 0.05
    assert lob[21] < lob[15] < lob[9] < lob[5]
