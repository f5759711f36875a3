"""Return mapping of the plane-stress Hill material (fsi.structure.plasticity).

References are closed forms of the model itself (eqs. 19, 21, 22 of the paper; derivations in
the comments): for linear isotropic hardening and a proportional (radial) stress path the normal
P σ / φ is constant, so backward Euler is exact in one step or many.
"""

import numpy as np
import pytest

from fsi.structure.plasticity import HillPlasticity

E, NU, SY = 200e9, 0.3, 250e6
ANISO = (1.3, 0.8, 0.9, 1.2)  # α1, α2, α12, α3 (a convex set: α12² < 4 α1 α2)


def drive(m, state, target, free, fixed_eps, eps0=None, tol=1e-10, max_it=30):
    """Strain at which the stress components ``free`` equal ``target`` (the other strain
    components fixed to ``fixed_eps``), by Newton with the consistent tangent from the
    committed ``state``. Returns (ε, σ, εp, ε̄p, iterations)."""
    eps = np.array(fixed_eps if eps0 is None else eps0, float).copy()
    for it in range(max_it):
        sig, ep, eb, D = m.update(eps[None], *state)
        r = sig[0, free] - target
        if np.abs(r).max() <= tol * SY:
            return eps, sig[0], ep[0], eb[0], it
        eps[free] -= np.linalg.solve(D[0][np.ix_(free, free)], r)
    raise AssertionError(f"the stress-driven point did not converge: residual {r}")


def uniaxial_curve(m, eps11_values, lateral=True):
    """σ11 along a uniaxial-stress path (σ22 = σ12 = 0), strain driven in 11, step by step."""
    state = (np.zeros((1, 3)), np.zeros(1))
    out = []
    eps = np.zeros(3)
    for e in eps11_values:
        fixed = eps.copy()
        fixed[0] = e
        eps, sig, ep, eb, _ = drive(m, state, np.zeros(2), [1, 2], fixed)
        state = (ep[None], np.array([eb]))
        out.append((eps.copy(), sig, ep, eb))
    return out


@pytest.mark.parametrize("alpha", [(1.0, 1.0, 1.0, 1.0), ANISO])
@pytest.mark.parametrize("steps", [1, 7])
def test_uniaxial_linear_hardening_exact(alpha, steps):
    """Uniaxial stress along 1 (σ = σ11): φ = √α1 σ and ε̄p = εp11/√α1 (flow 21), so the
    curve is bilinear with yield σ_y/√α1 and plastic modulus A/α1:
    σ = σ1 + E H1/(E + H1) (ε − σ1/E); lateral εp22 = −α12/(2 α1) εp11 (∂φ/∂σ22 / ∂φ/∂σ11)."""
    A = 5e9
    m = HillPlasticity(E, NU, SY, A, alpha)
    a1, a12 = alpha[0], alpha[2]
    s1, H1 = SY / np.sqrt(a1), A / a1
    e_end = 8 * s1 / E
    eps_path = np.linspace(0, e_end, steps + 1)[1:]
    eps, sig, ep, eb = uniaxial_curve(m, eps_path)[-1]
    s_exact = s1 + E * H1 / (E + H1) * (e_end - s1 / E)
    ep11 = e_end - s_exact / E
    assert sig[0] == pytest.approx(s_exact, rel=1e-10), "σ11 off the bilinear curve"
    assert ep[0] == pytest.approx(ep11, rel=1e-9), "plastic strain 11"
    assert ep[1] == pytest.approx(-a12 / (2 * a1) * ep11, rel=1e-9), "lateral plastic strain"
    assert eb == pytest.approx(ep11 / np.sqrt(a1), rel=1e-9), "equivalent plastic strain"
    assert eps[1] == pytest.approx(-NU * s_exact / E + ep[1], rel=1e-9), "lateral total strain"


