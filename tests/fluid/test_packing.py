"""The liquid packed against solids off its lattice (`fsi.fluid.packing`): which solids it
treats, a 2D liquid at rest around a tilted plate, and a sphere's buoyancy. The 3D tilted
shelf's start and its load against Archimedes are in tests/coupling/test_wet_parts_3d.py."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fsi import scene as scenes
from fsi.fluid import packing
from fsi.fluid.equations import FLUID
from fsi.fluid.geometry import (
    CylinderObstacle,
    MeshObstacle,
    MeshTank,
    OrientedBox,
    check_surface,
    plate_axes,
)
from fsi.fluid.kernels import WENDLAND
from fsi.fluid.particles import Lattice
from fsi.fluid.solver import FluidSolver
from fsi.scene.overrides import apply
from fsi.studies import held_bodies
from fsi.studies.cylinder_impulsive import cylinder_surface


def test_only_solids_off_the_lattice_are_packed():
    """An axis-aligned box, a plate normal to an axis and a 2D plate normal to x are on the
    lattice; a plate with an oblique normal in 3D or in the x–z plane of a 2D scene is not (its
    y axis, out of the 2D plane, is not counted), nor an upright column (its mantle) nor a
    meshed body (its particles on a lattice of its own); a meshed container is where a face
    is turned off the axes (a faceted cylinder's mantle; not a box's six faces)."""
    eye = np.eye(3)
    assert packing.off_lattice(CylinderObstacle((0, 0, 0), 0.05, 0.1))
    v, t = held_bodies.icosphere(0.05, 1)
    assert packing.off_lattice(MeshObstacle(check_surface(v, t), 0.01))
    assert not packing.off_lattice(OrientedBox((0, 0, 0), (1, 1, 1), eye, 3))
    assert not packing.off_lattice(OrientedBox((0, 0, 0), (1, 1, 0.1), plate_axes((0, 1, 0)), 3))
    assert not packing.off_lattice(OrientedBox((0, 0, 0), (0, 1, 0.1), plate_axes((1, 0, 0)), 2))
    n = (-math.sin(0.5), 0.0, math.cos(0.5))
    assert packing.off_lattice(OrientedBox((0, 0, 0), (1, 1, 0.1), plate_axes(n), 3))
    assert packing.off_lattice(OrientedBox((0, 0, 0), (0, 1, 0.1), plate_axes(n), 2))
    assert packing.off_lattice(MeshTank(check_surface(*cylinder_surface(0.2, 0.3, 32)), 0.02))
    box = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    assert not packing.off_lattice(MeshTank(check_surface(box, np.array(tris)), 0.1))


def test_a_lattice_against_a_flat_wall_is_left_as_it_is_up_to_the_surface():
    """The box tank's start, the liquid on the lattice and a wall's particles Δ/2, 3Δ/2, ...
    behind its face, is a state of rest: there E of (P1) is zero by symmetry, deep down, and
    up to the free surface, whose cut of the support is the same on both sides of a particle
    once the wall's particles above the surface are left out as the air is. Counted, they
    would fill the cut on the wall's side alone (E_x h = 0.164 at the top layer beside the
    wall, Wendland, h = 1.5Δ, measured), and the descent would pull the surface's liquid off
    the wall (a meshed cylinder's top layer stood 0.75Δ off its mantle at R = 6Δ, not Δ/2).
    So relaxed, the liquid beside the wall, deep and within 2h of the surface, stays where
    the lattice put it, with its volumes."""
    d, h = 0.01, 0.015
    k = (np.arange(-12, 12) + 0.5) * d
    x, y, z = (a.ravel() for a in np.meshgrid(k, k, k, indexing="ij"))
    every = np.column_stack([x, y, z])
    liquid = every[(x < 0.0) & (z < 0.0)]
    wall = every[(x > 0.0) & (x < 3 * d)]  # three layers, up to 0.12 m above the surface
    near = (liquid[:, 0] > -2 * h) & (np.abs(liquid[:, 1]) < 0.03) & (liquid[:, 2] > -0.06)
    fvol, bvol = np.full(len(liquid), d**3), np.full(len(wall), d**3)
    lat = Lattice(d, d, d, 3)
    pos, vol, moving = packing.relax(
        liquid, fvol, -liquid[:, 2], wall, bvol, -wall[:, 2], near, lambda p: -p[:, 0], lat,
        WENDLAND, h, 3, np.ones(len(liquid), dtype=bool),
    )  # fmt: skip
    assert moving == near.sum() > 0
    np.testing.assert_allclose(pos, liquid, rtol=0.0, atol=1e-9 * d)
    np.testing.assert_allclose(vol, fvol, rtol=1e-9)


def test_a_meshed_cylinder_holds_its_liquid_at_rest_and_its_hydrostatic_pressure(tmp_path):
    """A closed 128-gon cylinder, R = 0.25 m (8Δ), its liquid H = 0.25 m deep, written as STL
    and read as `[tank] mesh_file`. Hydrostatics is a state of rest with p = ρ g (H − z). The
    lattice clipped Δ/2 off the mantle holds 14.5 % less than π R² H (the 128-gon 0.04 % less
    than the circle), and released it falls into the gap: on the axis 0.05 H above the floor
    the pressure averages 11.7 % under ρ g (H − z) over 0.1–0.3 s (5 ms samples; −85 … +49 %),
    and the rms speed is 0.08 √(g H) at 0.3 s (measured). Packed (`MeshTank.gap_points`,
    `packing`), the liquid's volume is π R² H within 1 % (measured +0.2 %), no particle stands
    nearer the wall than Δ/2, the pressure's mean is within 3 % (measured +0.5 %) and the rms
    speed under 0.03 √(g H) (measured 0.011; the analytic cylinder's rings, 0.0025)."""
    import meshio

    r, depth, dx = 0.25, 0.25, 0.25 / 8
    v, t = cylinder_surface(r, 2.0 * depth, 128)
    path = tmp_path / "cylinder.stl"
    meshio.write(str(path), meshio.Mesh(v, [("triangle", t)]))
    z = 0.05 * depth
    sc = scenes.from_dict({
        "scene": {"name": "meshed_cylinder", "dimension": 3, "duration": 0.3},
        "tank": {"shape": "mesh", "mesh_file": str(path), "fill_depth": depth},
        "fluid": {"numerics": {"spacing": dx, "kernel": "wendland"}},
        "probe": [{"name": "p", "kind": "pressure", "position": [0.0, 0.0, z]}],
    })  # fmt: skip
    fl = FluidSolver(sc)
    fluid = fl.kind == FLUID
    volume = (fl.mass[fluid] / fl.rho[fluid]).sum()
    assert volume == pytest.approx(math.pi * r * r * depth, rel=0.01)
    assert -fl.shape.signed_distance(fl.pos[fluid]).max() >= 0.5 * dx * (1.0 - 1e-6)
    # the liquid fills the same disc at every depth: in each layer Σ V r² / Σ V, R²/2 for a
    # disc of radius R, within 2 % (measured −1.0 … +0.4 %; the top layer −4.7 % when the
    # packing counted the wall above the surface, which pulled it off the mantle)
    x, vol = fl.pos[fluid], fl.mass[fluid] / fl.rho[fluid]
    layer = np.floor(x[:, 2] / dx)
    for k in np.unique(layer):
        m = layer == k
        moment = (vol[m] * (x[m, 0] ** 2 + x[m, 1] ** 2)).sum() / vol[m].sum()
        assert moment == pytest.approx(0.5 * r * r, rel=0.02), k
    p = []
    for k in range(1, 61):
        fl.advance(0.005 * k)
        p.append(fl.probe_values()["p"])
    assert np.mean(p[19:]) == pytest.approx(1000.0 * 9.81 * (depth - z), rel=0.03)
    v = np.linalg.norm(fl.vel[fluid], axis=1)
    assert np.sqrt(np.mean(v**2)) < 0.03 * math.sqrt(9.81 * depth)


def test_liquid_around_a_tilted_plate_starts_at_rest_in_2d():
    """Hydrostatics is a state of rest (u = 0). A rigid plate 2Δ thick, 0.1 m long, tilted by
    30° from the horizontal, under 0.15 m of water in a 2D box at Δ = 5 mm: the lattice clipped
    at it is a staircase, and unrelaxed the liquid's rms speed is 0.0094 and 0.0080 √(g d)
    after 10 and 20 ms (measured). Packed (`packing`: the liquid within 2h of its faces
    relaxed, 162 particles with the gap's share taken back), it is held under 0.004 √(g d)
    at both (measured 0.0023 and 0.0031; 0.0033 and 0.0041 without the gap's share), and no
    liquid particle stands nearer the plate or a wall than Δ/2."""
    a = math.radians(30.0)
    sc = scenes.from_dict({
        "scene": {"name": "tilted_plate", "dimension": 2, "duration": 0.02},
        "tank": {"length": 0.4, "height": 0.2, "fill_depth": 0.15},
        "fluid": {"density": 1000.0, "numerics": {"spacing": 0.005, "alpha": 0.1}},
        "obstacle": [{"kind": "plate", "centre": [0.2, 0.0, 0.07], "size": [0.0, 0.1, 0.0],
                      "normal": [-math.sin(a), 0.0, math.cos(a)], "thickness": 0.01}],
    })  # fmt: skip
    fl = FluidSolver(sc)
    assert fl.n_packed > 0
    lattice = FluidSolver(apply(sc, {"fluid.numerics.packing": False}))
    assert lattice.n_packed == 0  # `packing = false`: the clipped lattice as it is
    liquid = fl.pos[fl.kind == FLUID]
    gap = 0.5 * 0.005 * (1.0 - 1e-6)
    assert fl.obstacles[0].signed_distance(liquid).min() >= gap
    assert -fl.shape.signed_distance(liquid).max() >= gap
    scale = math.sqrt(9.81 * 0.15)
    for t in (0.01, 0.02):
        fl.advance(t)
        v = np.linalg.norm(fl.vel[fl.kind == FLUID], axis=1)
        assert np.sqrt(np.mean(v**2)) < 0.004 * scale, (t, np.sqrt(np.mean(v**2)) / scale)


@pytest.mark.parametrize("body", ["sphere", "column"])
def test_the_liquid_around_a_held_body_holds_the_tank_less_the_body(tmp_path, body):
    """Volume: the liquid around a body held in it fills the tank's liquid less the body's
    volume V. A meshed sphere of radius 5Δ and an upright column of radius 5Δ, height 10Δ, in
    0.2 m of water at Δ = 10 mm (fsi/studies/held_bodies.py): the lattice clipped Δ/2 off
    their curved faces leaves a gap, and the liquid falls short by 1.29 V and 1.12 V
    (measured: the body reads larger by that); packed, without the gap's points taken back,
    by 1.12 V and 1.08 V. With them (`packing.taken_back`) within 5 % of V (measured +3.3 %
    and +3.8 %: the packing's volumes (P2), not the count, which is V's to the particle)."""
    sc, volume = held_bodies.scene(body, 0.01, True, tmp_path, 0.01)
    tank = held_bodies.scene("none", 0.01, False, tmp_path, 0.01)[0]
    full = FluidSolver(tank, warmup=False)
    liquid = lambda fl: (fl.mass / fl.rho)[fl.kind == FLUID].sum()  # noqa: E731
    missing = liquid(full) - liquid(FluidSolver(sc, warmup=False))
    assert missing == pytest.approx(volume, rel=0.05)


@pytest.mark.parametrize("dim, angle", [(2, 30.0), (3, 30.0), (3, 60.0)])
def test_the_liquid_around_a_tilted_plate_holds_the_tank_less_the_plate(dim, angle):
    """Volume: the liquid about a rigid plate 2Δ thick, 0.1 m long (and wide in 3D), tilted
    from the horizontal, wholly under 0.15 m of water, fills the tank's liquid less the
    plate's volume V. The lattice clipped Δ/2 off its turned faces loses a layer Δ/2 deep on
    each, and packed, without the gap's points taken back, the liquid falls short by 1.23 V
    (2D, Δ = 5 mm), 1.26 V and 1.27 V (3D, Δ = 10 mm, 30° and 60°) (measured). With them
    (`packing.taken_back`) within 5 % of V (measured −0.2 %, −1.4 %, −0.7 %)."""
    dx = 0.005 if dim == 2 else 0.01
    a = math.radians(angle)

    def liquid(plate):
        sc = scenes.from_dict({
            "scene": {"name": "tilted_plate", "dimension": dim, "duration": 0.02},
            "tank": {"length": 0.4, "width": 0.2, "height": 0.2, "fill_depth": 0.15},
            "fluid": {"numerics": {"spacing": dx}},
            "obstacle": [{"kind": "plate", "centre": [0.2, 0.1 * (dim == 3), 0.07],
                          "size": [0.1 * (dim == 3), 0.1, 0.0], "thickness": 2.0 * dx,
                          "normal": [-math.sin(a), 0.0, math.cos(a)]}] if plate else [],
        })  # fmt: skip
        fl = FluidSolver(sc, warmup=False)
        return (fl.mass / fl.rho)[fl.kind == FLUID].sum()

    volume = 0.1 * 2.0 * dx * (0.1 if dim == 3 else 1.0)  # in 2D one unit deep
    assert liquid(False) - liquid(True) == pytest.approx(volume, rel=0.05)


@pytest.mark.slow
def test_sphere_held_in_still_water_takes_archimedes_buoyancy(tmp_path):
    """Archimedes: a body wholly in liquid at rest takes ρ g V upwards and no horizontal force.
    A meshed sphere of radius 5Δ held in the middle of 0.2 m of water at Δ = 10 mm
    (fsi/studies/held_bodies.py, its --quick run): the lattice clipped at it leaves gaps that
    the dynamic boundary holds, and unpacked the liquid pushes it up by 1.18 ρ g V over
    0.1–0.25 s (measured); packed, but with the body's particles left at the lattice's every
    depth below its surface instead of in layers (`geometry.MeshObstacle`), by 1.079 ρ g V.
    Both packed and layered, the mean is within 1 % of ρ g V (measured +0.22 % with the
    body's shells even, `geometry._even_shells`; +2.0 % with them uneven, +2.8 % before the
    gap's points were taken back; benchmarks/results/held_bodies), and the horizontal force
    stays under 1e-3 of it (measured 7e-4: the evened shells are not quite symmetric about
    the centre, as the lattice is)."""
    assert held_bodies.main(["--quick", "--out", str(tmp_path)]) == 0
    (row,) = json.loads((tmp_path / "held_bodies.json").read_text())
    assert (row["body"], row["spacing_m"], row["packed"]) == ("sphere", 0.01, True)
    assert row["moved"] > 0
    assert abs(row["vertical_error_mean"]) < 0.01, row["vertical_error_mean"]
    assert row["horizontal_mean"] < 1e-3, row["horizontal_mean"]
