"""Shapes of the liquid's container and of the rigid bodies standing in it.

Every shape answers the same three questions, vectorised over points (N, 3):

- ``signed_distance(points, reach=None)``: the distance to the shape's surface, negative on
  the liquid's side for a container (inside the tank) and negative inside the solid for an
  obstacle; exact within ``reach`` of the surface and at least ``reach`` in magnitude beyond
  (a mesh's search then ends at ``reach``, by default eight spacings; the other shapes are
  exact everywhere);
- ``inside(points)``: ``signed_distance < 0``;
- ``surface_particles(lat, layers)``: the boundary particles that represent its wall, a
  `Wall` record of positions, normals, distances to the wall face, side codes and volumes.

Boundary particles follow the rule of the rectangular tank (`boundaries`): layer k (k = 1, 2,
..., ``layers``) lies (k − ½) Δ behind the wall face at the liquid's spacing Δ, so the first
fluid layer, half a spacing in front of the face, sees a full kernel support of wall. The
normal of a boundary particle is the unit vector from it to the nearest point of the liquid's
region (the wall face, an edge or a corner), its distance the length of that vector: the ghost
node x + 2 d n of mDBC (`mdbc`, English et al. 2022, eq. (a) there) lies as far in front of the
face as the particle lies behind it.

Shapes:

- `BoxTank`: 0 ≤ x ≤ L, 0 ≤ y ≤ W (3D), z ≥ 0, open at the top; the lattice particles of
  `boundaries.tank_boundary`.
- `CylinderTank`: an upright cylinder of radius R about the z axis, x² + y² ≤ R², z ≥ 0. The
  liquid and the walls sit on concentric rings of radius k Δr (Δr = R / (n + ½), n ≈ R/dx;
  one particle on the axis), each ring with round(2π k) particles, so that the wall is a true
  circle at the spacing of the liquid and every particle has the volume of its ring sector,
  2π k Δr² Δz / N_k: the liquid's particle volumes add up to π R² H exactly. The rings are
  no SPH equilibrium (about the axis least: the centre particle holds the disc r < Δr/2,
  π/4 Δr², a tenth less than the hexagon √3/2 Δr² its six neighbours leave it), so the
  liquid's columns are then relaxed in the horizontal plane under the run's kernel, the walls
  held, until the zeroth moment of the kernel gradient nearly vanishes at every column
  (`_relax_columns`, from |E| h ≈ 0.05 to 5e-4): unrelaxed, the
  liquid at rest rearranges in its first 0.1 s and, its density carried along by the
  continuity equation, reads 6–7 % below ρ g d on the axis at R/dx = 8 (measured).
- `MeshTank`: the inside of a closed, consistently oriented triangle surface (gmsh .msh, STL or
  any format meshio reads), on the Cartesian lattice fitted to the mesh's bounding box; the
  inside test is the parity of the crossings of a vertical ray (exact for a closed surface),
  the distance that to the nearest triangle (Ericson 2005, Real-Time Collision Detection,
  §5.1.5), searched in a uniform grid of triangles.
- Obstacles: `OrientedBox` (a box, or a plate/baffle of a given thickness), `CylinderObstacle`
  (upright) and `MeshObstacle`; their boundary particles fill the solid to ``layers`` spacings
  below its surface on a lattice fitted to the body, their normals point out of the solid.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit, prange

from .boundaries import SIDES, tank_boundary
from .kernels import WENDLAND, kernel_fac
from .linear_theory import XI1
from .mdbc import interface_geometry
from .particles import Lattice, fitted, fluid_block, make_lattice


@dataclass(frozen=True)
class Wall:
    """Boundary particles of a wall: positions (N, 3), unit normals towards the liquid (N, 3),
    distances to the wall face (N,), side codes (N,) int8 (`boundaries.SIDES`), volumes (N,)."""

    pos: np.ndarray
    normal: np.ndarray
    dist: np.ndarray
    side: np.ndarray
    vol: np.ndarray

    @staticmethod
    def join(walls) -> Wall:
        walls = [w for w in walls if len(w.pos)]
        if not walls:
            e = np.zeros((0, 3))
            return Wall(e, e.copy(), np.zeros(0), np.zeros(0, np.int8), np.zeros(0))
        return Wall(
            *(np.ascontiguousarray(np.concatenate([getattr(w, k) for w in walls])) for k in
              ("pos", "normal", "dist", "side", "vol"))
        )  # fmt: skip


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


# --------------------------------------------------------------------------------------------
# Containers


class BoxTank:
    """The rectangular tank 0 ≤ x ≤ L, 0 ≤ y ≤ W (3D), z ≥ 0 (open top) of height ``height``."""

    kind = "box"

    def __init__(self, length, width, height, dim):
        self.length, self.width, self.height, self.dim = length, width, height, dim

    def bounds(self):
        """(lo, hi) of the inner region up to the tank top (y = 0 in 2D)."""
        w = self.width if self.dim == 3 else 0.0
        return np.array([0.0, 0.0, 0.0]), np.array([self.length, w, self.height])

    def lattice(self, dx, depth) -> Lattice:
        return make_lattice(self.length, self.width, depth, dx, self.dim)

    def signed_distance(self, points, reach=None) -> np.ndarray:
        p = np.atleast_2d(points)
        x, y, z = p[:, 0], p[:, 1], p[:, 2]
        near = p.copy()
        near[:, 0] = np.clip(x, 0.0, self.length)
        near[:, 1] = np.clip(y, 0.0, self.width) if self.dim == 3 else y
        near[:, 2] = np.maximum(z, 0.0)
        out = np.sqrt(((p - near) ** 2).sum(axis=1))
        depth = np.minimum(np.minimum(x, self.length - x), z)
        if self.dim == 3:
            depth = np.minimum(depth, np.minimum(y, self.width - y))
        return np.where(out > 0.0, out, -depth)

    def inside(self, points) -> np.ndarray:
        return self.signed_distance(points) < 0.0

    def surface(self, kind, depth, amplitude):
        """η(x, y): flat, or the first mode H + A cos(πx/L) ("cosine", "first_mode")."""
        if kind in ("cosine", "first_mode"):
            return lambda x, y: depth + amplitude * np.cos(np.pi * np.asarray(x) / self.length)
        return lambda x, y: np.full(np.shape(x), depth, dtype=np.float64)

    def fluid(self, lat, eta, x1=None) -> tuple[np.ndarray, np.ndarray]:
        x1 = self.length if x1 is None else x1
        return fluid_block(lat, x1, self.width, lambda x: eta(x, 0.0))

    def surface_particles(self, lat, layers) -> Wall:
        pos, side = tank_boundary(lat, self.length, self.width, self.height, layers)
        normal, dist = interface_geometry(pos, self.length, self.width, self.dim)
        return Wall(pos, normal, dist, side, np.full(len(pos), lat.volume))


def _rings(k0, k1, dr):
    """(x, y, area) of the concentric rings k0 <= k < k1 of radius k dr: a particle at the
    centre (k = 0, the disc r < dr/2) and N_k = round(2π k) particles on ring k >= 1, each of
    the ring's sector area 2π k dr² / N_k (the annulus (k ± ½) dr); alternate rings turned by
    half a step so that no radial lines form. (Rings of radius (k + ½) dr, with three particles
    around the axis, leave the liquid there 20 % under-pressured after 0.05 s, measured.)"""
    k = np.arange(k0, k1)
    nk = np.maximum(np.rint(2.0 * np.pi * k).astype(np.int64), 1)
    ring = np.repeat(np.arange(len(k)), nk)
    first = np.concatenate([[0], np.cumsum(nk)[:-1]])
    j = np.arange(nk.sum()) - np.repeat(first, nk)
    theta = 2.0 * np.pi * (j + 0.5 * (k[ring] % 2)) / nk[ring]
    rr = k[ring] * dr
    area = np.where(k[ring] > 0, 2.0 * np.pi * rr * dr / nk[ring], 0.25 * np.pi * dr * dr)
    return rr * np.cos(theta), rr * np.sin(theta), area


@njit(cache=True)
def _projected_fac(kid, h, dz, nk, m):
    """(dW̃/dr)/r of the column kernel W̃(r) = Σ_k Δz W(√(r² + k² Δz²)), |k| <= nk, tabulated
    at m + 1 radii from 0 to 2h (linear interpolation between them is exact to ~1e-7)."""
    out = np.empty(m + 1)
    for i in range(m + 1):
        r2 = (2.0 * h * i / m) ** 2
        f = 0.0
        for k in range(-nk, nk + 1):
            f += dz * kernel_fac(kid, math.sqrt(r2 + (k * dz) ** 2), h, 3)
        out[i] = f
    return out


@njit(cache=True, parallel=True)
def _column_gradient(x, y, area, start, nbr, table, h, out):
    """E_i = Σ_j A_j ∇W̃(x_i − x_j) at every column i (neighbours nbr[start[i]:start[i+1]]): the
    horizontal zeroth moment of the kernel gradient over vertical columns of spacing Δz. In a
    liquid of uniform pressure p the momentum equation's pressure term pushes particle i by
    −2 p E_i / ρ (the terms of the layers above and below, ±k Δz, are even in k), so E = 0 is
    the columns' equilibrium."""
    m = table.shape[0] - 1
    for i in prange(x.shape[0]):
        ex, ey = 0.0, 0.0
        for q in range(start[i], start[i + 1]):
            j = nbr[q]
            rx, ry = x[i] - x[j], y[i] - y[j]
            u = math.sqrt(rx * rx + ry * ry) / (2.0 * h) * m
            if u >= m:
                continue
            c = int(u)
            f = table[c] + (u - c) * (table[c + 1] - table[c])
            ex += area[j] * f * rx
            ey += area[j] * f * ry
        out[i, 0] = ex
        out[i, 1] = ey


