"""Neighbour search by cell lists, with the particles sorted by cell.

The domain box [lo, lo + n·cs] is cut into cubic cells of side ``cs = radius / sub`` (``sub``
cells per search radius, default 2, so a particle is tested against (2·sub+1)^d cells of
volume (radius/sub)^d: 3.7 candidates per neighbour in 3D instead of 6.4 with cells of side
``radius``). Cell ids run x fastest, so the cells cx−sub … cx+sub of one (cy, cz) row are one
contiguous run of the sorted particle arrays: a particle visits (2·sub+1)^(d−1) runs.

Particles outside the box are clamped into the border cells. Clamping is monotone and never
increases the distance between two cell indices, so no neighbour is ever missed (at worst a
border cell holds more candidates).

The neighbour list is a dense (N, cap) int32 table plus a count per particle (self included),
built for the radius 2h + skin (Verlet 1967): it stays complete for every pair closer than 2h
until some particle has moved by skin/2 since the build, so the particles are re-sorted and the
list rebuilt only then (`max_displacement`), and both stages of the predictor–corrector step of
many steps share it. The pair loops test r < 2h themselves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit, prange


@dataclass
class Grid:
    """Cell grid: lower corner ``lo`` (3,), cell side ``cs``, cells per axis ``n`` (3,) int64."""

    lo: np.ndarray
    cs: float
    n: np.ndarray
    sub: int

    @property
    def ncells(self) -> int:
        return int(self.n[0] * self.n[1] * self.n[2])


class Cells(NamedTuple):
    """The particles sorted into a grid, as the kernels that search it take them: the
    particles of cell c are start[c]:start[c + 1] of the sorted arrays; lower corner ``lo``
    (3,), cell side ``cs``, cells per axis ``n`` (3,) int64, cell ids x fastest."""

    start: np.ndarray
    lo: np.ndarray
    cs: float
    n: np.ndarray


def make_grid(lo, hi, radius: float, dim: int, sub: int = 2) -> Grid:
    """Grid covering the box lo..hi (3-vectors; y ignored in 2D) for search radius ``radius``."""
    cs = radius / sub
    lo = np.asarray(lo, dtype=np.float64).copy()
    hi = np.asarray(hi, dtype=np.float64)
    n = np.maximum(np.ceil((hi - lo) / cs).astype(np.int64), 1)
    if dim == 2:
        n[1] = 1
        lo[1] = -0.5 * cs
    return Grid(lo, cs, n, sub)


@njit(cache=True, inline="always")
def _clamp(c, n):
    if c < 0:
        return 0
    if c >= n:
        return n - 1
    return c


@njit(cache=True, parallel=True, nogil=True)
def cell_ids(pos, lo, cs, n, cell):
    """cell[i] = linear id (x fastest) of the cell that holds particle i (clamped to the box)."""
    inv = 1.0 / cs
    for i in prange(pos.shape[0]):
        cx = _clamp(int(math.floor((pos[i, 0] - lo[0]) * inv)), n[0])
        cy = _clamp(int(math.floor((pos[i, 1] - lo[1]) * inv)), n[1])
        cz = _clamp(int(math.floor((pos[i, 2] - lo[2]) * inv)), n[2])
        cell[i] = cx + n[0] * (cy + n[1] * cz)


@njit(cache=True, nogil=True)
def counting_sort(cell, ncells):
    """Stable counting sort by cell id: returns (order, start) with particles of cell c at
    order[start[c]:start[c+1]]."""
    start = np.zeros(ncells + 1, dtype=np.int64)
    for i in range(cell.shape[0]):
        start[cell[i] + 1] += 1
    for c in range(ncells):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(cell.shape[0], dtype=np.int64)
    for i in range(cell.shape[0]):
        c = cell[i]
        order[fill[c]] = i
        fill[c] += 1
    return order, start


@njit(cache=True, parallel=True, nogil=True)
def gather_rows(src, order, out):
    """out[i, :] = src[order[i], :] (NumPy's ``src[order]``, exact copies), in parallel."""
    for i in prange(order.shape[0]):
        k = order[i]
        for j in range(src.shape[1]):
            out[i, j] = src[k, j]


def gathered(a: np.ndarray, order: np.ndarray) -> np.ndarray:
    """``a[order]`` along the first axis (a new C-contiguous array) by `gather_rows`: NumPy's
    fancy indexing is serial, and the particle arrays re-sorted at each rebuild of the flowing
    3D bench (14 arrays, 57 144 particles) took 1.7 ms of it on one core, 0.8 ms here on one
    thread and 0.4 ms on two."""
    src = np.ascontiguousarray(a)
    out = np.empty(src.shape, dtype=src.dtype)
    gather_rows(src.reshape(len(src), -1), order, out.reshape(len(out), -1))
    return out


@njit(cache=True, nogil=True)
def fluid_before(kind):
    """f[j] = the fluid particles (kind == 0) among the first j of the sorted particles, so
    that a run j0:j1 of candidates holds f[j1] − f[j0] of them."""
    f = np.empty(kind.shape[0] + 1, dtype=np.int64)
    f[0] = 0
    for j in range(kind.shape[0]):
        f[j + 1] = f[j] + (kind[j] == 0)
    return f


@njit(cache=True, parallel=True, nogil=True)
def build_neighbour_list(pos, kind, cell, start, n, sub, radius, nbr, count):
    """Fill nbr[i, :count[i]] with every j (self included) with |r_i − r_j| < radius; for a
    boundary particle i (kind != 0) only its fluid neighbours j (kind == 0) are listed, since
    no boundary equation uses boundary–boundary pairs (see `equations`).

    ``pos`` must be sorted by ``cell`` (``start`` from `counting_sort`). Returns the largest
    count found; when it exceeds nbr.shape[1] − 1 the table is incomplete and the caller must
    enlarge it and call again.

    Without a branch on the distance: each candidate is written at the row's next free
    column, and the column advances only if the candidate is within ``radius``. Once the
    liquid is disordered (the paper's 3D tank after its wave breaks) about a quarter of the
    candidates are, at random, and the branch was mispredicted: the list built in 7.9 instead
    of 14.7 ms of CPU (on the lattice at rest, where the branch is predictable, 7.2 instead
    of 6.8 ms; a disordered liquid rebuilds every 4–5 steps, a calm one every 90). The
    table's last column takes the writes past a full row, so that none overwrites a listed
    neighbour. A boundary particle skips the runs of cells that hold no fluid particle
    (`fluid_before`): those of the dry walls and the outer layers (11 % of the build at rest,
    the same list)."""
    cap = nbr.shape[1] - 1  # usable columns; the last is the scratch of the writes past them
    r2max = radius * radius
    npart = pos.shape[0]
    worst = np.zeros(npart, dtype=np.int64)
    wet = fluid_before(kind)
    for i in prange(npart):
        c = cell[i]
        cx = c % n[0]
        cy = (c // n[0]) % n[1]
        cz = c // (n[0] * n[1])
        x0 = max(cx - sub, 0)
        x1 = min(cx + sub, n[0] - 1)
        xi = pos[i, 0]
        yi = pos[i, 1]
        zi = pos[i, 2]
        wall = kind[i] != 0
        k = 0
        for z in range(max(cz - sub, 0), min(cz + sub, n[2] - 1) + 1):
            for y in range(max(cy - sub, 0), min(cy + sub, n[1] - 1) + 1):
                row = n[0] * (y + n[1] * z)
                j0 = start[row + x0]
                j1 = start[row + x1 + 1]
                if wall:
                    if wet[j1] == wet[j0]:
                        continue
                    for j in range(j0, j1):
                        dx = xi - pos[j, 0]
                        dy = yi - pos[j, 1]
                        dz = zi - pos[j, 2]
                        nbr[i, min(k, cap)] = j
                        k += (dx * dx + dy * dy + dz * dz < r2max) & (kind[j] == 0)
                else:
                    for j in range(j0, j1):
                        dx = xi - pos[j, 0]
                        dy = yi - pos[j, 1]
                        dz = zi - pos[j, 2]
                        nbr[i, min(k, cap)] = j
                        k += dx * dx + dy * dy + dz * dz < r2max
        count[i] = min(k, cap)
        worst[i] = k
    return worst.max()


#: particles a chunk of `max_displacement` scans (the largest square of a chunk per thread task)
_MOVED_CHUNK = 4096


@njit(cache=True, parallel=True, nogil=True)
def max_displacement(pos, ref):
    """max_i |pos_i − ref_i| (how far particles moved since the list was built); the maximum
    of each chunk's, so no array of n squares is made (a max is the same in any order)."""
    n = pos.shape[0]
    chunks = (n + _MOVED_CHUNK - 1) // _MOVED_CHUNK
    best = np.zeros(chunks)
    for c in prange(chunks):
        m = 0.0
        for i in range(c * _MOVED_CHUNK, min(n, (c + 1) * _MOVED_CHUNK)):
            dx = pos[i, 0] - ref[i, 0]
            dy = pos[i, 1] - ref[i, 1]
            dz = pos[i, 2] - ref[i, 2]
            m = max(m, dx * dx + dy * dy + dz * dz)
        best[c] = m
    return math.sqrt(best.max()) if n else 0.0


class NeighbourSearch:
    """Owns the grid and the neighbour table; `update` sorts the particles and rebuilds."""

    def __init__(self, grid: Grid, radius: float, npart: int, cap: int = 64):
        self.grid = grid
        self.radius = radius
        self.nbr = np.empty((npart, cap), dtype=np.int32)
        self.count = np.zeros(npart, dtype=np.int32)
        self.cell = np.empty(npart, dtype=np.int64)
        self.start = np.zeros(grid.ncells + 1, dtype=np.int64)

    def sort_order(self, pos: np.ndarray) -> np.ndarray:
        """Cell ids of ``pos`` and the permutation that sorts the particles by cell."""
        g = self.grid
        cell_ids(pos, g.lo, g.cs, g.n, self.cell)
        order, self.start = counting_sort(self.cell, g.ncells)
        self.cell = gathered(self.cell, order)
        return order

    def rebuild(self, pos: np.ndarray, kind: np.ndarray) -> None:
        """Neighbour table of the (already sorted) ``pos``; grows the table when it overflows."""
        g = self.grid
        while True:
            worst = build_neighbour_list(
                pos, kind, self.cell, self.start, g.n, g.sub, self.radius, self.nbr, self.count
            )
            if worst <= self.nbr.shape[1] - 1:  # its last column is the build's scratch
                return
            self.nbr = np.empty((pos.shape[0], int(worst * 1.25) + 8), dtype=np.int32)

    @property
    def cells(self) -> Cells:
        """The grid with the current sort (`Cells`)."""
        return Cells(self.start, self.grid.lo, self.grid.cs, self.grid.n)

    @property
    def mean_neighbours(self) -> float:
        return float(self.count.mean()) if self.count.size else 0.0
