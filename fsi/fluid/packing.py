"""The liquid packed against solid faces that lie off its lattice (an inclined plate or gate, a
shelf tilted about its length, an upright column, a meshed body or container).

The liquid starts on a Cartesian lattice clipped half a spacing Δ from every solid
(`geometry.clear_of`). Against a face along the lattice that leaves the first layer Δ/2 in
front of the face, as the solid's particles lie Δ/2, 3Δ/2, ... behind it: one even packing
across the face. Against a face turned off the lattice the clipped lattice is a staircase,
its first particles between Δ/2 and 3Δ/2 from the face, and the dynamic boundary holds the
gaps: the liquid pressed into them raises the wall particles' density, which then holds it
off. Measured on a shelf 0.02 m thick (2Δ at Δ = 10 mm) tilted by 30° about its length,
held rigid in the middle of still water (fsi/studies/held_bodies.py), the liquid's net
vertical force on it was +64 % of Archimedes' ρ g V on average over 0.1–0.4 s at Δ = 10 mm,
swinging between −0.7 % and +151 %; on the untilted shelf, along the lattice, within 0.5 %
(clamped at a wall, fsi/studies/submerged_plate.py).

So before the run the liquid near such faces is relaxed towards an even packing (gradient
descent on the particle positions, as the cylinder's columns are relaxed,
`geometry._relax_columns`, here in 3D):

    E_i = Σ_j V_j ∇W(x_i − x_j),        x_i ← x_i − ½ h² E_i                        (P1)

over every neighbour j, liquid and solid. In a liquid of uniform pressure p the momentum
equation's pressure term pushes particle i by −2 p E_i / ρ, so E = 0 is a start at rest. The
liquid within 2h of a turned face moves, except within 2h of the free surface (whose truncated
support is no packing error); the solids and the rest of the liquid are held, and no particle
is moved nearer a solid than Δ/2, the lattice's own clearance (beside a convex edge or corner
of a solid, whose particles fill less of the support, E points away from the solid and the
descent would pull the particle in). The moved particles spread into the gaps, so each then
takes the volume

    V_i = V0 S0 / S_i,   S_i = Σ_j W(x_i − x_j)                                         (P2)

with S0 the sum at a particle of the unbounded lattice of volume V0: the kernel density
Σ_j m_j W_ij stays ρ where the particles are sparser, and the liquid fills part of the gap it
now covers. Packed, and the gap's share of the lattice taken back (below), the tilted
shelf's net force is +1.98 % at Δ = 10 mm (0 to +4 % from one 5 ms sample to the next),
and its liquid's start at rest is nearer one: the rms speed over the first 20 ms
0.0021 √(g d) instead of 0.0174 (the tank alone: 0.0014).

A curved body leaves the same staircase, and its own particles lie off the liquid's lattice
too (a column's on rings, a meshed body's in layers along its surface). Held in the middle of
0.2 m of still water (fsi/studies/held_bodies.py, means over 0.1–0.4 s), a meshed sphere of
radius 5Δ took +18.0 % of Archimedes' ρ g V unpacked and +2.8 % packed at Δ = 10 mm,
+10.0 % and +1.5 % at R = 10Δ (Δ = 5 mm); an upright column of radius 5Δ and height 10Δ,
whose end faces lie along the lattice, +6.4 % and +2.2 %. The packed liquid was short, too:
the lattice clipped Δ/2 off a turned face loses a layer Δ/2 deep on average, and the liquid
around the sphere held 1.12 V less than the tank less the sphere's V (the column 1.08 V).
So the points of that gap are taken back, as many as make the body's take its volume
(`taken_back`), and packed with the rest: the sphere then takes +2.0 % at 10 mm and +0.4 %
at 5 mm (×0.19 where it was ×0.53), the column +1.7 %. A plate's turned faces leave the same
gap: the tilted shelf clamped at a wall took +4.7 % of Archimedes' at 10 mm and +3.8 % at
5 mm with it left empty, +1.2 % and +1.1 % with it taken back (fsi/studies/submerged_plate.py).

A meshed container (`geometry.MeshTank`) shares the liquid's lattice, and against its turned
faces the staircase's gap, Δ/2 deep on average, is liquid missing: a 128-gon cylinder of
R = 8Δ held 14.5 % less than π R² H, and released its liquid fell into the gap. Packed, the
lattice's points nearer than Δ/2 to a turned face are taken back, moved out to Δ/2, as many
as bring the liquid's volume to the mesh's (`MeshTank.gap_points`), and the liquid within 2h
of those faces is relaxed up to its flat surface, within 2h of it in the horizontal plane
only (there E's vertical part is the surface's own cut), the container's particles above the
surface left out of the sums as the air is (`relax`). The same cylinder then holds π R² H
within 0.2 %, and its liquid's rms speed at 0.3 s is 0.011 √(g H) against 0.08 unpacked
(the analytic cylinder's rings, relaxed in columns, 0.0025). With the wall above the
surface counted, the top layer stood 0.75Δ off the mantle at R = 6Δ (the layers below
Δ/2), and under the pulse of fsi/studies/cylinder_impulsive.py (DBC) the impulsive mass
read +16.6, +12.4, +10.0 % of Veletsos' at R/Δ = 6, 8, 11 and the first mode 5.6, 3.6,
4.2 % fast; left out, +10.2, +9.0, +8.4 % and 1.0, 1.6, 2.8 % (the rings: +6.2, +5.8,
+4.5 % and −2.4 … +0.2 %). Packing is on by default
(``[fluid.numerics] packing``); off, the clipped lattice is taken as it is.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .geometry import (
    CylinderObstacle,
    MeshObstacle,
    MeshTank,
    OrientedBox,
    turned_off_the_lattice,
)
from .kernels import kernel_fac, kernel_w

#: descent steps at most, and the largest |E| h left (as for the cylinder's columns). The
#: descent creeps after about a hundred steps (|E| h from 0.36 to 0.015 at step 100 and 0.003
#: at 400 on the tilted shelf at Δ = 10 mm), and the shelf's net force over 0.1–0.4 s is the
#: same after 100, 200 and 400 (+3.9, +4.0, +4.2 % of Archimedes')
MAX_ITER, TOL = 150, 5e-4


def off_lattice(shape) -> bool:
    """Whether the liquid's lattice, clipped at a solid, leaves a staircase against it: a plate
    or box (`geometry.OrientedBox`) with an active axis off the global axes, an upright
    cylinder (its mantle; its particles on rings), a meshed body (its particles on a lattice
    of its own, fitted to its bounding box) or a meshed container with a face turned off the
    axes (`geometry.MeshTank.turned_distance`)."""
    if isinstance(shape, CylinderObstacle | MeshObstacle):
        return True
    if isinstance(shape, MeshTank):
        return shape.turned is not None
    if not isinstance(shape, OrientedBox):
        return False
    return bool(turned_off_the_lattice(shape.axes[shape.active]).any())


@njit(cache=True, parallel=True)
def _moment(pos, vol, moving, start, nbr, kid, h, dim, grad, ksum):
    """E_i (P1) and S_i (P2) at the particles ``moving`` (neighbours nbr[start[k]:start[k+1]]
    of the k-th, itself among them)."""
    for k in prange(moving.shape[0]):
        i = moving[k]
        ex, ey, ez, s = 0.0, 0.0, 0.0, 0.0
        for q in range(start[k], start[k + 1]):
            j = nbr[q]
            rx, ry, rz = pos[i, 0] - pos[j, 0], pos[i, 1] - pos[j, 1], pos[i, 2] - pos[j, 2]
            r = math.sqrt(rx * rx + ry * ry + rz * rz)
            if r >= 2.0 * h:
                continue
            s += kernel_w(kid, r, h, dim)
            if r > 0.0:
                f = vol[j] * kernel_fac(kid, r, h, dim)
                ex += f * rx
                ey += f * ry
                ez += f * rz
        grad[k, 0], grad[k, 1], grad[k, 2] = ex, ey, ez
        ksum[k] = s


def _neighbours(points, pos, reach) -> tuple[np.ndarray, np.ndarray]:
    """CSR lists (start, nbr) of the rows of ``pos`` within ``reach`` of each point."""
    from scipy.spatial import cKDTree

    pairs = cKDTree(points).sparse_distance_matrix(cKDTree(pos), reach, output_type="ndarray")
    rows = pairs["i"].astype(np.int64)
    order = np.argsort(rows, kind="stable")
    nbr = np.ascontiguousarray(pairs["j"][order].astype(np.int64))
    start = np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=len(points)))])
    return start, nbr


def taken_back(shape, cleared, eta, lat) -> np.ndarray:
    """The liquid's share of the gap a solid turned off the lattice leaves (an upright column,
    a meshed body, a tilted plate or box: ``shape`` with `volume_below`), as points Δ/2 off
    its surface.

    The lattice clipped Δ/2 off the body (`geometry.clear_of`) loses the points within Δ/2 of
    it, ``cleared``: against a face along the lattice, none that lay outside it; against a
    turned face, those of a layer Δ/2 deep on average, and the body reads larger than it is
    by that layer (a sphere of radius 5Δ, Archimedes' force +2.8 % packed). As many of the
    points outside it are taken back, the farthest from it first, as make the points it
    takes its own volume under the surface η, each moved out along the distance's gradient
    to Δ/2 off it."""
    half = 0.5 * min(lat.dx, lat.dz)
    d = shape.signed_distance(cleared, 2.0 * half)
    taken = d < half * (1.0 - 1e-6)
    if not taken.any():
        return np.zeros((0, 3))
    level = float(np.mean(eta(cleared[taken, 0], cleared[taken, 1])))
    n_add = int(taken.sum()) - int(round(shape.volume_below(level) / lat.volume))
    outside = np.flatnonzero(taken & (d > 0.0))
    pts = cleared[outside[np.argsort(-d[outside], kind="stable")[: max(n_add, 0)]]]
    eps = 1e-4 * half
    for _ in range(3):  # Newton on the distance: p + (Δ/2 − d) ∇d
        grad = np.column_stack([
            shape.signed_distance(pts + eps * e, 4.0 * half)
            - shape.signed_distance(pts - eps * e, 4.0 * half)
            for e in np.eye(3)
        ]) / (2.0 * eps)  # fmt: skip
        grad /= np.linalg.norm(grad, axis=1)[:, None]
        pts = pts + (half - shape.signed_distance(pts, 4.0 * half))[:, None] * grad
    return np.ascontiguousarray(pts)


def lattice_sum(lat, kid, h, dim) -> float:
    """S0 of (P2): Σ W over the unbounded lattice of spacings (Δx, Δy, Δz) about one of its
    points."""
    n = int(math.ceil(2.0 * h / min(lat.dx, lat.dz))) + 1
    k = np.arange(-n, n + 1, dtype=np.float64)
    ky = k if dim == 3 else np.zeros(1)
    g = np.meshgrid(k * lat.dx, ky * lat.dy, k * lat.dz, indexing="ij")
    r = np.sqrt(sum(c.ravel() ** 2 for c in g))
    return float(sum(kernel_w(kid, x, h, dim) for x in r[r < 2.0 * h]))


def relax(
    fpos, fvol, depth, bpos, bvol, bdepth, near_turned, clearance, lat, kid, h, dim, level=None
):
    """The liquid's positions and volumes (P1, P2) with its particles ``near_turned`` (within 2h
    of a turned face) relaxed, those at a ``depth`` under 2h held, or, where the mask ``level``
    holds, moved in the horizontal plane alone: at a flat free surface the support's cut is
    what E's vertical part holds, not the packing. The solids' particles (``bpos``, ``bvol``)
    at a ``bdepth`` under zero, above the still surface, are left out of the sums, as the air
    is: they hold no liquid (a dry wall particle's pressure is zero, `eos.pressures`), and
    counted, they would fill the support's cut on the solid's side alone, and E's horizontal
    part would push the liquid off the wall. A lattice against a flat wall is then a fixed
    point of (P1) up to the surface, as it is deeper. Returns (positions, volumes, the number
    moved). A step that would bring a particle nearer the solids than half a spacing
    (``clearance(points)``, the distance to the nearest solid) is not taken for it: beside a
    convex edge or corner of a solid, whose particles fill less of its support, E points away
    from the solid and the descent would pull it in. Nor is one that would take it further
    than h from its start, so that the particles within 2h + 1.2h of the moving ones at the
    start, the only ones the descent works on, hold every neighbour it meets."""
    from scipy.spatial import cKDTree

    deep = depth > 2.0 * h
    flat = near_turned & ~deep & (level if level is not None else False)
    free = near_turned & deep | flat
    if not free.any():
        return fpos, fvol, 0
    wet = bdepth >= 0.0
    bpos, bvol = bpos[wet], bvol[wet]
    every = np.concatenate([fpos, bpos])
    if dim == 2:
        every[:, 1] = 0.0
    start_pos = every[np.flatnonzero(free)]
    reach = cKDTree(every).query_ball_point(start_pos, 3.2 * h, return_sorted=False)
    region = np.unique(np.concatenate(reach)).astype(np.int64)
    pos = np.ascontiguousarray(every[region])
    vol = np.concatenate([fvol, bvol])[region]
    moving = np.flatnonzero(free[region[region < len(fpos)]]).astype(np.int64)
    grad, ksum = np.zeros((len(moving), 3)), np.zeros(len(moving))
    gap = 0.5 * min(lat.dx, lat.dz) * (1.0 - 1e-6)  # the lattice's own clearance (`clear_of`)
    flat = flat[np.flatnonzero(free)]  # of the moving ones
    ref = None
    for _ in range(MAX_ITER):
        if ref is None or np.abs(pos[moving] - ref).max() > 0.1 * h:
            ref = pos[moving].copy()
            start, nbr = _neighbours(ref, pos, 2.2 * h)
        _moment(pos, vol, moving, start, nbr, kid, h, dim, grad, ksum)
        if np.abs(grad).max() * h < TOL:
            break
        step = 0.5 * h * h * grad
        step[flat, 2] = 0.0
        trial = pos[moving] - step
        if dim == 2:
            trial[:, 1] = 0.0
        ok = clearance(trial) >= gap
        ok &= np.sum((trial - start_pos) ** 2, axis=1) < h * h
        pos[moving[ok]] = trial[ok]
    _moment(pos, vol, moving, start, nbr, kid, h, dim, grad, ksum)
    ids = region[moving]  # the moving particles' rows in fpos (the liquid comes first)
    out_vol = fvol.copy()
    # (P2), not within 2h of the free surface, where the support is cut by the air
    deep = ~flat
    out_vol[ids[deep]] = fvol[ids[deep]] * lattice_sum(lat, kid, h, dim) / ksum[deep]
    out = fpos.copy()
    out[ids] = pos[moving]
    if dim == 2:
        out[ids, 1] = fpos[ids, 1]
    return np.ascontiguousarray(out), out_vol, len(moving)
