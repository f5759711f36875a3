"""Fluid particles on a Cartesian lattice, in hydrostatic equilibrium.

Particles sit at the centres of the lattice cells, x_i = (i + ½) Δx, so that a wall at x = 0 is
half a spacing from the first particle column (and from the first boundary layer outside it).
The horizontal spacings are fitted to the tank (Δx = L / round(L/dx)) so that both walls see the
same gap; the vertical spacing is dx fitted to the fill depth. In 2D the fluid lies in the x–z
plane (y = 0). Initial density from inverting the Tait equation (6) for the hydrostatic pressure
ρ0 g (η(x) − z) below the local free surface η(x) (flat, or the first sloshing mode
η = H + A cos(πx/L), `geometry.BoxTank.surface`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Lattice:
    """Spacings actually used along x, y, z (y = 1 in 2D) and the particle volume."""

    dx: float
    dy: float
    dz: float
    dim: int

    @property
    def volume(self) -> float:
        """Δx Δz in 2D (per metre of width), Δx Δy Δz in 3D."""
        return self.dx * self.dz * (self.dy if self.dim == 3 else 1.0)


def fitted(length: float, dx: float) -> tuple[int, float]:
    """Number of lattice cells along ``length`` and the fitted spacing length/n."""
    n = max(int(round(length / dx)), 1)
    return n, length / n


def make_lattice(length, width, depth, dx, dim) -> Lattice:
    _, sx = fitted(length, dx)
    _, sy = fitted(width, dx) if dim == 3 else (1, 1.0)
    _, sz = fitted(depth, dx)
    return Lattice(sx, sy, sz, dim)


def fluid_block(lat: Lattice, x1: float, y1: float, surface) -> tuple[np.ndarray, np.ndarray]:
    """Lattice points (N, 3) with 0 < x < x1, 0 < y < y1 (3D) below the surface z = η(x), and
    the volume of each particle.

    Each vertical column holds n = round(η(x)/Δz) particles at (k + ½) η(x)/n, so that a
    surface that is not flat (the sloshing mode, whose 2 mm amplitude is a fraction of Δz) is
    represented exactly instead of being rounded to the lattice; the column's spacing sets the
    particle volume (its mass is ρ0 times it). A flat surface gives the plain lattice."""
    nx = int(round(x1 / lat.dx))
    xs = (np.arange(nx) + 0.5) * lat.dx
    ys = (np.arange(int(round(y1 / lat.dy))) + 0.5) * lat.dy if lat.dim == 3 else np.zeros(1)
    pts, vols = [], []
    for x in xs:
        eta = float(surface(np.array([x]))[0])
        nz = max(int(round(eta / lat.dz)), 1)
        dz = eta / nz
        zs = (np.arange(nz) + 0.5) * dz
        y, z = np.meshgrid(ys, zs, indexing="ij")
        col = np.column_stack([np.full(y.size, x), y.ravel(), z.ravel()])
        pts.append(col)
        vols.append(np.full(len(col), lat.volume * dz / lat.dz))
    return np.ascontiguousarray(np.concatenate(pts)), np.concatenate(vols)