@pytest.mark.parametrize("ratio", [1.0, 0.5, -0.7])
@pytest.mark.parametrize("steps", [1, 10])
def test_biaxial_stress_path_exact(ratio, steps):
    """Stress-driven proportional path σ = s (1, r, 0) on the anisotropic material with linear
    hardening: φ = s k, k = √(α1 + α2 r² − α12 r); yield when s k = σ_y + A ε̄p, and the
    plastic strain is εp = ε̄p P (1, r, 0)/k (constant normal). Final strain exact:
    ε = C⁻¹σ + εp, ε̄p = (s k − σ_y)/A, whatever the number of steps."""
    A = 3e9
    m = HillPlasticity(E, NU, SY, A, ANISO)
    d = np.array([1.0, ratio, 0.0])
    k = np.sqrt(d @ m.P @ d)
    s_end = 1.6 * SY / k
    state = (np.zeros((1, 3)), np.zeros(1))
    eps = np.zeros(3)
    for s in np.linspace(0, s_end, steps + 1)[1:]:
        eps, sig, ep, eb, _ = drive(m, state, s * d, [0, 1, 2], eps, eps0=eps)
        state = (ep[None], np.array([eb]))
    eb_exact = (s_end * k - SY) / A
    ep_exact = eb_exact * (m.P @ d) / k
    eps_exact = np.linalg.solve(m.C, s_end * d) + ep_exact
    assert eb == pytest.approx(eb_exact, rel=1e-9), "equivalent plastic strain"
    np.testing.assert_allclose(ep, ep_exact, rtol=1e-9, atol=1e-14, err_msg="plastic strain")
    np.testing.assert_allclose(eps, eps_exact, rtol=1e-9, atol=1e-14, err_msg="total strain")


def test_equal_biaxial_strain_von_mises():
    """Von Mises, ε11 = ε22 = e (strain driven, one step): σ11 = σ22 = s by symmetry, φ = s,
    εp11 = εp22 = ε̄p/2 (∂φ/∂σ11 = (σ11 − σ22/2)/φ = ½); so s = σ_y + A ε̄p and
    e = (1 − ν) s/E + ε̄p/2 give s = (e + σ_y/(2A)) / ((1 − ν)/E + 1/(2A))."""
    A = 4e9
    m = HillPlasticity(E, NU, SY, A)
    e = 5 * SY / E
    s = (e + SY / (2 * A)) / ((1 - NU) / E + 1 / (2 * A))
    sig, ep, eb, _ = m.update(np.array([[e, e, 0.0]]), np.zeros((1, 3)), np.zeros(1))
    np.testing.assert_allclose(sig[0], [s, s, 0.0], rtol=1e-11, atol=1e-6)
    assert eb[0] == pytest.approx((s - SY) / A, rel=1e-9)


@pytest.mark.parametrize("A", [0.0, 2e9])
def test_consistency_after_return(A):
    """f = 0 to round-off at every plastic point; elastic points keep the trial stress and
    their history; f ≤ 0 everywhere."""
    m = HillPlasticity(E, NU, SY, A, ANISO)
    rng = np.random.default_rng(1)
    n = 2000
    eps = rng.normal(size=(n, 3)) * 1.2 * SY / E
    ep_n = rng.normal(size=(n, 3)) * 0.2 * SY / E
    eb_n = np.abs(rng.normal(size=n)) * SY / E
    sig, ep, eb, D = m.update(eps, ep_n, eb_n)
    f = m.yield_function(sig, eb)
    plastic = eb > eb_n
    assert 0.2 * n < plastic.sum() < 0.95 * n, "the sample should mix elastic and plastic points"
    assert np.abs(f[plastic]).max() <= 1e-12 * SY, "f ≠ 0 after the return"
    assert f.max() <= 1e-12 * SY, "a point outside the yield surface"
    el = ~plastic
    np.testing.assert_allclose(sig[el], (eps[el] - ep_n[el]) @ m.C.T, rtol=1e-13)
    np.testing.assert_array_equal(ep[el], ep_n[el])
    # plastic strain increment along the normal P σ (flow 21): (εp − εp_n) × Pσ = 0
    dep = ep[plastic] - ep_n[plastic]
    nrm = sig[plastic] @ m.P
    cos = np.sum(dep * nrm, axis=1) / np.linalg.norm(dep, axis=1) / np.linalg.norm(nrm, axis=1)
    assert np.abs(cos - 1).max() < 1e-12, "plastic flow not along the normal"


