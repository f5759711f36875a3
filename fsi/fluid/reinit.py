"""Density re-initialisation: moving-least-squares (MLS) correction, eqs. (7)–(10), and Shepard.

Every N steps (default 30) the density of each fluid particle a is replaced by a kernel sum over
its fluid neighbours b (self included), V_b = m_b/ρ_b:

- Shepard (zeroth order):  ρ_a = Σ m_b W_ab / Σ V_b W_ab
- MLS (first order; Dilts 1999, Colagrossi & Landrini 2003; the paper's (7)–(10)):
      ρ_a = Σ m_b W^MLS_ab,   W^MLS_ab = β_a · (1, r_ab/h) W_ab,
      β_a = A_a⁻¹ e_1,        A_a = Σ W_ab Ã_ab V_b,   Ã_ab = (1, r_ab/h) ⊗ (1, r_ab/h)
  A is 3×3 in 2D (x, z) and 4×4 in 3D; r_ab is scaled by h so that A is O(1). W^MLS reproduces
  linear fields exactly, hence a linear density field is kept to round-off. Where A is near
  singular (few neighbours, a thin jet, a corner of the free surface: 1-norm condition number
  above ``COND_MAX`` or a zero pivot) the particle falls back to Shepard, so no NaN can appear.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .equations import FLUID
from .kernels import kernel_w

COND_MAX = 1.0e5
CHUNK = 64  # particles per task of `mls_density` (its scratch matrices made once a task)
REINIT = {"none": 0, "shepard": 1, "mls": 2}


@njit(cache=True, inline="always")
def linear_basis(vec, dx, dy, dz, h, dim):
    """vec = p(r_ab) = (1, x/h, [y/h,] z/h): the first-order MLS basis of eq. (8), scaled by h."""
    vec[0] = 1.0
    vec[1] = dx / h
    if dim == 2:
        vec[2] = dz / h
    else:
        vec[2] = dy / h
        vec[3] = dz / h


@njit(cache=True)
def invert_small(a, inv):
    """Gauss–Jordan inverse with partial pivoting of the small matrix ``a`` (overwritten) into
    ``inv``. Returns the 1-norm condition number ‖A‖₁‖A⁻¹‖₁ (inf when a pivot vanishes)."""
    n = a.shape[0]
    norm = 0.0
    for j in range(n):
        s = 0.0
        for i in range(n):
            s += abs(a[i, j])
        norm = max(norm, s)
    for i in range(n):
        for j in range(n):
            inv[i, j] = 1.0 if i == j else 0.0
    for c in range(n):
        piv = c
        for r in range(c + 1, n):
            if abs(a[r, c]) > abs(a[piv, c]):
                piv = r
        if abs(a[piv, c]) <= 1e-14 * norm or not math.isfinite(a[piv, c]):
            return np.inf
        if piv != c:
            for j in range(n):
                t = a[c, j]
                a[c, j] = a[piv, j]
                a[piv, j] = t
                t = inv[c, j]
                inv[c, j] = inv[piv, j]
                inv[piv, j] = t
        d = 1.0 / a[c, c]
        for j in range(n):
            a[c, j] *= d
            inv[c, j] *= d
        for r in range(n):
            if r != c:
                f = a[r, c]
                if f != 0.0:
                    for j in range(n):
                        a[r, j] -= f * a[c, j]
                        inv[r, j] -= f * inv[c, j]
    ninv = 0.0
    for j in range(n):
        s = 0.0
        for i in range(n):
            s += abs(inv[i, j])
        ninv = max(ninv, s)
    return norm * ninv


# Compiled on its own (as `_mls_one`) and inlined by LLVM: inlined in Numba's IR instead
# (inline="always") into the two parallel loops it took 46 s and 22 s to compile against 5 s
# and 8 s, for the same results to the bit and the same speed.
@njit(cache=True)
def fluid_sums(a, pos, rho, mass, kind, nbr, count, h, kid, dim, moments, mat, mp):
    """The one traversal of a's fluid neighbours b (self included, W_ab > 0) shared by Shepard
    and MLS: returns (Σ m_b W_ab, Σ V_b W_ab, their number); with ``moments`` it also sets
    ``mat`` to the MLS moment matrix A_a = Σ V_b W_ab p(r_ab) ⊗ p(r_ab) (eq. 9), p the basis of
    `linear_basis`, and ``mp`` to Σ m_b W_ab p(r_ab), from which the MLS density of eq. (7)
    is β_a · mp (`_mls_one`). Each entry (V_b W_ab p_i) p_j is summed in a register over the
    neighbours, in their order (the products and the order of `linear_basis` and a matrix
    update)."""
    num = 0.0
    den = 0.0
    nf = 0
    s00 = s01 = s02 = s03 = 0.0  # row 0: (vw·1)·p_j = vw p_j (p_0 = 1), also column 0
    s11 = s12 = s13 = s21 = s22 = s23 = s31 = s32 = s33 = 0.0
    m1 = m2 = m3 = 0.0  # Σ m_b W_ab p_j, j = 1..dim (j = 0: num)
    for k in range(count[a]):
        b = nbr[a, k]
        if kind[b] != FLUID:
            continue
        dx = pos[a, 0] - pos[b, 0]
        dy = pos[a, 1] - pos[b, 1]
        dz = pos[a, 2] - pos[b, 2]
        w = kernel_w(kid, math.sqrt(dx * dx + dy * dy + dz * dz), h, dim)
        if w <= 0.0:
            continue
        nf += 1
        vw = mass[b] / rho[b] * w
        num += mass[b] * w
        den += vw
        if moments:
            q1 = dx / h
            q2 = dz / h if dim == 2 else dy / h
            v1 = vw * q1
            v2 = vw * q2
            mw = mass[b] * w
            m1 += mw * q1
            m2 += mw * q2
            s00 += vw
            s01 += v1
            s02 += v2
            s11 += v1 * q1
            s12 += v1 * q2
            s21 += v2 * q1
            s22 += v2 * q2
            if dim == 3:
                q3 = dz / h
                v3 = vw * q3
                s03 += v3
                s13 += v1 * q3
                s23 += v2 * q3
                s31 += v3 * q1
                s32 += v3 * q2
                s33 += v3 * q3
                m3 += mw * q3
    if moments:
        mp[0] = num
        mp[1] = m1
        mp[2] = m2
        if dim == 3:
            mp[3] = m3
        mat[0, 0] = s00
        mat[0, 1] = mat[1, 0] = s01
        mat[0, 2] = mat[2, 0] = s02
        mat[1, 1] = s11
        mat[1, 2] = s12
        mat[2, 1] = s21
        mat[2, 2] = s22
        if dim == 3:
            mat[0, 3] = mat[3, 0] = s03
            mat[1, 3] = s13
            mat[2, 3] = s23
            mat[3, 1] = s31
            mat[3, 2] = s32
            mat[3, 3] = s33
    return num, den, nf


@njit(cache=True, parallel=True, nogil=True)
def shepard_density(pos, rho, mass, kind, nbr, count, h, kid, dim, out):
    """out[a] = Σ m_b W_ab / Σ V_b W_ab over fluid neighbours (fluid a; boundary a copied)."""
    mat = np.empty((0, 0))  # no moments: never touched
    mp = np.empty(0)
    for a in prange(pos.shape[0]):
        if kind[a] != FLUID:
            out[a] = rho[a]
            continue
        num, den, nf = fluid_sums(a, pos, rho, mass, kind, nbr, count, h, kid, dim, False, mat, mp)
        out[a] = num / den if den > 0.0 else rho[a]


@njit(cache=True, parallel=True, nogil=True)
def mls_density(pos, rho, mass, kind, nbr, count, h, kid, dim, out):
    """out[a] = Σ m_b β_a·(1, r_ab/h) W_ab (first-order MLS, eqs. 7–10) with Shepard fallback.

    Returns the number of fluid particles that fell back to Shepard."""
    n = pos.shape[0]
    m = dim + 1
    fell = np.zeros(n, dtype=np.int64)
    for c in prange((n + CHUNK - 1) // CHUNK):  # scratch matrices once per chunk of particles
        mat = np.empty((m, m))
        inv = np.empty((m, m))
        mp = np.empty(m)
        for a in range(c * CHUNK, min((c + 1) * CHUNK, n)):
            fell[a] = _mls_one(a, pos, rho, mass, kind, nbr, count, h, kid, dim, mat, inv, mp, out)
    return fell.sum()


@njit(cache=True)
def _mls_one(a, pos, rho, mass, kind, nbr, count, h, kid, dim, mat, inv, mp, out):
    """`mls_density` of particle a into out[a]; returns 1 where it fell back to Shepard.

    ρ_a = Σ m_b β_a·p(r_ab) W_ab = β_a · Σ m_b p(r_ab) W_ab: β_a is the same for every b, so
    the sum over the neighbours is taken in the moments' traversal (`fluid_sums`), not in a
    second one (which evaluated every kernel again: 1.8x the time)."""
    m = dim + 1
    if kind[a] != FLUID:
        out[a] = rho[a]
        return 0
    num0, den0, nf = fluid_sums(a, pos, rho, mass, kind, nbr, count, h, kid, dim, True, mat, mp)
    shep = num0 / den0 if den0 > 0.0 else rho[a]
    cond = invert_small(mat, inv) if nf > m else np.inf
    if cond > COND_MAX:
        out[a] = shep
        return 1
    s = 0.0  # β_a = A⁻¹ e_1, the first row of A⁻¹
    for j in range(m):
        s += inv[0, j] * mp[j]
    if math.isfinite(s) and s > 0.0:
        out[a] = s
        return 0
    out[a] = shep
    return 1
