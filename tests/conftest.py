"""Shared test fixtures: small scenes built in Python, and the repository paths."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# A small, valid rigid-tank scene as TOML data; tests copy it and break one field at a time.
RIGID_2D = {
    "scene": {"name": "small_tank", "dimension": 2, "duration": 0.2},
    "tank": {"length": 0.8, "width": 0.0, "height": 0.6, "fill_depth": 0.3},
    "fluid": {"density": 1000.0, "numerics": {"spacing": 0.02}},
    "excitation": {"kind": "harmonic", "amplitude": 0.49, "frequency_ratio": 1.0},
    "probe": [
        {"name": "gauge_right", "kind": "elevation", "position": [0.79, 0.0, 0.0]},
        {"name": "p_bottom", "kind": "pressure", "position": [0.4, 0.0, 0.03]},
    ],
}

PLATE = {
    "scene": {"name": "plate", "dimension": 3, "duration": 1.0},
    "shell": [
        {
            "name": "plate",
            "kind": "rectangle",
            "lx": 1.0,
            "ly": 1.0,
            "thickness": 0.01,
            "material": {"E": 2.1e11, "nu": 0.3, "density": 7850.0},
        }
    ],
    "load": [{"kind": "uniform", "pressure": 1000.0}],
    "probe": [{"name": "w_centre", "kind": "displacement", "position": [0.5, 0.5, 0.0]}],
}


def write_quad_msh(path, corners, n=4):
    """A transfinite n x n quad mesh of the quadrilateral ``corners`` written by gmsh, with edges
    named y0, x1, y1, x0 (in the order corner 0-1, 1-2, 2-3, 3-0); returns ``path``."""
    import gmsh

    from fsi.structure import meshing

    meshing._gmsh()
    geo = gmsh.model.geo
    p = [geo.addPoint(*c) for c in corners]
    ln = [geo.addLine(p[i], p[(i + 1) % 4]) for i in range(4)]
    s = geo.addPlaneSurface([geo.addCurveLoop(ln)])
    for c in ln:
        geo.mesh.setTransfiniteCurve(c, n + 1)
    geo.mesh.setTransfiniteSurface(s)
    geo.mesh.setRecombine(2, s)
    geo.synchronize()
    for k, (name, c) in enumerate(zip(("y0", "x1", "y1", "x0"), ln, strict=True), start=1):
        gmsh.model.addPhysicalGroup(1, [c], k)
        gmsh.model.setPhysicalName(1, k, name)
    gmsh.model.addPhysicalGroup(2, [s], 1)
    gmsh.model.mesh.generate(2)
    gmsh.write(str(path))
    gmsh.clear()
    return path


@pytest.fixture
def rigid_2d() -> dict:
    return copy.deepcopy(RIGID_2D)


@pytest.fixture
def plate() -> dict:
    return copy.deepcopy(PLATE)


@pytest.fixture
def root() -> Path:
    return ROOT