def _relax_columns(x, y, area, fixed, kid, h, dz, tol=5e-4, max_iter=500):
    """The columns (x, y) moved towards E_i = 0 (`_column_gradient`) at every column not
    ``fixed``, by gradient descent x ← x − ½ h² E, until |E_i| h < ``tol`` everywhere or after
    ``max_iter`` steps; neighbours searched again when a column has moved by a tenth of h.
    The rings start at |E| h ≈ 0.05 about the axis; the descent brings that to 5e-4 within a
    few hundred steps and then creeps (a slow drift of the rings about the axis), so it stops
    there: the spurious push left, 2 p |E|/ρ = 2 g d |E|, is 2 (d/h) |E| h of g at depth d,
    1 % of g for d = 10 h. The areas (the volumes) are kept: the liquid's stays π R² H."""
    from scipy.spatial import cKDTree

    xy = np.column_stack([x, y]).astype(np.float64)
    free = ~fixed
    table = _projected_fac(kid, h, dz, int(math.ceil(2.0 * h / dz)), 4096)
    grad = np.zeros((len(xy), 2))
    ref = None
    for _ in range(max_iter):
        if ref is None or np.abs(xy - ref).max() > 0.1 * h:
            ref = xy.copy()
            lists = cKDTree(xy).query_ball_point(xy, 2.2 * h, return_sorted=False)
            counts = np.array([len(v) for v in lists], dtype=np.int64)
            start = np.concatenate([[0], np.cumsum(counts)])
            nbr = np.concatenate(lists).astype(np.int64)
        px, py = np.ascontiguousarray(xy[:, 0]), np.ascontiguousarray(xy[:, 1])
        _column_gradient(px, py, area, start, nbr, table, h, grad)
        grad[fixed] = 0.0
        if np.abs(grad[free]).max() * h < tol:
            break
        xy -= 0.5 * h * h * grad
    return xy[:, 0].copy(), xy[:, 1].copy()


def _columns(x, y, area, eta, dz):
    """Vertical columns at (x, y) of n = round(η/Δz) particles at (k + ½) η/n (the column's
    spacing: a surface that is not flat is represented exactly, as in `particles.fluid_block`)."""
    e = eta(x, y)
    nz = np.maximum(np.rint(e / dz).astype(np.int64), 1)
    col = np.repeat(np.arange(len(x)), nz)
    first = np.concatenate([[0], np.cumsum(nz)[:-1]])
    k = np.arange(nz.sum()) - np.repeat(first, nz)
    dzc = (e / nz)[col]
    pos = np.column_stack([x[col], y[col], (k + 0.5) * dzc])
    return np.ascontiguousarray(pos), area[col] * dzc


