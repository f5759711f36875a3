"""Probes: kernel interpolation at arbitrary points, the free-surface gauge, the pressure probe.

Both read the fluid particles only (boundary particles are not part of the liquid) through the
solver's cell lists, for any search radius; the kernel is always the fluid's W(·, h).

- Pressure at a point x (and `FluidSolver.sample_pressure`): kernel interpolation, first-order
  MLS-corrected, P(x) = Σ_b P_b V_b β(x)·(1, (x − x_b)/h) W(x − x_b), which reproduces a linear
  (hydrostatic) field exactly even where the support is cut by a wall or the bottom; it falls
  back to the Shepard-normalised sum Σ P_b V_b W / Σ V_b W where the moment matrix is near
  singular, and gives 0 where no fluid particle is within reach (a dry point). ``order=0``
  gives Shepard everywhere (the plain kernel average of eq. 27; biased by the one-sided support
  near a wall, about ρ0 g h, so at coarse spacing the MLS form is the default). Given a plane
  per point, any of them sums only the fluid particles on the plane's positive side: each face
  of a part wet on both faces reads its own side's liquid, not the far face's within 2h of it
  (`fsi.coupling.transfer`).
- Free-surface elevation on the vertical line (x, y) (wave gauge): the colour function
  c(z) = Σ_b V_b W(x − x_b) is sampled every dx/4 from the bottom to the top of the tank; the
  surface is the highest z where c falls through ½ max_z c, linearly interpolated between the
  samples. Normalising by the column's own maximum keeps the gauge right at a wall, where c is
  about ½ in the bulk (one-sided support); an isolated droplet (c ≈ 0.2) does not count.
  A dry column returns 0 (the bottom).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .equations import FLUID
from .kernels import kernel_w
from .reinit import COND_MAX, invert_small, linear_basis


class Stencil(NamedTuple):
    """The kernel sum of a probe: W(·, h) of kernel ``kid`` in ``dim`` dimensions over the
    particles within ``radius`` (the search radius does not change the kernel), the cells
    searched out to ``reach`` >= radius (radius + the distance particles may have moved since
    they were sorted)."""

    h: float
    radius: float
    reach: float
    kid: int
    dim: int


class Sources(NamedTuple):
    """The particles a probe sums over (the fluid ones, kind == FLUID), sorted by cell."""

    pos: np.ndarray  # (N, 3)
    vol: np.ndarray  # (N,) V = m / ρ
    kind: np.ndarray  # (N,) int8


@njit(cache=True, inline="always")
def _range(q, r, lo, cs, n):
    """The cells along one axis (lower corner lo, side cs, n cells) that hold the points within
    r of the coordinate q, clamped to the grid."""
    c0 = int(math.floor((q - r - lo) / cs))
    c1 = int(math.floor((q + r - lo) / cs))
    return max(c0, 0), min(c1, n - 1)


@njit(cache=True, inline="always")
def cell_range(q, r, cells, k):
    """`_range` along axis k of the grid ``cells``."""
    return _range(q, r, cells.lo[k], cells.cs, cells.n[k])


@njit(cache=True)
def _interp_one(
    q, plane, cut, radius, reach, h, pos, vals, vol, kind, start, lo, cs, n, kid, dim, order, rho0,
    body,
):  # fmt: skip
    """(value, colour) at point q (3,): MLS-corrected (order 1) or Shepard (order 0) sum of the
    particle values carried to q with the gradient ρ0 b (``body`` = 0: the values themselves),

        value_b = vals_b + ρ0 b·(q − r_b),

    from the fluid particles within ``radius`` of q; with ``cut`` only those on the positive
    side of the plane through plane[:3] with normal plane[3:], (r_b − plane[:3])·plane[3:] ≥ 0
    (a zero normal cuts nothing; the fields of `Stencil`, `Sources`, `Cells` passed one by one:
    see `interpolate`)."""
    m = dim + 1
    x0, x1 = _range(q[0], reach, lo[0], cs, n[0])
    y0, y1 = _range(q[1], reach, lo[1], cs, n[1])
    z0, z1 = _range(q[2], reach, lo[2], cs, n[2])
    mat = np.zeros((m, m))
    rhs = np.zeros(m)
    vec = np.empty(m)
    num = 0.0
    den = 0.0
    nf = 0
    r2 = radius * radius
    for z in range(z0, z1 + 1):
        for y in range(y0, y1 + 1):
            row = n[0] * (y + n[1] * z)
            for b in range(start[row + x0], start[row + x1 + 1]):
                if kind[b] != FLUID:
                    continue
                dx = q[0] - pos[b, 0]
                dy = q[1] - pos[b, 1]
                dz = q[2] - pos[b, 2]
                d2 = dx * dx + dy * dy + dz * dz
                if d2 >= r2:
                    continue
                if cut and (
                    (pos[b, 0] - plane[0]) * plane[3]
                    + (pos[b, 1] - plane[1]) * plane[4]
                    + (pos[b, 2] - plane[2]) * plane[5]
                    < 0.0
                ):
                    continue
                w = kernel_w(kid, math.sqrt(d2), h, dim) * vol[b]
                val = vals[b] + rho0 * (body[0] * dx + body[1] * dy + body[2] * dz)
                nf += 1
                num += val * w
                den += w
                if order > 0:
                    linear_basis(vec, dx, dy, dz, h, dim)
                    for i in range(m):
                        rhs[i] += val * w * vec[i]
                        for j in range(m):
                            mat[i, j] += w * vec[i] * vec[j]
    if den <= 0.0:
        return 0.0, 0.0
    shep = num / den
    if order == 0 or nf <= m:
        return shep, den
    inv = np.empty((m, m))
    if invert_small(mat, inv) > COND_MAX:
        return shep, den
    s = 0.0
    for j in range(m):
        s += inv[0, j] * rhs[j]
    if not math.isfinite(s):
        return shep, den
    return s, den


def interpolate(
    points, vals, src: Sources, st: Stencil, cells, order, rho0, body, out, planes=None
):
    """out[k] = interpolated ``vals`` at points[k] (see module docstring and `_interp_one`).

    ``order`` 0 with ``body`` = g plus the excitation's body force (the tank frame) is the
    body-corrected average of the pressure (eq. 27 carried by ∇P = ρ0 b),

        P(q) = Σ_b W_qb V_b [P_b + ρ0 b·(q − r_b)] / Σ_b W_qb V_b,

    exact for a liquid at rest in the (uniformly accelerated) tank, and an average rather than
    an extrapolation where the kernel support is cut by a wall (the MLS-corrected sample
    amplifies the particle noise there); 0 where no fluid particle is within ``st.radius``.
    ``planes`` (M, 6): the one-sided sum, point k reading only the fluid particles b on the
    positive side of the plane through planes[k, :3] with normal planes[k, 3:],
    (r_b − planes[k, :3])·planes[k, 3:] ≥ 0 (a face of a part wet on both faces, which reads
    its own side's liquid only, `fsi.coupling.transfer`; a zero normal cuts nothing); default
    none, every particle within reach, the same sums to the bit.

    The records are unpacked here, in Python: the parallel loop compiled with them as
    arguments (Numba 0.56) ran the MLS sum 13 % slower than with the same fields flat."""
    cut = planes is not None
    planes = np.zeros((len(points), 6)) if planes is None else np.ascontiguousarray(planes, float)
    _interpolate(
        points, planes, cut, st.radius, st.reach, st.h, src.pos, vals, src.vol, src.kind,
        cells.start, cells.lo, cells.cs, cells.n, st.kid, st.dim, order, rho0, body, out,
    )  # fmt: skip


@njit(cache=True, parallel=True, nogil=True)
def _interpolate(
    points, planes, cut, radius, reach, h, pos, vals, vol, kind, start, lo, cs, n, kid, dim, order,
    rho0, body, out,
):  # fmt: skip
    for k in prange(points.shape[0]):
        out[k] = _interp_one(
            points[k], planes[k], cut, radius, reach, h, pos, vals, vol, kind, start,
            lo, cs, n, kid, dim, order, rho0, body,
        )[0]  # fmt: skip


@njit(cache=True)
def colour_column(x, y, dzs, src, st, cells, c, k0, k1):
    """c[k] = Σ_b V_b W(|(x, y, z_k) − r_b|, h) at z_k = k·dzs for k0 <= k < k1, fluid b only.

    Each particle within ``st.radius`` of the vertical line adds to the samples within its
    reach (a scatter: O(particles near the line × radius/dzs), not O(samples × cells)), in
    the order of the sorted particles whatever the range: a sample's sum is the same when the
    column is summed in one range or in several."""
    pos, vol, kind, n, start = src.pos, src.vol, src.kind, cells.n, cells.start
    r2 = st.radius * st.radius
    x0, x1 = cell_range(x, st.reach, cells, 0)
    y0, y1 = cell_range(y, st.reach, cells, 1)
    # the cells of the particles within reach of the samples' z (they moved by reach − radius
    # at most since they were sorted into their cells)
    z0, z1 = cell_range(0.5 * (k0 + k1 - 1) * dzs, 0.5 * (k1 - 1 - k0) * dzs + st.reach, cells, 2)
    for z in range(z0, z1 + 1):
        for yy in range(y0, y1 + 1):
            row = n[0] * (yy + n[1] * z)
            for b in range(start[row + x0], start[row + x1 + 1]):
                if kind[b] != FLUID:
                    continue
                dx = x - pos[b, 0]
                dy = y - pos[b, 1]
                dh2 = dx * dx + dy * dy
                if dh2 >= r2:
                    continue
                half = math.sqrt(r2 - dh2)
                zb = pos[b, 2]
                s0 = max(int(math.ceil((zb - half) / dzs)), k0)
                s1 = min(int(math.floor((zb + half) / dzs)), k1 - 1)
                for k in range(s0, s1 + 1):
                    dz = k * dzs - zb
                    c[k] += vol[b] * kernel_w(st.kid, math.sqrt(dh2 + dz * dz), st.h, st.dim)


@njit(cache=True, parallel=True, nogil=True)
def surface_elevation(gauges, ztop, dzs, src, st, cells, out, ranges=1):
    """out[k] = free-surface z on the vertical line gauges[k] = (x, y) (colour function ½ max),
    from the colour function sampled every ``dzs`` over 0 <= z <= ztop.

    The gauges are summed in parallel, and each gauge's samples in ``ranges`` ranges (the
    same sums whatever the ranges, `colour_column`): the probes run between the steps, with
    the threads otherwise idle, and the one gauge of the flowing 3D bench took most of their
    0.26-0.29 ms a step on one thread and on two. A range rescans the particles within reach
    of its ends, so one range is the cheapest on one thread."""
    ns = int(ztop / dzs) + 2
    ranges = min(max(ranges, 1), ns)
    width = (ns + ranges - 1) // ranges
    col = np.zeros((gauges.shape[0], ns))
    for t in prange(gauges.shape[0] * ranges):
        g = t // ranges
        k0 = min((t % ranges) * width, ns)
        k1 = min(ns, k0 + width)
        colour_column(gauges[g, 0], gauges[g, 1], dzs, src, st, cells, col[g], k0, k1)
    for k in prange(gauges.shape[0]):
        c = col[k]
        cmax = c.max()
        if cmax <= 0.0:
            out[k] = 0.0
            continue
        thr = 0.5 * cmax
        top = -1
        for s in range(ns - 1, -1, -1):
            if c[s] >= thr:
                top = s
                break
        if top == ns - 1:
            out[k] = top * dzs
        else:
            out[k] = (top + (c[top] - thr) / (c[top] - c[top + 1])) * dzs
