"""Anisotropic (Hill-type) elasto-plasticity in plane stress: return mapping and tangent.

Yield function, the paper's generalised Huber–Mises condition (eq. 19) restricted to the
in-plane stresses σ = (σ11, σ22, σ12) of a shell layer (σ33 = 0):

    f(σ, ε̄p) = φ(σ) − σ_Y(ε̄p),     φ² = σᵀ P σ
             = α1 σ11² + α2 σ22² − α12 σ11 σ22 + 3 α3 σ12²   (+ 3 α4 σ13² + 3 α5 σ23²)

    P = [[α1, −α12/2, 0], [−α12/2, α2, 0], [0, 0, 3 α3]],   all α = 1: von Mises.

Against Hill's 1948 quadratic form F(σ22−σ33)² + G(σ33−σ11)² + H(σ11−σ22)² + 2Lσ23² + 2Mσ31²
+ 2Nσ12² (normalised so that isotropy is F = G = H = ½, L = M = N = 3/2), with σ33 = 0:

    α1 = G + H,  α2 = F + H,  α12 = 2H,  α3 = 2N/3,  α4 = 2M/3,  α5 = 2L/3,

so the initial yield stresses are σ_y/√α1 along direction 1, σ_y/√α2 along 2, σ_y/√(3α3) in
in-plane shear, σ_y/√(α1+α2−α12) under equal biaxial stress, σ_y/√(3α4), σ_y/√(3α5) in
transverse shear 13, 23. α4 and α5 act only through σ13, σ23: the transverse shear of the shell
stays elastic in this model (the shear resultant Q = k_s G t γ), so a scene must leave them at 1
(:mod:`fsi.scene` refuses other values). P must be positive definite: α1, α2, α3 > 0 and
α12² < 4 α1 α2.

Flow (eq. 21, associative) and hardening (eq. 22, linear isotropic, modulus A):

    ε̇p = λ̇ ∂f/∂σ = λ̇ P σ / φ,      ε̄̇p = λ̇ (so σ:ε̇p = φ ε̄̇p),      σ_Y = σ_y + A ε̄p.

Strains are Voigt vectors with engineering shear, ε = (ε11, ε22, 2ε12), conjugate to σ;
C is the plane-stress elasticity (3x3). Backward-Euler return (Simo & Taylor 1985; Simo &
Hughes, *Computational Inelasticity*, 1998, §3.4, plane-stress projected return): plane stress
σ33 = 0 is built in, not iterated — the return works in the 3-component space of the in-plane
stress with the already-condensed plane-stress C, the normal strain ε33 being eliminated
(and, for a shell, free). With Δγ = Δλ/φ and σ_tr = C(ε − εp_n):

    (C⁻¹ + Δγ P) σ = C⁻¹ σ_tr    →   σ(Δγ) = Ξ(Δγ) C⁻¹ σ_tr,   Ξ = (C⁻¹ + Δγ P)⁻¹
    r(Δγ) = φ(σ(Δγ)) − σ_Y(ε̄p_n + Δγ φ) = 0                 (one scalar, Newton),
    r' = −(1 − A Δγ) nᵀ Ξ n φ − A φ,   n = P σ / φ.

φ(Δγ) is convex and decreasing, so Newton from Δγ = 0 approaches the root monotonically (A = 0).
Then εp = εp_n + Δγ P σ, ε̄p = ε̄p_n + Δγ φ, and the consistent (algorithmic) tangent,
the algorithmic form of eq. (24), follows from linearising the two equations above:

    D = dσ/dε = Ξ − (Ξ n)(Ξ n)ᵀ / (nᵀ Ξ n + A / (1 − A Δγ))

(Δγ = 0: D = C). The kernel :func:`return_map` loops over all points of flat arrays. A point
whose scalar equation does not converge in ``MAX_IT`` iterations gets a NaN stress, so that the
global Newton (:mod:`fsi.structure.newton`) sees a non-finite residual and cuts the step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

#: relative tolerance of the scalar consistency equation (f / σ_y)
RTOL = 1e-13
MAX_IT = 50


def hill_matrix(a1=1.0, a2=1.0, a12=1.0, a3=1.0) -> np.ndarray:
    """P of eq. (19) (see the module docstring); raises unless it is positive definite."""
    P = np.array([[a1, -0.5 * a12, 0.0], [-0.5 * a12, a2, 0.0], [0.0, 0.0, 3.0 * a3]])
    if min(a1, a2, a3) <= 0 or a12**2 >= 4 * a1 * a2:
        raise ValueError(
            f"Hill coefficients α1={a1}, α2={a2}, α12={a12}, α3={a3}: need α1, α2, α3 > 0 and "
            "α12² < 4 α1 α2 (a convex yield surface)"
        )
    return P


def plane_stress_elasticity(E: float, nu: float) -> np.ndarray:
    """Plane-stress C (Voigt, engineering shear): σ = C ε."""
    c = E / (1 - nu**2)
    return c * np.array([[1.0, nu, 0.0], [nu, 1.0, 0.0], [0.0, 0.0, 0.5 * (1 - nu)]])


@njit(cache=True)
def inv3(a, out):
    """Inverse of a 3x3 matrix (cofactors)."""
    c00 = a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]
    c01 = a[1, 2] * a[2, 0] - a[1, 0] * a[2, 2]
    c02 = a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]
    det = a[0, 0] * c00 + a[0, 1] * c01 + a[0, 2] * c02
    out[0, 0] = c00 / det
    out[1, 0] = c01 / det
    out[2, 0] = c02 / det
    out[0, 1] = (a[0, 2] * a[2, 1] - a[0, 1] * a[2, 2]) / det
    out[1, 1] = (a[0, 0] * a[2, 2] - a[0, 2] * a[2, 0]) / det
    out[2, 1] = (a[0, 1] * a[2, 0] - a[0, 0] * a[2, 1]) / det
    out[0, 2] = (a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1]) / det
    out[1, 2] = (a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]) / det
    out[2, 2] = (a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]) / det


@njit(cache=True)
def _phi(P, s):
    q = 0.0
    for i in range(3):
        for j in range(3):
            q += s[i] * P[i, j] * s[j]
    return np.sqrt(max(q, 0.0))


@njit(cache=True)
def workspace():
    """Scratch arrays of :func:`return_point` (and the uniaxial layer): vectors (6, 3) and
    matrices (4, 3, 3), allocated once per kernel call, not once per point."""
    return np.empty((6, 3)), np.empty((4, 3, 3))


@njit(cache=True)
def return_point(eps, ep_n, eb_n, C, Cinv, P, sy, A, sig, ep, D, wv, wm):
    """Return mapping of one point (module docstring). Writes σ, εp, D; returns (ε̄p, Δγ).
    ``wv``, ``wm``: scratch from :func:`workspace` (rows/slices 0–3 and 0–1 used)."""
    str_ = wv[0]
    for i in range(3):
        s = 0.0
        for j in range(3):
            s += C[i, j] * (eps[j] - ep_n[j])
        str_[i] = s
    phi = _phi(P, str_)
    if phi - (sy + A * eb_n) <= RTOL * sy:  # elastic
        for i in range(3):
            sig[i] = str_[i]
            ep[i] = ep_n[i]
            for j in range(3):
                D[i, j] = C[i, j]
        return eb_n, 0.0
    ce = wv[1]  # C⁻¹ σ_tr = ε − εp_n
    for i in range(3):
        ce[i] = eps[i] - ep_n[i]
    M, Xi = wm[0], wm[1]
    n, Xn = wv[2], wv[3]
    dg = 0.0
    converged = False
    for _ in range(MAX_IT):
        for i in range(3):
            for j in range(3):
                M[i, j] = Cinv[i, j] + dg * P[i, j]
        inv3(M, Xi)
        for i in range(3):
            s = 0.0
            for j in range(3):
                s += Xi[i, j] * ce[j]
            sig[i] = s
        phi = _phi(P, sig)
        r = phi - (sy + A * (eb_n + dg * phi))
        for i in range(3):
            s = 0.0
            for j in range(3):
                s += P[i, j] * sig[j]
            n[i] = s / phi
        nXn = 0.0
        for i in range(3):
            s = 0.0
            for j in range(3):
                s += Xi[i, j] * n[j]
            Xn[i] = s
            nXn += n[i] * s
        if abs(r) <= RTOL * sy:
            converged = True
            break
        dr = -(1.0 - A * dg) * nXn * phi - A * phi
        dg -= r / dr
    if not converged:  # NaN stress: the global Newton sees a non-finite residual and cuts back
        for i in range(3):
            sig[i] = np.nan
    for i in range(3):
        ep[i] = ep_n[i] + dg * phi * n[i]
    c = nXn + A / (1.0 - A * dg)
    for i in range(3):
        for j in range(3):
            D[i, j] = Xi[i, j] - Xn[i] * Xn[j] / c
    return eb_n + dg * phi, dg


@njit(cache=True)
def return_map(eps, ep_n, eb_n, C, P, sy, A, sig, ep, eb, D):
    """All points: ``eps``, ``ep_n``, ``sig``, ``ep`` (n, 3); ``eb_n``, ``eb`` (n,); ``D``
    (n, 3, 3). Committed history (``ep_n``, ``eb_n``) is read only. Returns the number of
    plastic points."""
    Cinv = np.empty((3, 3))
    inv3(C, Cinv)
    wv, wm = workspace()
    count = 0
    for k in range(eps.shape[0]):
        eb[k], dg = return_point(
            eps[k], ep_n[k], eb_n[k], C, Cinv, P, sy, A, sig[k], ep[k], D[k], wv, wm
        )
        if dg > 0.0:
            count += 1
    return count


@dataclass
class HillPlasticity:
    """Plane-stress Hill/von Mises material with linear isotropic hardening (module docstring).

    ``E`` [Pa], ``nu``, ``yield_stress`` σ_y [Pa], ``hardening`` A [Pa], ``alpha`` =
    (α1, α2, α12, α3) of eq. (19).
    """

    E: float
    nu: float
    yield_stress: float
    hardening: float = 0.0
    alpha: tuple = (1.0, 1.0, 1.0, 1.0)

    def __post_init__(self):
        self.C = plane_stress_elasticity(self.E, self.nu)
        self.P = hill_matrix(*self.alpha)

    def update(self, eps, ep_n, eb_n):
        """(σ, εp, ε̄p, D) for strains ``eps`` (n, 3) from the committed history."""
        eps = np.ascontiguousarray(eps, dtype=float).reshape(-1, 3)
        n = len(eps)
        sig, ep, D = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3, 3))
        eb = np.empty(n)
        return_map(
            eps,
            np.ascontiguousarray(ep_n, dtype=float).reshape(n, 3),
            np.ascontiguousarray(eb_n, dtype=float).reshape(n),
            self.C,
            self.P,
            float(self.yield_stress),
            float(self.hardening),
            sig,
            ep,
            eb,
            D,
        )
        return sig, ep, eb, D

    def yield_function(self, sig, eb) -> np.ndarray:
        """f = φ(σ) − σ_Y(ε̄p) of each point."""
        sig = np.asarray(sig).reshape(-1, 3)
        phi = np.sqrt(np.einsum("ki,ij,kj->k", sig, self.P, sig))
        return phi - (self.yield_stress + self.hardening * np.asarray(eb).reshape(-1))
