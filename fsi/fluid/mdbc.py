"""Modified dynamic boundary condition (mDBC; English, Domínguez, Vacondio, Crespo, Stansby,
Lind, Chiapponi & Gómez-Gesteira 2022, Comp. Part. Mech. 9, 1–15).

With plain DBC (`equations`, Crespo et al. 2007) a boundary particle integrates the continuity
equation with its fluid neighbours; the fluid sits where the repulsion of the compressed wall
particles balances its pressure, a gap of the order of h off the wall. In mDBC each boundary
particle b takes its density from a ghost node mirrored into the fluid across the
boundary interface (the wall face, half a spacing inside the first layer),

    x_g = x_b + 2 d_b n_b,                                                       (a)

with n_b the unit normal towards the fluid and d_b the distance from b to the interface
(at a corner, n_b points to the corner and d_b is the distance to it). The density field is
interpolated at x_g to first order from the fluid particles j within 2h, and extrapolated back
to the particle:

    ρ_b = ρ_g + (x_b − x_g)·∇ρ_g,                                                (b)

Here (ρ_g, ∇ρ_g) come from the first-order moving-least-squares fit of the same basis as the
re-initialisation and the pressure probe (`reinit.linear_basis`):
min Σ_j V_j W(x_g − x_j) (ρ_j − ρ_g − ∇ρ_g·(x_j − x_g))², i.e. A c = Σ_j m_j W_gj p_gj,
A = Σ_j V_j W_gj p_gj p_gjᵀ, p_gj = (1, (x_g − x_j)/h), c = (ρ_g, −h∇ρ_g), which reproduces a
linear (hydrostatic) density exactly, as the kernel-gradient-corrected interpolation of
English et al. does. Where A is ill-conditioned it falls back to the Shepard value
ρ_b = Σ m_j W / Σ V_j W (zeroth order). Where the ghost lies above the free surface, i.e. its
colour Σ_j V_j W_gj is below ½ (the surface of the wave gauge, `probes`), the wall is dry there
and ρ_b = ρ0: extrapolating the truncated fit into the air would press the wall particles just
above the liquid against it. Known weakness: at the contact line the wall particle level with
the top fluid row still gets a little more than the fluid's pressure, and the top corner
particle sinks (the still level read on the wall line 3 mm low at dx = 0.02, h = 1.5 dx).
The boundary particles keep their (wall) velocity; their pressure follows from eq. (6) and is
kept >= 0 (`eos.pressures`), and they act on the fluid through (4) exactly
as DBC particles do.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .equations import FLUID
from .kernels import kernel_w
from .probes import _range
from .reinit import COND_MAX, invert_small, linear_basis


def interface_geometry(bpos: np.ndarray, length: float, width: float, dim: int):
    """(normals (N, 3), distances (N,)) of boundary particles at ``bpos`` for the tank
    0 <= x <= L, 0 <= y <= W (3D), z >= 0: the vector to the nearest point of the fluid region
    (the wall face, edge or corner), normalised, and its length."""
    near = bpos.copy()
    near[:, 0] = np.clip(bpos[:, 0], 0.0, length)
    near[:, 1] = np.clip(bpos[:, 1], 0.0, width) if dim == 3 else 0.0
    near[:, 2] = np.maximum(bpos[:, 2], 0.0)
    v = near - bpos
    d = np.sqrt((v * v).sum(axis=1))
    if np.any(d <= 0.0):
        raise ValueError("a boundary particle lies on or inside the fluid region")
    return np.ascontiguousarray(v / d[:, None]), d


@njit(cache=True, parallel=True)
def ghost_density(
    pos, rho, mass, kind, normal, dist, start, lo, cs, n, radius, reach, kid, dim, rho0
):
    """Set rho[b] of every boundary particle from its ghost node ((a), (b), see the module
    docstring); fluid particles are untouched. Returns the number of Shepard fallbacks."""
    h = 0.5 * radius
    m = dim + 1
    r2 = radius * radius
    npart = pos.shape[0]
    fell = np.zeros(npart, dtype=np.int64)
    for b in prange(npart):
        if kind[b] == FLUID:
            continue
        g = np.empty(3)
        for k in range(3):
            g[k] = pos[b, k] + 2.0 * dist[b] * normal[b, k]
        x0, x1 = _range(g[0], reach, lo[0], cs, n[0])
        y0, y1 = _range(g[1], reach, lo[1], cs, n[1])
        z0, z1 = _range(g[2], reach, lo[2], cs, n[2])
        mat = np.zeros((m, m))
        inv = np.empty((m, m))
        rhs = np.zeros(m)
        vec = np.empty(m)
        num = 0.0
        den = 0.0
        nf = 0
        for z in range(z0, z1 + 1):
            for y in range(y0, y1 + 1):
                row = n[0] * (y + n[1] * z)
                for j in range(start[row + x0], start[row + x1 + 1]):
                    if kind[j] != FLUID:
                        continue
                    dx = g[0] - pos[j, 0]
                    dy = g[1] - pos[j, 1]
                    dz = g[2] - pos[j, 2]
                    d2 = dx * dx + dy * dy + dz * dz
                    if d2 >= r2:
                        continue
                    w = kernel_w(kid, math.sqrt(d2), h, dim)
                    vw = mass[j] / rho[j] * w
                    nf += 1
                    num += mass[j] * w
                    den += vw
                    linear_basis(vec, dx, dy, dz, h, dim)
                    for i in range(m):
                        rhs[i] += mass[j] * w * vec[i]
                        for c in range(m):
                            mat[i, c] += vw * vec[i] * vec[c]
        if den < 0.5:  # the ghost lies above the free surface (colour < ½): a dry wall
            rho[b] = rho0
            continue
        val = num / den
        if nf > m and invert_small(mat, inv) <= COND_MAX:
            coef = np.zeros(m)
            for i in range(m):
                for c in range(m):
                    coef[i] += inv[i, c] * rhs[c]
            # value at x_b of ρ(y) = c0 + c·(x_g − y)/h: (x_g − x_b)/h = 2 d n / h
            linear_basis(vec, g[0] - pos[b, 0], g[1] - pos[b, 1], g[2] - pos[b, 2], h, dim)
            s = 0.0
            for i in range(m):
                s += coef[i] * vec[i]
            if math.isfinite(s) and s > 0.0:
                val = s
            else:
                fell[b] = 1
        else:
            fell[b] = 1
        rho[b] = val
    return fell.sum()