class CylinderTank:
    """The upright cylindrical tank x² + y² ≤ R², z ≥ 0 (open top) of height ``height``."""

    kind = "cylinder"
    dim = 3

    def __init__(self, radius, height, kernel=WENDLAND, h=None):
        self.radius, self.height = radius, height
        self.kernel, self.h = kernel, h  # the run's (h None: 1.5 Δr), for the relaxation
        self._layouts = {}

    def bounds(self):
        r = self.radius
        return np.array([-r, -r, 0.0]), np.array([r, r, self.height])

    def lattice(self, dx, depth) -> Lattice:
        """Δr = R/(n + ½): n rings and the centre particle, the last ring Δr/2 off the wall."""
        dr = self.radius / (self.rings(dx) + 0.5)
        _, dz = fitted(depth, dx)
        return Lattice(dr, dr, dz, 3)

    def rings(self, dx) -> int:
        """n = floor(R/dx) rings about the centre particle (Δr = R/(n + ½) ≤ dx)."""
        return max(int(math.floor(self.radius / dx + 1e-9)), 1)

    def layout(self, lat, layers: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(x, y, area, ring) of the columns: the liquid's rings k <= n (ring −1 once relaxed,
        `_relax_columns`) and, held, the wall rings k = n + 1, ... that a kernel support
        reaches, and at least ``layers`` of them (kept: the liquid, the walls and the
        wall-deficit sums share it)."""
        dr = lat.dx
        h = 1.5 * dr if self.h is None else self.h
        reach = max(int(math.ceil(2.0 * h / dr)), layers)  # the wall rings n + 1 ... n + reach
        key = (lat.dx, lat.dz, reach)
        if key not in self._layouts:
            n = int(round(self.radius / dr - 0.5))
            x, y, area = _rings(0, n + 1 + reach, dr)
            ring = np.rint(np.hypot(x, y) / dr).astype(np.int64)
            liquid = ring <= n
            x, y = _relax_columns(x, y, area, ~liquid, self.kernel, h, lat.dz)
            self._layouts[key] = (x, y, area, np.where(liquid, -1, ring - n))
        return self._layouts[key]

    def signed_distance(self, points, reach=None) -> np.ndarray:
        p = np.atleast_2d(points)
        r = np.hypot(p[:, 0], p[:, 1])
        dr, dz = r - self.radius, -p[:, 2]
        out = np.hypot(np.maximum(dr, 0.0), np.maximum(dz, 0.0))
        return np.where(out > 0.0, out, np.maximum(dr, dz))

    def inside(self, points) -> np.ndarray:
        return self.signed_distance(points) < 0.0

    def surface(self, kind, depth, amplitude):
        """η(x, y): flat, or the first antisymmetric mode H + A J1(ξ1 r/R)/J1(ξ1) cos θ
        ("first_mode"; Ibrahim 2005, Liquid Sloshing Dynamics, eq. 2.37), A at the wall x = R."""
        if kind == "first_mode":
            from scipy.special import j1

            def eta(x, y):
                r = np.hypot(x, y)
                c = np.divide(x, r, out=np.zeros_like(r), where=r > 0)
                return depth + amplitude * j1(XI1 * r / self.radius) / j1(XI1) * c

            return eta
        return lambda x, y: np.full(np.shape(x), depth, dtype=np.float64)

    def fluid(self, lat, eta, x1=None) -> tuple[np.ndarray, np.ndarray]:
        x, y, area, ring = self.layout(lat)
        liquid = ring < 0
        return _columns(x[liquid], y[liquid], area[liquid], eta, lat.dz)

    def surface_particles(self, lat, layers) -> Wall:
        dz = lat.dz
        nzt = int(np.ceil(self.height / dz - 1e-9))
        xb, yb, ab, ring = self.layout(lat, layers)
        keep = ring <= layers  # the bottom: the liquid's columns and the wall rings below
        xb, yb, ab, ring = xb[keep], yb[keep], ab[keep], ring[keep]
        x, y, area = xb[ring > 0], yb[ring > 0], ab[ring > 0]  # the side wall, 0 <= z <= height
        zs = (np.arange(nzt) + 0.5) * dz
        side = np.column_stack([np.repeat(x, nzt), np.repeat(y, nzt), np.tile(zs, len(x))])
        vside = np.repeat(area, nzt) * dz
        zb = -(np.arange(layers) + 0.5) * dz
        bot = np.column_stack([np.tile(xb, layers), np.tile(yb, layers), np.repeat(zb, len(xb))])
        pos = np.ascontiguousarray(np.concatenate([side, bot]))
        codes = np.concatenate(
            [np.full(len(side), SIDES["wall"]), np.full(len(bot), SIDES["bottom"])]
        ).astype(np.int8)
        # the nearest point of the liquid's region {r <= R, z >= 0}
        r = np.hypot(pos[:, 0], pos[:, 1])
        scale = np.minimum(r, self.radius) / np.where(r > 0, r, 1.0)
        near = np.column_stack([pos[:, 0] * scale, pos[:, 1] * scale, np.maximum(pos[:, 2], 0)])
        v = near - pos
        d = np.sqrt((v * v).sum(axis=1))
        return Wall(
            pos, v / d[:, None], d, codes, np.concatenate([vside, np.tile(ab, layers) * dz])
        )


# --------------------------------------------------------------------------------------------
# Triangle surfaces: closedness, orientation, inside test and distance (Numba)


class MeshError(ValueError):
    """A surface mesh that cannot bound a region: the message says why."""


@dataclass(frozen=True)
class Surface:
    """A closed triangle surface: vertices (V, 3), triangles (T, 3) int64, oriented outwards."""

    vertices: np.ndarray
    triangles: np.ndarray

    @property
    def lo(self):
        return self.vertices.min(axis=0)

    @property
    def hi(self):
        return self.vertices.max(axis=0)

    def normals(self) -> np.ndarray:
        """The triangles' outward unit normals (T, 3)."""
        a, b, c = (self.vertices[self.triangles[:, i]] for i in range(3))
        n = np.cross(b - a, c - a)
        return n / np.linalg.norm(n, axis=1)[:, None]

    def volume_below(self, level: float) -> float:
        """The enclosed volume under the plane z = ``level``: by the divergence theorem with
        F = (0, 0, z − level) (∇·F = 1, and F·n = 0 on the plane's cut), the sum over the
        triangles' parts below the plane of ∫ (z − level) n_z dA = (z̄ − level) A_z, A_z the
        part's projected area (signed) and z̄ its centroid's height. A triangle cut by the plane
        leaves a triangle (one corner below) or a quadrilateral (two), split in two."""
        p = self.vertices[self.triangles]  # (T, 3 corners, 3)
        below = p[:, :, 2] < level

        def part(a, b, c):  # Σ (z̄ − level) A_z over the triangles abc (rows)
            az = 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1])
                        - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))  # fmt: skip
            return float((((a[:, 2] + b[:, 2] + c[:, 2]) / 3.0 - level) * az).sum())

        def cut(u, v):  # where the edge u → v crosses the plane
            t = ((level - u[:, 2]) / (v[:, 2] - u[:, 2]))[:, None]
            return u + t * (v - u)

        total = part(*(p[below.all(1), k] for k in range(3)))
        nb = below.sum(1)
        for count in (1, 2):
            rows = np.flatnonzero(nb == count)
            if len(rows) == 0:
                continue
            # turn each triangle's corners (keeping its orientation) so that corner 0 is the
            # odd one: below when one is, above when two are
            odd = below[rows] if count == 1 else ~below[rows]
            k = np.argmax(odd, axis=1)
            q = np.stack([p[rows, (k + i) % 3] for i in range(3)], axis=1)
            a, b, c = q[:, 0], q[:, 1], q[:, 2]
            ab, ac = cut(a, b), cut(a, c)
            if count == 1:
                total += part(a, ab, ac)
            else:  # b and c below: the quadrilateral ab, b, c, ac
                total += part(ab, b, c) + part(ab, c, ac)
        return total

    def volume(self) -> float:
        """Enclosed volume (divergence theorem over the triangles), > 0 when oriented outwards."""
        a, b, c = (self.vertices[self.triangles[:, i]] for i in range(3))
        return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def check_surface(vertices, triangles) -> Surface:
    """The surface with duplicate vertices merged (STL stores each facet's corners apart),
    oriented outwards; a MeshError if it is not closed (an edge not shared by exactly two
    triangles) or its triangles' orientations disagree (an edge run the same way by both)."""
    v = np.asarray(vertices, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64)
    if t.ndim != 2 or t.shape[1] != 3 or len(t) < 4:
        raise MeshError("needs at least four triangles")
    tol = 1e-9 * max(float(np.ptp(v, axis=0).max()), 1e-300)
    _, first, inverse = np.unique(np.rint(v / tol).astype(np.int64), axis=0, return_index=True,
                                  return_inverse=True)  # fmt: skip
    v, t = v[first], inverse.reshape(-1)[t]
    area2 = np.linalg.norm(np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]]), axis=1)
    t = t[area2 > 0.0]  # degenerate triangles bound nothing
    nv = np.int64(len(v))
    a, b = t.ravel(), np.roll(t, -1, axis=1).ravel()
    undirected, count = np.unique(np.minimum(a, b) * nv + np.maximum(a, b), return_counts=True)
    if np.any(count != 2):
        bad = int((count != 2).sum())
        e = undirected[count != 2][0]
        raise MeshError(
            f"is not closed: {bad} edge(s) not shared by exactly two triangles, e.g. the edge "
            f"{v[e // nv].tolist()} - {v[e % nv].tolist()}"
        )
    directed, dcount = np.unique(a * nv + b, return_counts=True)
    if np.any(dcount != 1):
        e = directed[dcount != 1][0]
        raise MeshError(
            f"has triangles whose normals disagree: {int((dcount != 1).sum())} edge(s) run the "
            f"same way by both of their triangles, e.g. {v[e // nv].tolist()} -> "
            f"{v[e % nv].tolist()}"
        )
    s = Surface(np.ascontiguousarray(v), np.ascontiguousarray(t))
    vol = s.volume()
    if vol == 0.0:
        raise MeshError("encloses no volume")
    if vol < 0.0:  # consistently inwards: turn every triangle
        s = Surface(s.vertices, np.ascontiguousarray(t[:, ::-1]))
    return s


@functools.lru_cache(maxsize=8)
def read_surface(path: str) -> Surface:
    """A closed surface from a mesh file (meshio: gmsh .msh, STL, OBJ, VTK, ...); quadrilaterals
    are split in two triangles. MeshError if unreadable, empty, open or inconsistent."""
    import meshio

    try:
        m = meshio.read(path)
    except Exception as err:  # meshio raises many kinds; the message says what it could not read
        raise MeshError(f"unreadable by meshio: {err}") from None
    tris = [c.data for c in m.cells if c.type == "triangle"]
    tris += [c.data[:, [0, 1, 2]] for c in m.cells if c.type == "quad"]
    tris += [c.data[:, [0, 2, 3]] for c in m.cells if c.type == "quad"]
    if not tris:
        raise MeshError("holds no triangles or quadrilaterals (a closed surface mesh is needed)")
    pts = np.asarray(m.points, dtype=np.float64)
    if pts.shape[1] == 2:
        raise MeshError("is two-dimensional; a closed surface in 3D is needed")
    return check_surface(pts[:, :3], np.concatenate(tris))


@njit(cache=True)
def _closest_on_triangle(p, a, b, c):
    """The point (x, y, z) of triangle abc nearest to p (Ericson 2005, §5.1.5, by Voronoi
    regions), in scalars: the array form allocated its differences and took its dot products
    through BLAS, four fifths of a meshed tank's set-up."""
    abx, aby, abz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    acx, acy, acz = c[0] - a[0], c[1] - a[1], c[2] - a[2]
    apx, apy, apz = p[0] - a[0], p[1] - a[1], p[2] - a[2]
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return a[0], a[1], a[2]
    bpx, bpy, bpz = p[0] - b[0], p[1] - b[1], p[2] - b[2]
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return b[0], b[1], b[2]
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return a[0] + v * abx, a[1] + v * aby, a[2] + v * abz
    cpx, cpy, cpz = p[0] - c[0], p[1] - c[1], p[2] - c[2]
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return c[0], c[1], c[2]
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return a[0] + w * acx, a[1] + w * acy, a[2] + w * acz
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return b[0] + w * (c[0] - b[0]), b[1] + w * (c[1] - b[1]), b[2] + w * (c[2] - b[2])
    den = 1.0 / (va + vb + vc)
    v, w = vb * den, vc * den
    return a[0] + abx * v + acx * w, a[1] + aby * v + acy * w, a[2] + abz * v + acz * w