@pytest.mark.parametrize("A", [0.0, 2e9])
def test_consistent_tangent_against_finite_differences(A):
    """D against central differences of σ(ε) (step 1e-6 of the strain scale): relative error
    ≤ 1e-6 on every plastic point (the FD truncation error is O(h²) ≈ 1e-12)."""
    m = HillPlasticity(E, NU, SY, A, ANISO)
    rng = np.random.default_rng(2)
    n = 200
    eps = rng.normal(size=(n, 3)) * 3 * SY / E
    ep_n = rng.normal(size=(n, 3)) * 0.5 * SY / E
    eb_n = np.abs(rng.normal(size=n)) * SY / E
    sig, ep, eb, D = m.update(eps, ep_n, eb_n)
    plastic = eb > eb_n
    h = 1e-6 * SY / E
    Dfd = np.empty_like(D)
    for j in range(3):
        dp, dm = eps.copy(), eps.copy()
        dp[:, j] += h
        dm[:, j] -= h
        Dfd[:, :, j] = (m.update(dp, ep_n, eb_n)[0] - m.update(dm, ep_n, eb_n)[0]) / (2 * h)
    rel = np.abs(Dfd - D).max(axis=(1, 2)) / np.abs(D).max(axis=(1, 2))
    assert plastic.sum() > 50
    assert rel[plastic].max() < 1e-6, f"consistent tangent off by {rel[plastic].max():.2e}"
    # symmetric (associative flow)
    np.testing.assert_allclose(D, np.transpose(D, (0, 2, 1)), rtol=1e-12, atol=1e-12 * E)


def test_anisotropic_yield_stresses():
    """Perfect plasticity, anisotropic α: the stress plateaus at σ_y/√α1 (uniaxial 1),
    σ_y/√α2 (uniaxial 2) and σ_y/√(3 α3) (in-plane shear), eq. (19) with the other
    stresses zero."""
    a1, a2, a12, a3 = ANISO
    m = HillPlasticity(E, NU, SY, 0.0, ANISO)
    zero = (np.zeros((1, 3)), np.zeros(1))
    cases = [(0, [1, 2], SY / np.sqrt(a1)), (1, [0, 2], SY / np.sqrt(a2))]
    cases.append((2, [0, 1], SY / np.sqrt(3 * a3)))
    for comp, free, expected in cases:
        state, eps = zero, np.zeros(3)
        for e in np.linspace(0, 10 * SY / E, 11)[1:]:  # ten steps well past yield
            fixed = eps.copy()
            fixed[comp] = e
            eps, sig, ep, eb, _ = drive(m, state, np.zeros(2), free, fixed, eps0=fixed)
            state = (ep[None], np.array([eb]))
        assert sig[comp] == pytest.approx(expected, rel=1e-10), f"yield stress in {comp}"
        assert np.abs(sig[free]).max() < 1e-9 * SY


def _plate(material):
    return {
        "scene": {"name": "p"},
        "shell": [{"thickness": 0.01, "material": {"E": 2e11, "density": 7800.0, **material}}],
    }


@pytest.mark.parametrize(
    "material, words",
    [
        ({"hardening": 1e9}, ["shell[0].material.hardening", "needs a yield_stress"]),
        ({"alpha1": 2.0}, ["shell[0].material.alpha1", "needs a yield_stress"]),
        ({"yield_stress": 2e8, "alpha12": 2.5}, ["alpha12", "convex"]),
        ({"yield_stress": 2e8, "alpha4": 1.2}, ["alpha4", "transverse shear stays elastic"]),
        ({"yield_stress": 2e8, "alpha3": 0.0}, ["alpha3", "> 0"]),
    ],
)
def test_scene_refuses_bad_plastic_fields(material, words):
    from fsi import scene as scenes

    with pytest.raises(scenes.SceneError) as err:
        scenes.from_dict(_plate(material))
    for w in words:
        assert w in str(err.value), str(err.value)


def test_scene_reads_hill_coefficients():
    from fsi import scene as scenes

    s = scenes.from_dict(_plate({"yield_stress": 2e8, "alpha1": 1.3, "alpha12": 0.9}))
    m = s.shells[0].material
    assert (m.alpha1, m.alpha2, m.alpha12, m.alpha3) == (1.3, 1.0, 0.9, 1.0)
