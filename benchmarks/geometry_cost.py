"""Cost of making the particles of a 10⁶-particle tank, per container shape.

For a box 1 m x 1 m (water 1 m, dx = 0.01 m), an upright cylinder of the same volume
(R = 0.5642 m), the same cylinder as a closed triangle mesh (256 facets around, fan caps) and
the box with a column and a baffle in it: the liquid's particles and the boundary particles
(2 layers) with their normals, timed after the Numba kernels are compiled on a small mesh.

    .venv/bin/python benchmarks/geometry_cost.py [--spacing 0.01]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from fsi.fluid import geometry as G


def cylinder_surface(radius, height, n):
    """A closed, outward triangulated cylinder about the z axis, 0 <= z <= height."""
    th = 2 * np.pi * np.arange(n) / n
    ring = np.column_stack([radius * np.cos(th), radius * np.sin(th)])
    rims = [np.column_stack([ring, np.zeros(n)]), np.column_stack([ring, np.full(n, height)])]
    v = np.vstack([*rims, [[0, 0, 0], [0, 0, height]]])
    i, j = np.arange(n), (np.arange(n) + 1) % n
    side = np.vstack([np.column_stack([i, j, j + n]), np.column_stack([i, j + n, i + n])])
    caps = [
        np.column_stack([np.full(n, 2 * n), j, i]),
        np.column_stack([np.full(n, 2 * n + 1), i + n, j + n]),
    ]
    return G.check_surface(v, np.vstack([side, *caps]))


def timed(label, shape, dx, depth, obstacles=(), layers=2):
    t0 = time.perf_counter()
    lat = shape.lattice(dx, depth)
    fluid, _ = shape.fluid(lat, shape.surface("flat", depth, 0.0))
    if obstacles:
        fluid = fluid[G.clear_of(obstacles, fluid, 0.5 * dx)]
    walls = [shape.surface_particles(lat, layers)] + [
        o.surface_particles(lat, layers) for o in obstacles
    ]
    wall = G.Wall.join(walls)
    dt = time.perf_counter() - t0
    print(f"{label:34s} {len(fluid):>10,d} {len(wall.pos):>9,d} {dt:8.2f}", flush=True)
    return {"shape": label, "fluid": len(fluid), "boundary": len(wall.pos), "seconds": dt}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--spacing", type=float, default=0.01)
    dx = ap.parse_args().spacing
    small = G.MeshTank(cylinder_surface(0.25, 0.4, 32), 0.05)  # compile the kernels
    small.surface_particles(small.lattice(0.05, 0.2), 2)
    print(f"load {os.getloadavg()[0]:.1f}, dx = {dx} m")
    print(f"{'shape':34s} {'fluid':>10} {'boundary':>9} {'time [s]':>8}")
    timed("box 1 x 1 m, H = 1 m", G.BoxTank(1.0, 1.0, 1.5, 3), dx, 1.0)
    timed("cylinder R = 0.5642 m, H = 1 m", G.CylinderTank(0.5642, 1.5), dx, 1.0)
    timed(
        "the cylinder as a mesh (770 tri.)",
        G.MeshTank(cylinder_surface(0.5642, 1.5, 256), dx),
        dx,
        1.0,
    )
    column = G.CylinderObstacle((0.5, 0.5, 0.4), 0.1, 0.8)
    baffle = G.OrientedBox((0.25, 0.5, 0.15), (0.5, 0.15, 0.03), G.plate_axes((1, 0, 0)), 3)
    timed("box + a column + a baffle", G.BoxTank(1.0, 1.0, 1.5, 3), dx, 1.0, (column, baffle))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