@njit(cache=True)
def _bin_triangles(verts, tris, lo, cs, n, flat):
    """CSR lists of the triangles that reach each cell of the grid lo + cs·(i, j, k), i < n[0],
    ...: (start (cells + 1,), items). A triangle is listed in the cells of its bounding box
    whose centre lies within half the cell's diagonal of it (a long thin triangle does not
    fill its box); ``flat``: in projection on the x-y plane (the cells are columns), where a
    vertical triangle, which the vertical ray only grazes, is left out."""
    nt = tris.shape[0]
    ncell = n[0] * n[1] * n[2]
    count = np.zeros(ncell + 1, dtype=np.int64)
    half = 0.5 * math.sqrt((cs[0] ** 2 + cs[1] ** 2) + (0.0 if flat else cs[2] ** 2))
    items = np.empty(0, dtype=np.int64)
    fill = np.empty(0, dtype=np.int64)
    for pas in range(2):
        if pas == 1:
            for c in range(ncell):
                count[c + 1] += count[c]
            items = np.empty(count[ncell], dtype=np.int64)
            fill = count[:-1].copy()
        for t in range(nt):
            a, b, c3 = verts[tris[t, 0]].copy(), verts[tris[t, 1]].copy(), verts[tris[t, 2]].copy()
            if flat:
                a[2] = 0.0
                b[2] = 0.0
                c3[2] = 0.0
                if (b[0] - a[0]) * (c3[1] - a[1]) - (b[1] - a[1]) * (c3[0] - a[0]) == 0.0:
                    continue
            i0 = np.empty(3, np.int64)
            i1 = np.empty(3, np.int64)
            for d in range(3):
                tl = min(a[d], b[d], c3[d])
                th = max(a[d], b[d], c3[d])
                i0[d] = min(max(int((tl - lo[d]) / cs[d]), 0), n[d] - 1)
                i1[d] = min(max(int((th - lo[d]) / cs[d]), 0), n[d] - 1)
            centre = np.empty(3)
            for k in range(i0[2], i1[2] + 1):
                for j in range(i0[1], i1[1] + 1):
                    for i in range(i0[0], i1[0] + 1):
                        centre[0] = lo[0] + (i + 0.5) * cs[0]
                        centre[1] = lo[1] + (j + 0.5) * cs[1]
                        centre[2] = 0.0 if flat else lo[2] + (k + 0.5) * cs[2]
                        x, y, z = _closest_on_triangle(centre, a, b, c3)
                        dd = (x - centre[0]) ** 2 + (y - centre[1]) ** 2 + (z - centre[2]) ** 2
                        if math.sqrt(dd) > half * (1.0 + 1e-9):
                            continue
                        cell = i + n[0] * (j + n[1] * k)
                        if pas == 0:
                            count[cell + 1] += 1
                        else:
                            items[fill[cell]] = t
                            fill[cell] += 1
    return count, items


@njit(cache=True, parallel=True)
def _nearest(points, verts, tris, tlo, thi, start, items, lo, cs, n, reach, out_d, out_q,
             out_t):  # fmt: skip
    """Distance to the nearest triangle within ``reach`` (inf beyond), that point and that
    triangle (−1 beyond); a triangle whose bounding box (tlo, thi) lies farther than the best
    so far is skipped."""
    for q in prange(points.shape[0]):
        p = points[q]
        best = reach * reach * (1.0 + 1e-12)
        bq = np.zeros(3)
        bt = -1
        i0 = np.empty(3, np.int64)
        i1 = np.empty(3, np.int64)
        for d in range(3):
            i0[d] = max(int((p[d] - reach - lo[d]) / cs[d]), 0)
            i1[d] = min(int((p[d] + reach - lo[d]) / cs[d]), n[d] - 1)
        for k in range(i0[2], i1[2] + 1):
            for j in range(i0[1], i1[1] + 1):
                for i in range(i0[0], i1[0] + 1):
                    c = i + n[0] * (j + n[1] * k)
                    for s in range(start[c], start[c + 1]):
                        t = items[s]
                        box = 0.0
                        for d in range(3):
                            gap = max(tlo[t, d] - p[d], p[d] - thi[t, d], 0.0)
                            box += gap * gap
                        if box >= best:
                            continue
                        x, y, z = _closest_on_triangle(
                            p, verts[tris[t, 0]], verts[tris[t, 1]], verts[tris[t, 2]]
                        )
                        d2 = (x - p[0]) ** 2 + (y - p[1]) ** 2 + (z - p[2]) ** 2
                        if d2 < best:
                            best = d2
                            bq[0], bq[1], bq[2] = x, y, z
                            bt = t
        out_d[q] = math.sqrt(best) if best <= reach * reach else np.inf
        out_q[q] = bq
        out_t[q] = bt


@njit(cache=True)
def _edge(ax, ay, bx, by, px, py):
    """cross(b − a, p − a) computed on the edge's endpoints in a canonical order, so that the
    two triangles of a shared edge get bitwise opposite values (no double or missed count)."""
    if ax < bx or (ax == bx and ay < by):
        return (bx - ax) * (py - ay) - (by - ay) * (px - ax)
    return -((ax - bx) * (py - by) - (ay - by) * (px - bx))


@njit(cache=True)
def _counts(es, sg, ux, uy, vx, vy):
    """Whether a point at edge function ``es`` = sg·cross(v − u, p − u) (> 0 inside the
    triangle, of projected orientation sg) of its edge u → v counts as inside. A point on the
    edge (es = 0) is decided as the point p + ε (1, δ) would be, ε ≫ δ infinitesimal: the
    edge function's change along (1, δ) is −(v_y − u_y) + δ (v_x − u_x). That point lies off
    every edge, so of two triangles sharing an edge (or of a fan about a vertex) that overlap
    nowhere in projection exactly one holds it."""
    if es != 0.0:
        return es > 0.0
    lean = -(vy - uy) if vy != uy else vx - ux
    return lean * sg > 0.0


@njit(cache=True, parallel=True)
def _parity(cols, first, zs, verts, tris, start, items, lo, cs, n, out):
    """out[q] = True where the vertical ray up from point q crosses the surface an odd number
    of times (inside a closed surface). The points come by vertical columns: column c at
    (x, y) = cols[c] holds the heights zs[first[c]:first[c + 1]], so that the crossings of a
    column are found once for all its points. A crossing at an edge or vertex is counted for
    one of its triangles only (`_counts`); a vertical triangle, which the ray only grazes, is
    not counted."""
    for c in prange(cols.shape[0]):
        px, py = cols[c, 0], cols[c, 1]
        i = min(max(int((px - lo[0]) / cs[0]), 0), n[0] - 1)
        j = min(max(int((py - lo[1]) / cs[1]), 0), n[1] - 1)
        cell = i + n[0] * j
        hits = np.empty(start[cell + 1] - start[cell])
        nh = 0
        for s in range(start[cell], start[cell + 1]):
            t = items[s]
            a, b, cc = verts[tris[t, 0]], verts[tris[t, 1]], verts[tris[t, 2]]
            e0 = _edge(a[0], a[1], b[0], b[1], px, py)
            e1 = _edge(b[0], b[1], cc[0], cc[1], px, py)
            e2 = _edge(cc[0], cc[1], a[0], a[1], px, py)
            area = e0 + e1 + e2
            if area == 0.0:
                continue
            sg = 1.0 if area > 0 else -1.0
            if not (
                _counts(e0 * sg, sg, a[0], a[1], b[0], b[1])
                and _counts(e1 * sg, sg, b[0], b[1], cc[0], cc[1])
                and _counts(e2 * sg, sg, cc[0], cc[1], a[0], a[1])
            ):
                continue
            # barycentric weights of a, b, c: the heights of the crossing
            hits[nh] = (e1 * a[2] + e2 * b[2] + e0 * cc[2]) / area
            nh += 1
        zc = np.sort(hits[:nh])
        for q in range(first[c], first[c + 1]):
            above = nh - np.searchsorted(zc, zs[q], side="right")
            out[q] = above % 2 == 1


