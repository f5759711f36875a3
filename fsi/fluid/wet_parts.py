"""The boundary particles of a part wet on both faces (a scene's ``[[wet_part]]``: a gate, a
baffle, a plate standing in the liquid).

The part's thickness is filled with boundary particles, as SPHinXsys fills its elastic solids
and as the rigid plate obstacles are filled (`geometry.OrientedBox`): on a lattice fitted to the
plate (the liquid's spacing rounded to divide the length — in 3D the width and the height —
and the thickness), each particle's normal towards the nearer face. A plate thinner than the
kernel support cannot carry the kernel's full layers on each face without reaching into the
liquid on the other; filled, the particles behind one face are the other face's inner layers,
and the liquid on the two faces stays 2h apart as long as t ≥ (ceil(2 h/Δ) − 1) Δ (checked
by `fsi check`, as for an obstacle plate). The coupling binds every particle to the mid-line
with its signed distance d along the reference normal (|d| ≤ t/2), so both faces follow the
same beam (eq. 25); in 3D to the nearest point of the flat mid-surface, so both faces follow
the same shell, x = ξ + u + d θ × n0.

Where the part touches a wall of the tank (a weir clamped at the floor, spanning the width
between the side walls), the tank's boundary particles in its shadow — within its thickness,
beyond the touching edge, inside the wall's layers — are the part's continuation into the
wall: they take its side code and follow its edge (`fsi.structure.binding`: points beyond an
edge follow the edge); a deformable [[wall]] keeps its own. Left to the wall, they take the
liquid's push on the plate's edge columns: measured on scenes/gate_3d.toml at Δ = 10 mm
(W = 10 Δ, d = 12 Δ, at rest after 0.3 s), the weir carried 6.27 N against ρ g d² W / 2 =
7.06 N, the side walls' particles behind its edges 0.41 N and the floor's under its foot
0.36 N; with them it carries 7.03 N (−0.4 %) and its tip deflects 2.04 mm instead of 1.93 mm
(the Mindlin strip's 2.05 mm). The floor's share acts at a clamped edge, where it is a
reaction only.

Each wet part has its own side code, ``WET_CODE + i`` for the i-th [[wet_part]], so that
`FluidSolver.wall_particles` finds its particles by the part's name.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .boundaries import SIDES
from .geometry import OrientedBox, Wall

#: the side code of the first wet part (those of the tank and the obstacles lie below)
WET_CODE = max(SIDES.values()) + 1


#: how far end − start of a part given its normal may leave the plane, in |end − start|
PLANE_TOL = 1e-3


def _positive(v) -> np.ndarray:
    """v turned so that its component of largest magnitude is positive."""
    return v if v[np.argmax(np.abs(v))] > 0.0 else -v


def plate_frame(start, end, normal=None) -> np.ndarray | None:
    """The rows (e1, e2, n0) of a 3D part's flat mid-surface, the rectangle with the opposite
    corners ``start`` and ``end`` and its edges along e1 and e2; None where the corners do not
    span such a rectangle.

    ``normal`` None: the corners share exactly one coordinate, and the plate is normal to that
    axis, n0 = +e_x, +e_y or +e_z (horizontal). ``normal`` given: n0 = normal / |normal| (any
    direction: an inclined plate or gate), and end − start must lie in the plane to within
    `PLANE_TOL` of its length (a scene's rounded numbers; the mid-surface is then the plane
    through the corners' midpoint, each corner off it by half of (end − start)·n0). In either case
    e1 = ±(e_z × n0)/|e_z × n0| (e_x where n0 is vertical), turned so that its largest component
    is positive, and e2 = ±n0 × e1, turned up the plate (e2·e_z > 0) or, on a horizontal plate,
    like e1: the edges "left"/"right" lie at the lower/upper end along e1, "bottom"/"top" along
    e2 (on a vertical plate normal to x or y, left/right at the lower/upper horizontal coordinate
    and bottom/top at the lower/upper z; on a horizontal one left/right at the lower/upper x,
    bottom/top at the lower/upper y)."""
    a, b = np.asarray(start, float), np.asarray(end, float)
    d = b - a
    tol = 1e-12 * max(1.0, float(np.abs([a, b]).max()))
    if normal is None:
        same = np.abs(d) <= tol
        if same.sum() != 1:
            return None
        n0 = np.eye(3)[int(np.argmax(same))]
    else:
        n0 = np.asarray(normal, float)
        n0 = n0 / np.linalg.norm(n0)
        if abs(d @ n0) > PLANE_TOL * max(float(np.linalg.norm(d)), tol):
            return None
    e1 = np.cross([0.0, 0.0, 1.0], n0)
    e1 = _positive(e1 / np.linalg.norm(e1)) if np.linalg.norm(e1) > 1e-9 else np.eye(3)[0]
    e2 = np.cross(n0, e1)
    e2 = (e2 if e2[2] > 0.0 else -e2) if abs(e2[2]) > 1e-9 else _positive(e2)
    if min(abs(d @ e1), abs(d @ e2)) <= tol:
        return None
    return np.array([e1, e2, n0])


def plate_shape(wp, dim: int) -> OrientedBox:
    """The solid plate of a wet part: 2D, the box about its mid-line of half-sizes (L/2, ·, t/2)
    along (t0, e_y, n0); 3D, the box about its mid-surface of half-sizes (B/2, H/2, t/2) along
    the rows (e1, e2, n0) of :func:`plate_frame`, B and H its extents along e1 and e2."""
    a, b = np.asarray(wp.start, float), np.asarray(wp.end, float)
    if dim == 3:
        axes = plate_frame(a, b, wp.normal)
        d = b - a
        half = (0.5 * abs(d @ axes[0]), 0.5 * abs(d @ axes[1]), 0.5 * wp.thickness)
        return OrientedBox(0.5 * (a + b), half, axes, dim)
    length = float(np.linalg.norm(b - a))
    t0 = (b - a) / length
    n0 = np.cross([0.0, 1.0, 0.0], t0)
    axes = np.array([t0, [0.0, 1.0, 0.0], n0])
    return OrientedBox(0.5 * (a + b), (0.5 * length, 0.0, 0.5 * wp.thickness), axes, dim)


def shapes(scene) -> list[OrientedBox]:
    """The plates of the scene's wet parts, in their order."""
    return [plate_shape(wp, scene.dimension) for wp in scene.wet_parts]


def particles(plates, lat) -> list[Wall]:
    """The boundary particles of each plate (thickness filled), with its side code."""
    out = []
    for i, shape in enumerate(plates):
        w = shape.surface_particles(lat, layers=10**6)  # every particle of the thickness
        out.append(dataclasses.replace(w, side=np.full(len(w.pos), WET_CODE + i, np.int8)))
    return out


def claim_shadows(plates, container, pos, side, n_tank, reach, keep=()) -> np.ndarray:
    """The side codes ``side`` with the tank's particles (the first ``n_tank`` of ``pos``, those
    of the codes ``keep`` left alone: a deformable [[wall]] keeps its own) in each plate's
    shadow given the plate's code: within its thickness, beyond an in-plane edge
    of the plate that lies on the container's inner face, by less than ``reach`` (the wall's
    layers), and along that edge within the plate's extent, or beyond it by less than
    ``reach`` where the edge there touches a wall too (the corner of floor and side wall)
    (module docstring)."""
    out = side.copy()
    tank = (np.arange(len(pos)) < n_tank) & ~np.isin(side, np.asarray(keep, dtype=side.dtype))
    for i, p in enumerate(plates):
        q = p._local(pos)
        inplane = [k for k in (0, 1) if p.active[k]]
        scale = 1e-9 * max(1.0, float(np.abs(p.c).max() + p.e.max()))
        touch = {
            (k, sgn): container.signed_distance((p.c + sgn * p.e[k] * p.axes[k])[None])[0] > -scale
            for k in inplane
            for sgn in (-1.0, 1.0)
        }  # a free edge lies inside the liquid
        beyond = np.zeros(len(pos), dtype=bool)
        for (k, sgn), touching in touch.items():
            if not touching:
                continue
            run = sgn * q[:, k] - p.e[k]
            hit = (run > 0.0) & (run < reach)
            for j in inplane:
                if j != k:
                    lo = p.e[j] + (reach if touch[(j, -1.0)] else 0.0)
                    hi = p.e[j] + (reach if touch[(j, 1.0)] else 0.0)
                    hit &= (q[:, j] > -lo) & (q[:, j] < hi)
            beyond |= hit
        out[tank & (np.abs(q[:, 2]) < p.e[2]) & beyond] = WET_CODE + i
    return out


def codes(scene) -> dict[str, int]:
    """{wet part name: its side code}."""
    return {wp.name: WET_CODE + i for i, wp in enumerate(scene.wet_parts)}