class _TriangleIndex:
    """The uniform grids of a surface's triangles: 3D for the distance, 2D columns for the ray."""

    def __init__(self, surface: Surface, cell: float):
        v, t = surface.vertices, surface.triangles
        self.v, self.t = v, t
        self.tlo, self.thi = v[t].min(axis=1), v[t].max(axis=1)
        self.lo = surface.lo - 1e-9
        span = surface.hi - surface.lo + 2e-9
        self.n = np.maximum(np.ceil(span / cell).astype(np.int64), 1)
        self.n = np.minimum(self.n, 128)  # at most 128³ cells
        self.cs = span / self.n
        self.start, self.items = _bin_triangles(v, t, self.lo, self.cs, self.n, False)
        # the ray's columns as fine as the triangles' own size across (at most 1024²): a
        # point's ray is tested against every triangle listed in its column, and columns of
        # the 3D cells (2 Δ across) listed 164 of a small body's triangles (the held sphere,
        # R = 5 Δ, 5 120 facets, 6 x 6 columns; 13 in 30 x 30), a point of the packing's
        # scattered liquid each, a third of that set-up
        across = np.median((self.thi - self.tlo)[:, :2].max(axis=1))
        n2 = np.ones(3, dtype=np.int64)
        n2[:2] = np.clip(np.ceil(span[:2] / max(across, 1e-300)), self.n[:2], 1024)
        cs2 = span / n2
        self.n2, self.cs2 = n2, cs2
        self.start2, self.items2 = _bin_triangles(v, t, self.lo, cs2, n2, True)

    def inside(self, points) -> np.ndarray:
        """Parity of the vertical ray, the points grouped by (x, y) column (a lattice's columns
        share their crossings)."""
        p = np.ascontiguousarray(np.atleast_2d(points), dtype=np.float64)
        if len(p) == 0:
            return np.zeros(0, dtype=bool)
        order = np.lexsort((p[:, 2], p[:, 1], p[:, 0]))
        ps = p[order]
        new = np.ones(len(ps), dtype=bool)
        new[1:] = (ps[1:, 0] != ps[:-1, 0]) | (ps[1:, 1] != ps[:-1, 1])
        first = np.append(np.flatnonzero(new), len(ps))
        cols = np.ascontiguousarray(ps[first[:-1], :2])
        zs = np.ascontiguousarray(ps[:, 2])
        out_sorted = np.zeros(len(p), dtype=np.bool_)
        _parity(cols, first, zs, self.v, self.t, self.start2, self.items2, self.lo, self.cs2,
                self.n2, out_sorted)  # fmt: skip
        out = np.empty(len(p), dtype=bool)
        out[order] = out_sorted
        return out

    def signed_distance(self, points, reach) -> np.ndarray:
        """The distance to the surface, negative inside, exact up to ``reach`` and ±reach
        beyond (a mesh shape's, by default eight spacings)."""
        d, _, _ = self.nearest(points, reach)
        d = np.minimum(d, reach)
        return np.where(self.inside(points), -d, d)

    def nearest(self, points, reach) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(distance, nearest surface point, its triangle) within ``reach`` (distance inf and
        triangle −1 beyond)."""
        p = np.ascontiguousarray(np.atleast_2d(points), dtype=np.float64)
        d, q, t = np.empty(len(p)), np.empty_like(p), np.empty(len(p), dtype=np.int64)
        grid = (self.start, self.items, self.lo, self.cs, self.n)
        _nearest(p, self.v, self.t, self.tlo, self.thi, *grid, float(reach), d, q, t)
        return d, q, t


def _lattice_points(lo, hi, d, pad, dim=3):
    """Lattice points lo + (i + ½) d of the box [lo − pad d, hi + pad d] (y = 0 in 2D)."""
    axes = []
    for k in range(3):
        if dim == 2 and k == 1:
            axes.append(np.zeros(1))
            continue
        n = int(round((hi[k] - lo[k]) / d[k]))
        axes.append(lo[k] + (np.arange(-pad, n + pad) + 0.5) * d[k])
    g = np.meshgrid(*axes, indexing="ij")
    return np.column_stack([a.ravel() for a in g])


def _mid_shell(pts, near, dist, step):
    """(points, depths): each point ``dist`` from its nearest surface point ``near``, k s ≤ d
    < (k + 1) s with s = ``step``, moved along the line from ``near`` to the middle of its
    shell, depth (k + ½) s (a flat wall's particles stand there behind its face)."""
    depth = (np.floor(dist / step) + 0.5) * step
    return near + (pts - near) * (depth / dist)[:, None], depth


def turned_off_the_lattice(normals) -> np.ndarray:
    """Whether each unit vector (a row: a face's normal, a box's axis) is turned off the
    lattice's axes, more than one of its components nonzero (the lattice's points do not
    stand in layers parallel to such a face)."""
    return np.count_nonzero(np.abs(normals) > 1e-9, axis=1) > 1


def _barycentric(q, a, b, c) -> np.ndarray:
    """Barycentric weights (n, 3) of the points q in the triangles abc (rows)."""
    v0, v1, v2 = b - a, c - a, q - a
    d00, d01, d11 = (v0 * v0).sum(1), (v0 * v1).sum(1), (v1 * v1).sum(1)
    d20, d21 = (v2 * v0).sum(1), (v2 * v1).sum(1)
    den = d00 * d11 - d01 * d01
    wb = (d11 * d20 - d01 * d21) / den
    wc = (d00 * d21 - d01 * d20) / den
    return np.column_stack([1.0 - wb - wc, wb, wc])


class MeshTank:
    """The inside of a closed surface; the liquid filled to ``fill_depth`` above its lowest
    point. Its boundary particles come from the lattice fitted to the mesh's bounding box: the
    points outside the surface within ``layers`` lattice steps of an inside point along each
    axis (the box tank's rule, its edges and corners filled; the whole surface, lid included).

    A flat wall's particles stand at depths (k + ½) s behind its face, and the dynamic
    boundary's face lies s/2 beyond the outermost layer. The lattice points outside a face
    turned off the lattice lie at every depth from 0 to s, so the outermost stand nearer the
    liquid than s/2 and the container reads smaller than it is (as a meshed body read larger,
    `MeshObstacle`). So each point whose nearest surface point lies on a face (inside one
    triangle, or on an edge or vertex where the surface turns by less than ``SMOOTH`` degrees,
    as between the facets of a meshed cylinder) is moved along the direction to that point to
    the middle of its shell, depth (k + ½) s_n, with s_n the lattice's step along the face
    normal n, 1/|(n_x/Δx, n_y/Δy, n_z/Δz)| (Δx along x). Faces along the lattice keep their
    points, whose depths are (k + ½) s_n already; and so do the points whose nearest surface
    point is a sharp edge or corner (a box's, the rim where a cylinder's wall meets its
    floor), which the lattice fills as the box tank's corners are filled. On a 96-gon
    cylinder of R = 10Δ the mantle's particles then lie within 0.005 Δ of their shells (the
    polygon's own departure from the circle), no two nearer than 0.52 Δ.

    The liquid is the lattice's points inside, at least Δ/2 off the wall (`fluid`); against a
    turned face that leaves a gap Δ/2 deep on average, whose share of the liquid the packing
    takes back (`gap_points`, `fsi.fluid.packing`).
    """

    kind = "mesh"
    dim = 3
    SMOOTH = 30.0  # [deg] an edge or vertex where the surface turns by less is part of a face

    def __init__(self, surface: Surface, spacing: float):
        self.mesh = surface
        self.index = _TriangleIndex(surface, 2.0 * spacing)
        self.reach = 8.0 * spacing
        self.height = float(surface.hi[2] - surface.lo[2])
        self.normals = surface.normals()
        self.sharp_edge, self.sharp_vertex = self._sharp()
        # the faces turned off the lattice (the liquid is packed against them, `packing`)
        turned = turned_off_the_lattice(self.normals)
        self.turned = (
            _TriangleIndex(Surface(surface.vertices, surface.triangles[turned]), 2.0 * spacing)
            if turned.any()
            else None
        )
        self._kept = None  # the last `_liquid`: (lattice, surface, its answer)

    def _sharp(self) -> tuple[np.ndarray, np.ndarray]:
        """(T, 3) whether edge k of each triangle (its vertices k, k + 1) is sharp: its two
        triangles' normals more than SMOOTH apart; (V,) whether a vertex ends a sharp edge."""
        t, n = self.mesh.triangles, self.normals
        nv = np.int64(len(self.mesh.vertices))
        a, b = t, np.roll(t, -1, axis=1)
        key = (np.minimum(a, b) * nv + np.maximum(a, b)).ravel()
        order = np.argsort(key, kind="stable")  # a closed surface: each edge twice, adjacent
        first, second = order[0::2] // 3, order[1::2] // 3
        sharp_pair = (n[first] * n[second]).sum(1) < math.cos(math.radians(self.SMOOTH))
        sharp = np.zeros(key.shape, dtype=bool)
        sharp[order[0::2]] = sharp_pair
        sharp[order[1::2]] = sharp_pair
        vertex = np.zeros(nv, dtype=bool)
        vertex[a.ravel()[sharp]] = True
        vertex[b.ravel()[sharp]] = True
        return sharp.reshape(t.shape), vertex

    def on_face(self, near, tri) -> np.ndarray:
        """Whether each surface point ``near`` (on triangle ``tri``) lies on a face: inside its
        triangle, or on an edge or vertex that is not sharp (`_sharp`)."""
        t = self.mesh.triangles[tri]
        v = self.mesh.vertices
        w = _barycentric(near, v[t[:, 0]], v[t[:, 1]], v[t[:, 2]])
        zero = w < 1e-7
        nz = zero.sum(axis=1)
        out = nz == 0
        one = np.flatnonzero(nz == 1)  # on the edge opposite the vertex j: edge (j + 1) % 3
        j = np.argmax(zero[one], axis=1)
        out[one] = ~self.sharp_edge[tri[one], (j + 1) % 3]
        two = np.flatnonzero(nz >= 2)  # at the vertex of the largest weight
        i = np.argmax(w[two], axis=1)
        out[two] = ~self.sharp_vertex[t[two, i]]
        return out

    def bounds(self):
        return self.mesh.lo.copy(), self.mesh.hi.copy()

    def lattice(self, dx, depth) -> Lattice:
        span = self.mesh.hi - self.mesh.lo
        return Lattice(*(fitted(s, dx)[1] for s in span), 3)

    def signed_distance(self, points, reach=None) -> np.ndarray:
        return self.index.signed_distance(points, self.reach if reach is None else reach)

    def turned_distance(self, points, reach) -> np.ndarray:
        """The distance to the faces turned off the lattice within ``reach`` (inf beyond)."""
        if self.turned is None:
            return np.full(len(points), np.inf)
        return self.turned.nearest(points, reach)[0]

    def inside(self, points) -> np.ndarray:
        return self.index.inside(points)

    def surface(self, kind, depth, amplitude):
        z0 = float(self.mesh.lo[2])
        return lambda x, y: np.full(np.shape(x), z0 + depth, dtype=np.float64)

    def _liquid(self, lat, eta) -> tuple[np.ndarray, np.ndarray]:
        """The lattice's points inside under the surface η, and their distances to the wall
        (up to Δx; inf beyond); kept for the last lattice and surface, which `fluid` and
        `gap_points` ask for in turn (a ray and a nearest-point query for each of the
        lattice's points in the bounding box: 0.6 s of a 10⁶-particle tank's set-up)."""
        if self._kept is not None and self._kept[0] == lat and self._kept[1] is eta:
            return self._kept[2]
        lo, hi = self.bounds()
        pts = _lattice_points(lo, hi, (lat.dx, lat.dy, lat.dz), 0)
        pts = pts[pts[:, 2] < eta(pts[:, 0], pts[:, 1])]
        pts = pts[self.index.inside(pts)]
        d, _, _ = self.index.nearest(pts, lat.dx)
        self._kept = (lat, eta, (pts, d))
        return pts, d

    def fluid(self, lat, eta, x1=None) -> tuple[np.ndarray, np.ndarray]:
        """The lattice's points in the liquid at least Δ/2 off the wall."""
        pts, d = self._liquid(lat, eta)
        pts = pts[d >= 0.5 * min(lat.dx, lat.dy, lat.dz) * (1.0 - 1e-6)]
        return np.ascontiguousarray(pts), np.full(len(pts), lat.volume)

    def gap_points(self, lat, eta) -> np.ndarray:
        """The liquid's share of the staircase's gap along the turned faces (`fsi.fluid.packing`),
        as points moved along the normal to Δ/2 off the wall.

        `fluid` leaves the lattice's points nearer than Δ/2 to the wall out: against a face
        turned off the lattice the gap that leaves is Δ/2 deep on average, and the liquid's
        volume falls short by that layer (a cylinder of R = 8Δ by 14.5 %). As many of those
        points are taken back, the ones farthest from the wall first, as bring the lattice's
        volume nearest to the mesh's volume under the (flat) surface, `Surface.volume_below`.
        Each goes out along the line from its nearest surface point, which the triangle index
        gives at hand; a body's gap points (`fsi.fluid.packing.taken_back`) take Newton steps
        on its distance alone, whose gradient by central differences would cost this 21
        queries where it takes 3 (a five times slower set-up of the gap points, measured)."""
        if self.turned is None:
            return np.zeros((0, 3))
        pts, d = self._liquid(lat, eta)
        half = 0.5 * min(lat.dx, lat.dy, lat.dz)
        gap = (d > 0.0) & (d < half * (1.0 - 1e-6))
        level = float(eta(np.zeros(1), np.zeros(1))[0])
        n_add = int(round(self.mesh.volume_below(level) / lat.volume)) - int((~gap).sum())
        pts, d = pts[gap], d[gap]
        turned = self.turned_distance(pts, half) < half  # beside a turned face
        pts, d = pts[turned], d[turned]
        pts = pts[np.argsort(-d, kind="stable")[: max(n_add, 0)]]
        for _ in range(3):  # moved off an edge, a point may come nearer the faces beside it
            dist, q, _ = self.index.nearest(pts, lat.dx)
            pts = q + (pts - q) * (np.maximum(dist, half) / dist)[:, None]
        return np.ascontiguousarray(pts)

    def surface_particles(self, lat, layers) -> Wall:
        """The band of lattice points outside the surface (class docstring), those in front of
        a face moved to the middle of their shells."""
        from scipy.ndimage import binary_dilation

        lo, hi = self.bounds()
        d = np.array([lat.dx, lat.dy, lat.dz])
        shape = tuple(int(round((hi[k] - lo[k]) / d[k])) + 2 * layers for k in range(3))
        pts = _lattice_points(lo, hi, d, layers)
        inside = self.index.inside(pts)
        cube = np.ones((2 * layers + 1,) * 3, dtype=bool)
        band = binary_dilation(inside.reshape(shape), structure=cube).ravel() & ~inside
        pts = pts[band]
        reach = math.sqrt(3.0) * layers * d.max()
        dist, near, tri = self.index.nearest(pts, reach)
        face = (dist > 0.0) & self.on_face(near, tri)
        step = 1.0 / np.linalg.norm(self.normals[tri[face]] / d, axis=1)  # s_n
        moved, depth = _mid_shell(pts[face], near[face], dist[face], step)
        keep = np.ones(len(pts), dtype=bool)
        keep[np.flatnonzero(face)[depth > layers * step]] = False  # beyond the last shell
        pts[face] = moved
        pts = pts[keep]
        # the moved points' distance and normal (the nearest face may be another one)
        dist, near, _ = self.index.nearest(pts, reach)
        normal = (near - pts) / dist[:, None]
        side = np.where(normal[:, 2] > 0.7, SIDES["bottom"], SIDES["wall"]).astype(np.int8)
        return Wall(np.ascontiguousarray(pts), normal, dist, side, np.full(len(pts), lat.volume))


# --------------------------------------------------------------------------------------------
# Obstacles: rigid solids in the liquid, fixed to the tank


class OrientedBox:
    """A box of half-sizes ``half`` along the unit ``axes`` (rows) about ``centre``: an obstacle
    box (the axes x, y, z) or a plate/baffle (axes e1, e2 in its plane and its normal n, the
    third half-size half its thickness). In 2D the axis along y is dropped."""

    def __init__(self, centre, half, axes, dim):
        self.c = np.asarray(centre, dtype=np.float64)
        self.e = np.asarray(half, dtype=np.float64)
        self.axes = np.asarray(axes, dtype=np.float64)
        self.dim = dim
        self.active = np.ones(3, dtype=bool)
        if dim == 2:
            self.active = np.abs(self.axes[:, 1]) < 0.5  # the axis along y lies out of plane

    def _local(self, points):
        return (np.atleast_2d(points) - self.c) @ self.axes.T

    def signed_distance(self, points, reach=None) -> np.ndarray:
        q = np.abs(self._local(points)) - self.e
        q = q[:, self.active]
        out = np.sqrt((np.maximum(q, 0.0) ** 2).sum(axis=1))
        return out + np.minimum(q.max(axis=1), 0.0)

    def inside(self, points) -> np.ndarray:
        return self.signed_distance(points) < 0.0

    def corners(self) -> np.ndarray:
        s = np.array(np.meshgrid(*([[-1.0, 1.0]] * 3), indexing="ij")).reshape(3, -1).T
        s[:, ~self.active] = 0.0
        return self.c + (s * self.e) @ self.axes

    #: the six faces as cycles of the corners numbered 4 i + 2 j + k by their signs (i, j, k)
    #: (0: −, 1: +) along the axes, each outward in a right-handed frame
    FACES = ((0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3))

    def volume_below(self, level: float) -> float:
        """The box's volume under the plane z = ``level`` (in 2D its area there, one unit deep
        along y, the depth of the lattice's particle volume Δx·1·Δz), from its 12 outward
        triangles (`Surface.volume_below`)."""
        s = np.array(np.meshgrid(*([[-1.0, 1.0]] * 3), indexing="ij")).reshape(3, -1).T
        verts = self.c + (s * np.where(self.active, self.e, 0.5)) @ self.axes
        tris = np.array([t for a, b, c, d in self.FACES for t in ((a, b, c), (a, c, d))], np.int64)
        if np.linalg.det(self.axes) < 0.0:  # a left-handed frame turns every face inwards
            tris = tris[:, ::-1]
        return Surface(verts, tris).volume_below(level)

    def surface_particles(self, lat, layers) -> Wall:
        spacing = min(lat.dx, lat.dz)
        axes = []
        for k in range(3):
            if not self.active[k]:
                axes.append(np.zeros(1))
                continue
            n, s = fitted(2.0 * self.e[k], spacing)
            axes.append(-self.e[k] + (np.arange(n) + 0.5) * s)
        g = np.meshgrid(*axes, indexing="ij")
        q = np.column_stack([a.ravel() for a in g])
        depth = (self.e - np.abs(q))[:, self.active]
        q = q[depth.min(axis=1) < layers * spacing]
        depth = self.e - np.abs(q)
        depth[:, ~self.active] = np.inf
        k = depth.argmin(axis=1)  # the nearest face: along axis k, to the side of q
        rows = np.arange(len(q))
        dist = depth[rows, k]
        nloc = np.zeros_like(q)
        nloc[rows, k] = np.sign(q[rows, k])
        pos = self.c + q @ self.axes
        normal = nloc @ self.axes
        side = np.full(len(q), SIDES["obstacle"], dtype=np.int8)
        return Wall(np.ascontiguousarray(pos), np.ascontiguousarray(normal), dist, side,
                    np.full(len(q), lat.volume))  # fmt: skip


def plate_axes(normal) -> np.ndarray:
    """(e1, e2, n) of a plate of unit normal n: e1 = z × n horizontal (x if n is vertical),
    e2 = n × e1 (up the plate for a vertical one)."""
    n = _unit(normal)
    e1 = np.cross([0.0, 0.0, 1.0], n)
    e1 = _unit(e1) if np.linalg.norm(e1) > 1e-9 else np.array([1.0, 0.0, 0.0])
    return np.array([e1, np.cross(n, e1), n])


class CylinderObstacle:
    """An upright solid cylinder (a column) of radius R and height Hc about ``centre`` (3D)."""

    def __init__(self, centre, radius, height):
        self.c = np.asarray(centre, dtype=np.float64)
        self.radius, self.height = radius, height

    def signed_distance(self, points, reach=None) -> np.ndarray:
        p = np.atleast_2d(points) - self.c
        dr = np.hypot(p[:, 0], p[:, 1]) - self.radius
        dz = np.abs(p[:, 2]) - 0.5 * self.height
        out = np.hypot(np.maximum(dr, 0.0), np.maximum(dz, 0.0))
        return out + np.minimum(np.maximum(dr, dz), 0.0)

    def inside(self, points) -> np.ndarray:
        return self.signed_distance(points) < 0.0

    def volume_below(self, level: float) -> float:
        """The column's volume under the plane z = ``level``."""
        wet = min(max(level - (self.c[2] - 0.5 * self.height), 0.0), self.height)
        return math.pi * self.radius**2 * wet

    def corners(self) -> np.ndarray:
        th = np.linspace(0.0, 2.0 * np.pi, 72, endpoint=False)
        ring = np.column_stack([self.radius * np.cos(th), self.radius * np.sin(th)])
        top = np.column_stack([ring, np.full(len(th), 0.5 * self.height)])
        bot = np.column_stack([ring, np.full(len(th), -0.5 * self.height)])
        return self.c + np.concatenate([top, bot])

    def surface_particles(self, lat, layers) -> Wall:
        n = max(int(math.floor(self.radius / lat.dx + 1e-9)), 1)
        dr = self.radius / (n + 0.5)  # the outer ring Δr/2 inside the surface
        x, y, area = _rings(0, n + 1, dr)
        nz, dz = fitted(self.height, lat.dz)
        zs = -0.5 * self.height + (np.arange(nz) + 0.5) * dz
        q = np.column_stack([np.repeat(x, nz), np.repeat(y, nz), np.tile(zs, len(x))])
        vol = np.repeat(area, nz) * dz
        r = np.hypot(q[:, 0], q[:, 1])
        radial, axial = self.radius - r, 0.5 * self.height - np.abs(q[:, 2])
        keep = np.minimum(radial, axial) < layers * min(dr, dz)
        q, vol, r, radial, axial = q[keep], vol[keep], r[keep], radial[keep], axial[keep]
        side_face = radial <= axial
        normal = np.zeros_like(q)
        normal[side_face, 0] = q[side_face, 0] / r[side_face]
        normal[side_face, 1] = q[side_face, 1] / r[side_face]
        normal[~side_face, 2] = np.sign(q[~side_face, 2])
        dist = np.where(side_face, radial, axial)
        side = np.full(len(q), SIDES["obstacle"], dtype=np.int8)
        return Wall(np.ascontiguousarray(self.c + q), normal, dist, side, vol)


def _even_shells(index, normals, pts, k, tri, cells, s, d, layers):
    """The particles ``pts`` inside a body bounded by a triangle surface (``index``, its
    outward ``normals``), each in shell ``k`` (k s ≤ depth < (k + 1) s, moved to its
    middle by `_mid_shell`) below triangle ``tri``, with each shell made even in number and
    place. ``cells``: (centre, depth, triangle) of the lattice's cells about the surface,
    the depth positive inside.

    Moved to the middle of its shell, each lattice point keeps its place along the face,
    so a shell holds the lattice points of a slab one step thick, whose count departs from
    its volume as the lattice-point count of a sphere does from its volume: the two shells
    of a sphere of radius 5Δ held +6.5 and −7.1 %, of 10Δ −2.0 and +3.0 %, their nearest
    neighbours down to 0.35 Δ. So each shell takes N = round(Σ n_c / M³) particles: each
    cell split into M³ = 27 sub-cells, and n_c those whose depth d_c − o·n (o a point of
    the sub-cell, drawn at random in it, the face taken as flat across a cell) lies in the
    shell. The sub-cells' centres, moved onto the shell's middle, are its measure. Faces
    along the lattice keep their particles (exact there). The particles beneath turned
    faces are first thinned where nearest, or added at the measure's points farthest from
    them. They are then moved by Lloyd's iterations to the centroids of their Voronoi cells
    in the measure, towards the centroidal Voronoi tessellation of the shell (Du, Faber &
    Gunzburger 1999, SIAM Review 41, eq. 2.2): evenly spaced, each holding the lattice's
    volume, the shells within 1 % of their volumes and no two particles nearer than 0.66 Δ
    (measured at 5Δ and 10Δ). Six iterations do it (on a 128-gon's shells, tried, they
    spaced the particles as sixty did). A centroid lies off the curved middle by its
    cell's sag, ~Δ²/8R, so the particles are put back onto it at the end."""
    from scipy.spatial import cKDTree

    centre, depth, ctri = cells
    M = 3
    off = (np.arange(M) - 0.5 * (M - 1)) / M
    o = np.stack(np.meshgrid(off, off, off, indexing="ij"), -1).reshape(-1, 3)
    jitter = np.random.default_rng(0).uniform(-0.5 / M, 0.5 / M, (len(centre), M**3, 3))
    n = -normals[ctri]  # into the solid
    kj = np.floor((depth[:, None] + np.einsum("ck,csk->cs", n, (o + jitter) * d)) / s)
    o = o * d
    sd = depth[:, None] + n @ o.T  # (cells, M³) the sub-cells' depths
    ks = np.floor(sd / s)
    turned = turned_off_the_lattice(normals)
    free = turned[tri]
    if not free.any():
        return pts
    # the measure where the turned faces' particles can reach (the held ones' far off those
    # faces is theirs alone)
    by = np.isfinite(cKDTree(pts[free]).query(centre, distance_upper_bound=2.0 * d.max())[0])
    out = []
    for shell in range(layers):
        ci, si = np.nonzero((ks == shell) & by[:, None])
        lift = ((shell + 0.5) * s - sd[ci, si])[:, None] * n[ci]
        cloud = centre[ci] + o[si] + lift  # the sub-cells' centres on the shell's middle
        mine = k == shell
        held, c = pts[mine & ~free], pts[mine & free]
        want = int(round(np.count_nonzero(kj == shell) / M**3)) - len(held)
        if len(c) == 0 or want <= 0:
            out.append(pts[mine])
            continue
        while len(c) > want:  # the nearest dropped, one of each pair
            nn, j = cKDTree(c).query(c, 2)
            drop = np.zeros(len(c), dtype=bool)
            drop[np.argsort(nn[:, 1], kind="stable")[: len(c) - want]] = True
            i = np.flatnonzero(drop)
            drop[i[drop[j[i, 1]] & (j[i, 1] < i)]] = False
            c = c[~drop]
        while len(c) < want:  # added at the measure's points farthest from any
            gap, _ = cKDTree(np.vstack([held, c])).query(cloud, workers=-1)
            top = np.argsort(-gap, kind="stable")[: 4 * (want - len(c))]
            cell = np.floor(cloud[top] / d).astype(np.int64)  # the farthest in a cell
            _, first = np.unique(cell, axis=0, return_index=True)
            top = top[np.sort(first)]
            pairs = cKDTree(cloud[top]).query_pairs(0.5 * d.min(), output_type="ndarray")
            top = np.delete(top, pairs.max(axis=1)) if len(pairs) else top
            c = np.vstack([c, cloud[top[: want - len(c)]]])
        sites = np.vstack([held, c])
        nh = len(held)
        for _ in range(6):
            owner = cKDTree(sites).query(cloud, workers=-1)[1]
            cnt = np.bincount(owner, minlength=len(sites))[nh:]
            has = cnt > 0
            mean = np.stack([np.bincount(owner, cloud[:, a], len(sites))[nh:] for a in range(3)], 1)
            moved = np.abs(mean[has] / cnt[has, None] - sites[nh:][has]).max() / d.min()
            sites[nh + np.flatnonzero(has)] = mean[has] / cnt[has, None]
            if moved < 1e-3:
                break
        dist, near, _ = index.nearest(sites[nh:], (shell + 1.5) * s)
        sites[nh:] = near + (sites[nh:] - near) * ((shell + 0.5) * s / dist)[:, None]
        out.append(sites)
    return np.vstack(out)


class MeshObstacle:
    """A rigid body bounded by a closed surface; its particles from the lattice fitted to its
    bounding box, inside it within ``layers`` spacings of the surface.

    The dynamic boundary's face lies half a spacing beyond its outermost layer of particles, as
    a flat wall's particles stand at depths (k + ½) s behind its face. The lattice points inside
    a curved surface lie at every depth from 0 to s below it, so the outermost ones stand nearer
    than s/2 and the body reads larger than it is: a sphere of radius 5 s held in still water
    took +8.1 % of Archimedes' ρ g V (+3.8 % at radius 10 s), the liquid packed against it
    (`fsi.fluid.packing`). Each point k s ≤ d < (k + 1) s deep is therefore moved along its
    normal to the middle of its shell, depth (k + ½) s: the same sphere +2.8 %, +1.5 % at
    radius 10 s (fsi/studies/held_bodies.py; +2.0 % and +0.4 % with the liquid's share of the
    gap taken back, `fsi.fluid.packing.taken_back`). Faces along the lattice keep their points
    (their depths are (k + ½) s already); at a re-entrant edge the point whose nearest surface point
    is the edge moves along the diagonal to s/2 from it. Moved so, a shell holds the lattice's
    points of a slab, as many as its volume to the lattice-point count's error (a sphere's of
    radius 5 s +6.5 and −7.1 %), unevenly (nearest neighbours down to 0.35 s), so each shell
    is then made even in number and place (`_even_shells`): held in still water, the sphere
    of radius 5 s packed takes +0.16 % of ρ g V (+2.0 % with its shells uneven; Δ = 10 mm).
    """

    def __init__(self, surface: Surface, spacing: float):
        self.mesh = surface
        self.index = _TriangleIndex(surface, 2.0 * spacing)
        self.reach = 8.0 * spacing
        self.normals = surface.normals()

    def signed_distance(self, points, reach=None) -> np.ndarray:
        return self.index.signed_distance(points, self.reach if reach is None else reach)

    def inside(self, points) -> np.ndarray:
        return self.index.inside(points)

    def corners(self) -> np.ndarray:
        return self.mesh.vertices

    def volume_below(self, level: float) -> float:
        return self.mesh.volume_below(level)

    def surface_particles(self, lat, layers) -> Wall:
        lo, hi = self.mesh.lo, self.mesh.hi
        from scipy.ndimage import binary_dilation

        d = np.array([fitted(s, min(lat.dx, lat.dz))[1] for s in hi - lo])
        s = d.min()
        shape = tuple(int(round((hi[k] - lo[k]) / d[k])) + 2 for k in range(3))
        grid = _lattice_points(lo, hi, d, 1)
        inside = self.index.inside(grid)
        skin = binary_dilation(inside.reshape(shape), np.ones((3, 3, 3), bool)).ravel() & ~inside
        dist, near = np.full(len(grid), np.inf), np.zeros_like(grid)
        tri = np.full(len(grid), -1, dtype=np.int64)
        for sel, reach in ((inside, (layers + 1) * d.max()), (skin, d.max())):
            dist[sel], near[sel], tri[sel] = self.index.nearest(grid[sel], reach)
        keep = inside & (dist > 0.0) & (dist < layers * s)
        pts, _ = _mid_shell(grid[keep], near[keep], dist[keep], s)  # (docstring)
        cell = np.isfinite(dist) & (inside | (dist < s))
        cells = (grid[cell], np.where(inside, dist, -dist)[cell], tri[cell])
        k = np.floor(dist[keep] / s).astype(np.int64)
        pts = _even_shells(self.index, self.normals, pts, k, tri[keep], cells, s, d, layers)
        # the distance and normal of the moved point (its nearest face may be another one)
        dist, near, _ = self.index.nearest(pts, (layers + 1) * s)
        normal = (near - pts) / dist[:, None]  # out of the solid, towards the liquid
        side = np.full(len(pts), SIDES["obstacle"], dtype=np.int8)
        return Wall(np.ascontiguousarray(pts), normal, dist, side, np.full(len(pts), lat.volume))


# --------------------------------------------------------------------------------------------
# From a scene


@functools.lru_cache(maxsize=8)
def tank_shape(tank, dim: int, spacing: float, kernel: int = WENDLAND, h_ratio: float = 1.5):
    """The container shape of a scene's [tank] (kept: the checks, the solver and the guard
    share one, a mesh's triangle grids built once). ``kernel`` (its id) and ``h_ratio`` are the
    run's: a cylinder's columns are relaxed under them (`CylinderTank.layout`)."""
    if tank.shape == "cylinder":
        return CylinderTank(tank.radius, tank.height, kernel, h_ratio * spacing)
    if tank.shape == "mesh":
        return MeshTank(read_surface(str(Path(tank.mesh_file))), spacing)
    return BoxTank(tank.length, tank.width, tank.height, dim)


def obstacle_shape(ob, dim: int, spacing: float):
    """The shape of one [[obstacle]]."""
    if ob.kind == "box":
        return OrientedBox(ob.centre, 0.5 * np.asarray(ob.size), np.eye(3), dim)
    if ob.kind == "plate":
        half = (0.5 * ob.size[0], 0.5 * ob.size[1], 0.5 * ob.thickness)
        return OrientedBox(ob.centre, half, plate_axes(ob.normal), dim)
    if ob.kind == "cylinder":
        return CylinderObstacle(ob.centre, ob.radius, ob.height)
    return MeshObstacle(read_surface(str(Path(ob.mesh_file))), spacing)


def clear_of(shapes, points, gap) -> np.ndarray:
    """Mask of the points at least ``gap`` outside every shape (the liquid left around the
    obstacles: the first fluid layer half a spacing off their faces)."""
    keep = np.ones(len(points), dtype=bool)
    for s in shapes:
        keep &= s.signed_distance(points, 2.0 * gap) >= gap * (1.0 - 1e-6)
    return keep
