"""Container shapes and obstacles (fsi.fluid.geometry): particle counts against the volumes,
normals unit and towards the liquid, the first fluid layer half a spacing off every wall, the
mesh inside test against the analytic shape, and the checks of bad geometry."""

from __future__ import annotations

import itertools
import math

import meshio
import numpy as np
import pytest

from fsi import scene as scenes
from fsi.fluid import geometry as G
from fsi.fluid.linear_theory import cylinder_sloshing_frequency
from fsi.studies.cylinder_impulsive import cylinder_surface

R, HEIGHT, DEPTH, DX = 0.25, 0.4, 0.25, 0.025


def _check_wall(shape, wall, layers, spacing):
    """Normals unit; each particle at its distance d behind the wall face, its foot x + d n on
    the face and its mDBC ghost x + 2 d n in the liquid (d in front of the face)."""
    assert np.allclose(np.linalg.norm(wall.normal, axis=1), 1.0, atol=1e-12), "normals not unit"
    sd = shape.signed_distance(wall.pos)
    assert np.allclose(sd, wall.dist, atol=1e-9), "distance is not that to the liquid's region"
    # within the layers: up to layers·dx behind a face, √2 that at an edge, √3 at a corner
    assert np.all(wall.dist > 0.0), "a boundary particle in the liquid's region"
    assert np.all(wall.dist < math.sqrt(3.0) * layers * spacing), "beyond the layers"
    foot = wall.pos + wall.dist[:, None] * wall.normal
    assert np.allclose(shape.signed_distance(foot), 0.0, atol=1e-9), "foot not on the face"


def test_cylinder_particles_fill_its_volume_and_its_walls_point_inwards():
    tank = G.CylinderTank(R, HEIGHT)
    lat = tank.lattice(DX, DEPTH)
    fpos, fvol = tank.fluid(lat, tank.surface("flat", DEPTH, 0.0))
    # the ring sectors add up to the liquid's volume π R² H exactly (to round-off)
    assert fvol.sum() == pytest.approx(math.pi * R * R * DEPTH, rel=1e-12)
    # the count: ring k holds round(2π k) particles instead of 2π k, within half a particle
    # per ring and level of π R² H / dx³ counted at the rings' spacing Δr (n rings, H/dz levels)
    n, nz = tank.rings(DX), round(DEPTH / lat.dz)
    assert abs(len(fpos) - math.pi * R * R * DEPTH / (lat.dx**2 * lat.dz)) <= 0.5 * n * nz
    assert lat.dx == pytest.approx(R / (n + 0.5)) and lat.dx <= DX
    # no fluid particle closer than half of Δz to the floor; the wall: the outer ring starts
    # Δr/2 off it and the relaxation of the columns (`geometry._relax_columns`) moves it by a
    # few per cent of Δr (at most 3.5 % at R/dx = 8, 12, 20, measured), its mean kept at Δr/2
    assert fpos[:, 2].min() >= 0.5 * lat.dz - 1e-9
    r = np.hypot(fpos[:, 0], fpos[:, 1])
    gap = R - r  # every column, the floor's layer too: 0.5 Δr less the 3.5 % measured
    assert gap.min() >= 0.46 * lat.dx, f"a fluid column {gap.min() / lat.dx:.3f} Δr off the wall"
    outer = r > R - lat.dx
    assert (R - r[outer]).mean() == pytest.approx(0.5 * lat.dx, rel=0.01)
    layers = 3
    wall = tank.surface_particles(lat, layers)
    _check_wall(tank, wall, layers, lat.dx)
    # the side wall's particles: layers rings up to the tank top; the bottom: layers discs
    side = wall.side == G.SIDES["wall"]
    assert np.all(np.abs(wall.normal[side, 2]) < 1e-12), "a side-wall normal must be horizontal"
    r = np.hypot(wall.pos[side, 0], wall.pos[side, 1])
    assert np.allclose(np.unique(np.round(r / lat.dx, 6)), n + 1 + np.arange(layers))
    # the wall's volume: the annulus R..R + 3Δr up the wall plus the disc under it
    ro = R + layers * lat.dx
    zt = math.ceil(HEIGHT / lat.dz - 1e-9) * lat.dz
    expected = math.pi * (ro * ro - R * R) * zt + math.pi * ro * ro * layers * lat.dz
    assert wall.vol.sum() == pytest.approx(expected, rel=1e-12)


def _box_surface(lo, hi):
    """The 12 outward triangles of the box lo..hi."""
    v = np.array(list(itertools.product(*zip(lo, hi, strict=True))), dtype=float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return v, np.array(tris)


def _cylinder_surface(radius, height, n=96):
    """A closed, outward triangulated cylinder about the z axis, 0 <= z <= height."""
    return cylinder_surface(radius, height, n)


def test_a_box_shaped_mesh_gives_the_box_tank_particles(tmp_path):
    """The meshed box (written as STL, read by meshio) holds the box tank's liquid particle for
    particle, and its walls are the box's plus the lid (a closed mesh has one)."""
    v, t = _box_surface((0.0, 0.0, 0.0), (0.4, 0.3, 0.5))
    path = tmp_path / "box.stl"
    meshio.write(str(path), meshio.Mesh(v, [("triangle", t)]))
    mesh = G.MeshTank(G.read_surface(str(path)), DX)
    box = G.BoxTank(0.4, 0.3, 0.5, 3)
    lat = box.lattice(DX, DEPTH)
    fm, _ = mesh.fluid(mesh.lattice(DX, DEPTH), mesh.surface("flat", DEPTH, 0.0))
    fb, _ = box.fluid(lat, box.surface("flat", DEPTH, 0.0))
    key = lambda p: np.round(p / (0.5 * DX)).astype(int)  # noqa: E731
    assert {tuple(k) for k in key(fm)} == {tuple(k) for k in key(fb)}
    wm, wb = mesh.surface_particles(mesh.lattice(DX, DEPTH), 2), box.surface_particles(lat, 2)
    below = wm.pos[:, 2] < 0.5
    assert {tuple(k) for k in key(wm.pos[below])} == {tuple(k) for k in key(wb.pos)}
    _check_wall(mesh, wm, 2, DX)


def test_mesh_inside_test_and_distance_match_the_analytic_cylinder():
    """Parity of the vertical ray and the nearest-triangle distance against the analytic
    cylinder, at random points off the surface (the 96-gon is within R(1 − cos(π/96)) = 0.13
    mm of the circle)."""
    v, t = _cylinder_surface(R, HEIGHT)
    surf = G.check_surface(v, t)
    assert surf.volume() == pytest.approx(math.pi * R * R * HEIGHT, rel=1e-3)
    mesh = G.MeshTank(surf, DX)
    rng = np.random.default_rng(1)
    p = rng.uniform([-0.3, -0.3, -0.05], [0.3, 0.3, 0.45], size=(20000, 3))
    exact = np.where(
        (np.hypot(p[:, 0], p[:, 1]) < R) & (p[:, 2] > 0) & (p[:, 2] < HEIGHT),
        -np.minimum(np.minimum(R - np.hypot(p[:, 0], p[:, 1]), p[:, 2]), HEIGHT - p[:, 2]),
        np.nan,
    )
    off = np.abs(G.CylinderTank(R, HEIGHT).signed_distance(p)) > 1e-3
    off &= np.abs(p[:, 2] - HEIGHT) > 1e-3  # the closed mesh has a lid, the open tank none
    inside = mesh.inside(p)
    truth = np.isfinite(exact)
    assert np.array_equal(inside[off], truth[off]), "parity test disagrees with the cylinder"
    sd = mesh.signed_distance(p[off & truth], reach=1.0)
    assert np.allclose(sd, exact[off & truth], atol=2e-4)


def test_a_meshed_tanks_liquid_is_kept_for_one_lattice_and_surface_alone():
    """`MeshTank` keeps the lattice's liquid points for the last lattice and surface (`fluid`
    and `gap_points` ask in turn): another surface or lattice gets its own, as a fresh tank
    would give it, and the first surface its first answer again."""
    surf = G.check_surface(*_cylinder_surface(R, HEIGHT))
    mesh = G.MeshTank(surf, DX)
    lat = mesh.lattice(DX, DEPTH)
    low, high = mesh.surface("flat", DEPTH, 0.0), mesh.surface("flat", 1.5 * DEPTH, 0.0)
    a, _ = mesh.fluid(lat, low)
    b, _ = mesh.fluid(lat, high)
    assert len(b) > len(a)
    assert np.array_equal(b, G.MeshTank(surf, DX).fluid(lat, high)[0])
    assert np.array_equal(mesh.fluid(lat, low)[0], a)
    coarse = mesh.lattice(2 * DX, DEPTH)
    assert np.array_equal(mesh.fluid(coarse, low)[0], G.MeshTank(surf, DX).fluid(coarse, low)[0])


def test_mesh_inside_test_counts_a_crossing_on_an_edge_once():
    """A cube's floor and lid are each split along the diagonal x = y, and the lattice's
    columns (i + ½) Δ, (i + ½) Δ run down it exactly: each crossing there counts for one of the
    diagonal's two triangles (`geometry._counts`), so the cube holds every lattice point inside
    it (counted for both or neither, a column would be outside)."""
    v, t = _box_surface((0.0, 0.0, 0.0), (0.3, 0.3, 0.3))
    mesh = G.MeshTank(G.check_surface(v, t), DX)
    q = G._lattice_points(mesh.mesh.lo, mesh.mesh.hi, (DX, DX, DX), 1)
    truth = np.all((q > 0.0) & (q < 0.3), axis=1)
    assert np.array_equal(mesh.inside(q), truth)


def test_a_meshed_cylinder_tanks_walls_stand_in_layers_behind_its_faces():
    """The meshed cylinder's wall particles in layers (k + ½) Δ behind its mantle, as the box
    tank's behind its faces (not at the lattice's every depth, `MeshTank`), within the 96-gon's
    0.13 mm of the circle; the floor's on the lattice, and about the rim, a sharp edge, the
    lattice's points as they are; every particle outside the liquid's region, its foot on the
    surface, and no two nearer than Δ/2."""
    mesh = G.MeshTank(G.check_surface(*_cylinder_surface(R, HEIGHT)), DX)
    lat = mesh.lattice(DX, DEPTH)
    layers = 2
    w = mesh.surface_particles(lat, layers)
    _check_wall(mesh, w, layers, DX)
    r = np.hypot(w.pos[:, 0], w.pos[:, 1])
    mantle = (w.pos[:, 2] > 0.0) & (w.pos[:, 2] < HEIGHT)
    shell = (r[mantle] - R) / DX - 0.5
    assert np.abs(shell - np.round(shell)).max() < 0.2e-3 / DX + 1e-9
    assert set(np.round(shell).astype(int)) == set(range(layers))
    rim = ~mantle & (r > R)  # beside the floor's and the lid's rims: the lattice's own points
    on_lattice = (w.pos - mesh.mesh.lo) / DX - 0.5
    assert np.allclose(on_lattice[rim], np.round(on_lattice[rim]), atol=1e-9)
    floor = w.pos[:, 2] < 0.0
    assert np.allclose(np.unique(np.round(w.pos[floor, 2] / DX, 9)), [-1.5, -0.5])
    from scipy.spatial import cKDTree

    nn, _ = cKDTree(w.pos).query(w.pos, 2)
    assert nn[:, 1].min() > 0.5 * DX


@pytest.mark.parametrize("cells", [5, 10])
def test_each_shell_of_a_meshed_sphere_holds_its_volume_evenly(cells):
    """Each of the two shells inside a meshed sphere of radius R = 5Δ and 10Δ (the held
    body of `held_bodies`, its icosphere split four times) holds its spherical shell's
    volume, 4π((R − kΔ)³ − (R − (k+1)Δ)³)/3Δ³ particles, within 3 %, where the lattice
    points moved onto it hold +6.5 and −7.1 % at 5Δ (the lattice-point count of a sphere);
    no two nearer than 0.6 Δ (the lattice points moved: 0.35–0.47 Δ)."""
    from scipy.spatial import cKDTree

    from fsi.studies.held_bodies import icosphere

    dx = 0.01
    radius, centre = cells * dx, np.array([0.3, 0.3, 0.3])
    v, t = icosphere(radius, 4)
    body = G.MeshObstacle(G.check_surface(v + centre, t), dx)
    w = body.surface_particles(G.Lattice(dx, dx, dx, 3), 2)
    for k in range(2):
        shell = np.abs(w.dist / dx - (k + 0.5)) < 0.25
        share = 4.0 / 3.0 * math.pi * ((radius - k * dx) ** 3 - (radius - (k + 1) * dx) ** 3)
        assert shell.sum() == pytest.approx(share / dx**3, rel=0.03), f"shell {k}"
        nn, _ = cKDTree(w.pos[shell]).query(w.pos[shell], 2)
        assert nn[:, 1].min() > 0.6 * dx, f"shell {k}: particles {nn[:, 1].min() / dx:.2f} Δ apart"


def test_open_and_inconsistent_meshes_are_refused():
    v, t = _box_surface((0, 0, 0), (1, 1, 1))
    with pytest.raises(G.MeshError, match="not closed"):
        G.check_surface(v, t[1:])
    flipped = t.copy()
    flipped[0] = flipped[0, ::-1]
    with pytest.raises(G.MeshError, match="normals disagree"):
        G.check_surface(v, flipped)
    inward = G.check_surface(v, t[:, ::-1])  # consistently inwards: turned outwards
    assert inward.volume() == pytest.approx(1.0)


def _icosphere(centre, radius):
    """(vertices, outward triangles) of the icosahedron split twice, on a sphere."""
    from fsi.studies.held_bodies import icosphere

    v, t = icosphere(radius, 2)
    return v + np.asarray(centre), t


def test_obstacles_leave_the_liquid_half_a_spacing_off_their_faces():
    tank = G.BoxTank(0.8, 0.5, 0.7, 3)
    lat = tank.lattice(DX, 0.3)
    fluid, _ = tank.fluid(lat, tank.surface("flat", 0.3, 0.0))
    obstacles = [
        G.OrientedBox((0.4, 0.25, 0.1), (0.25, 0.1, 0.025), G.plate_axes((1, 0, 0)), 3),
        G.CylinderObstacle((0.2, 0.25, 0.15), 0.05, 0.3),
        G.OrientedBox((0.65, 0.1, 0.05), (0.05, 0.05, 0.05), np.eye(3), 3),
        G.MeshObstacle(G.check_surface(*_icosphere((0.6, 0.35, 0.15), 0.06)), DX),
    ]
    keep = G.clear_of(obstacles, fluid, 0.5 * DX)
    for ob in obstacles:
        assert ob.signed_distance(fluid[keep]).min() >= 0.5 * DX - 1e-9
        w = ob.surface_particles(lat, 2)
        assert np.all(ob.signed_distance(w.pos) < 0), "an obstacle particle outside its solid"
        assert np.allclose(-ob.signed_distance(w.pos), w.dist, atol=1e-9)
        # normals point out of the solid: the foot x + d n is on its face, x + 2 d n outside
        assert np.allclose(ob.signed_distance(w.pos + w.dist[:, None] * w.normal), 0, atol=1e-9)
        assert np.all(ob.signed_distance(w.pos + 2 * w.dist[:, None] * w.normal) > 0)
    # the column's outer ring lies half its ring spacing inside its surface, like a wall's
    col = obstacles[1].surface_particles(lat, 2)
    side = np.abs(col.normal[:, 2]) < 0.5
    assert col.dist[side].min() == pytest.approx(0.5 * 0.05 / (math.floor(0.05 / DX) + 0.5))
    # the meshed sphere's particles in layers (k + ½) s deep, as a flat wall's, not at the
    # lattice's every depth (`MeshObstacle`; s its lattice's spacing, at most DX)
    ball = obstacles[3]
    s = min(G.fitted(x, DX)[1] for x in ball.mesh.hi - ball.mesh.lo)
    shell = ball.surface_particles(lat, 2).dist / s - 0.5
    assert np.abs(shell - np.round(shell)).max() < 0.02
    # the plate's particles fill its 0.05 m thickness: two layers across
    plate = obstacles[0].surface_particles(lat, 2)
    assert np.allclose(np.unique(np.round(plate.pos[:, 0], 9)), [0.3875, 0.4125])


def test_a_tilted_box_volume_below_a_level_is_the_cut_prism():
    """A box of sides L × W × L turned 45° about y stands on an edge: its x–z section is a
    square on a corner, so below a height h over that corner lies a triangle of area h² (h at
    most L/√2), and the volume under z = z_low + h is h² W; under its centre half of L² W, over
    its top all of it. In 2D the same square, one unit deep, gives the areas (by hand)."""
    L, W, c = 0.2, 0.1, np.array([0.3, 0.2, 0.4])
    a = math.radians(45.0)
    n = (-math.sin(a), 0.0, math.cos(a))
    for dim, depth in ((3, W), (2, 1.0)):
        box = G.OrientedBox(c, (0.5 * W, 0.5 * L, 0.5 * L), G.plate_axes(n), dim)  # e1 along y
        low = c[2] - L / math.sqrt(2.0)
        for h in (0.03, 0.1, L / math.sqrt(2.0)):
            assert box.volume_below(low + h) == pytest.approx(h * h * depth, rel=1e-12)
        assert box.volume_below(low - 0.01) == 0.0
        assert box.volume_below(c[2] + L) == pytest.approx(L * L * depth, rel=1e-12)
    # a thin box turned off every axis (its normal 0.5 rad from z, 0.3 rad round it): all of
    # it over its top, and half under its centre (the box is symmetric about it)
    axes = G.plate_axes((math.sin(0.5) * math.cos(0.3), math.sin(0.5) * math.sin(0.3),
                         math.cos(0.5)))  # fmt: skip
    box = G.OrientedBox(c, (0.5 * L, 0.5 * W, 0.02), axes, 3)
    assert box.volume_below(c[2] + L) == pytest.approx(L * W * 0.04, rel=1e-12)
    assert box.volume_below(c[2]) == pytest.approx(0.5 * L * W * 0.04, rel=1e-12)


def test_cylinder_f1_formula():
    """f1 = (1/2π) √(g ξ1/R tanh(ξ1 H/R)) for R = 0.25 m, H = 0.25 m, by hand: 1.3192 Hz."""
    xi = 1.8411837813406593
    by_hand = math.sqrt(9.81 * xi / 0.25 * math.tanh(xi)) / (2 * math.pi)
    assert cylinder_sloshing_frequency(0.25, 0.25) == pytest.approx(by_hand, rel=1e-14)
    assert by_hand == pytest.approx(1.3192, abs=1e-4)


def _tank_scene(tank, dim=3, obstacles=(), walls=(), spacing=DX):
    data = {
        "scene": {"name": "geo", "dimension": dim},
        "tank": tank,
        "fluid": {"numerics": {"spacing": spacing}},
    }
    if obstacles:
        data["obstacle"] = list(obstacles)
    if walls:
        data["wall"] = list(walls)
    return data


CYL = {"shape": "cylinder", "radius": R, "height": HEIGHT, "fill_depth": DEPTH}
BOX = {"length": 0.8, "width": 0.5, "height": 0.7, "fill_depth": 0.3}


def test_cylinder_wall_has_every_layer_asked_for():
    """boundary_layers beyond a kernel support's reach (6 at h = 1.5 Δr, which reaches 3 wall
    rings): the side wall still has that many rings, n + 1 ... n + 6 (it had 3)."""
    tank = G.CylinderTank(R, HEIGHT)
    lat = tank.lattice(DX, DEPTH)
    n = tank.rings(DX)
    wall = tank.surface_particles(lat, 6)
    side = wall.side == G.SIDES["wall"]
    r = np.hypot(wall.pos[side, 0], wall.pos[side, 1])
    assert np.allclose(np.unique(np.round(r / lat.dx, 6)), n + 1 + np.arange(6))


@pytest.mark.parametrize(
    ("data", "field", "words"),
    [
        (_tank_scene(CYL, dim=2), "tank.shape", "dimension = 3"),
        (_tank_scene({**CYL, "fill_depth": 0.5}), "tank.fill_depth", "below the tank height"),
        (_tank_scene({**CYL, "length": 0.5}), "tank.length", "not a field of a 'cylinder'"),
        (_tank_scene({**CYL, "initial_surface": "cosine", "initial_amplitude": 0.01}),
         "tank.initial_surface", "first_mode"),
        (_tank_scene(BOX, obstacles=[{"kind": "box", "centre": [2, 0.25, 0.1],
                                      "size": [0.1, 0.1, 0.1]}]), "obstacle[0].centre", "outside"),
        (_tank_scene(BOX, obstacles=[{"kind": "box", "centre": [0.78, 0.25, 0.1],
                                      "size": [0.1, 0.1, 0.1]}]), "obstacle[0].centre", "cuts"),
        (_tank_scene(CYL, obstacles=[{"kind": "cylinder", "centre": [0.2, 0, 0.1],
                                      "radius": 0.1, "height": 0.2}]), "obstacle[0].centre",
         "cuts"),
        (_tank_scene(BOX, obstacles=[{"kind": "plate", "centre": [0.4, 0.25, 0.1],
                                      "size": [0.5, 0.2], "thickness": 0.02}]),
         "obstacle[0].thickness", "reach across"),
        (_tank_scene(BOX, obstacles=[{"kind": "box", "centre": [0.4, 0.25, 0.1], "radius": 1,
                                      "size": [0.1, 0.1, 0.1]}]), "obstacle[0].radius",
         "not a field"),
        (_tank_scene(BOX, dim=2, obstacles=[{"kind": "cylinder", "centre": [0.4, 0, 0.1],
                                             "radius": 0.1, "height": 0.1}]),
         "obstacle[0].kind", "2D"),
        (_tank_scene(CYL, walls=[{"side": "x-", "thickness": 0.01,
                                  "material": {"E": 2e11, "density": 7850}}]), "wall[0].side",
         "a cylinder tank has the deformable sides ['wall', 'bottom']"),
    ],
)  # fmt: skip
def test_bad_geometry_is_refused_with_the_field_named(data, field, words):
    with pytest.raises(scenes.SceneError) as err:
        scenes.from_dict(data)
    assert f"'{field}'" in str(err.value) and words in str(err.value), str(err.value)


def test_open_or_inconsistent_mesh_file_is_refused_by_the_scene(tmp_path):
    v, t = _box_surface((0, 0, 0), (0.4, 0.3, 0.5))
    path = tmp_path / "open.stl"
    meshio.write(str(path), meshio.Mesh(v, [("triangle", t[2:])]))
    tank = {"shape": "mesh", "mesh_file": str(path), "fill_depth": 0.2}
    with pytest.raises(scenes.SceneError, match="'tank.mesh_file'.*not closed"):
        scenes.from_dict(_tank_scene(tank))
    good = tmp_path / "box.stl"
    meshio.write(str(good), meshio.Mesh(v, [("triangle", t)]))
    s = scenes.from_dict(_tank_scene({**tank, "mesh_file": str(good)}))
    assert s.tank.height == pytest.approx(0.5)  # the mesh's height
    # the liquid's count estimated by a coarse inside test: 16 x 12 x 8 lattice particles
    assert s.derived.n_fluid == pytest.approx(16 * 12 * 8, rel=0.05)
    assert s.derived.f1 is None
    with pytest.raises(scenes.SceneError, match="'tank.fill_depth'"):
        scenes.from_dict(_tank_scene({**tank, "mesh_file": str(good), "fill_depth": 0.6}))


def test_geometry_scenes_round_trip(root):
    """scene.resolved.toml of a cylinder and of a baffled tank reads back to the same scene."""
    for name in ("cylindrical_tank_rigid", "cylindrical_tank_seismic", "baffled_tank"):
        s = scenes.load(root / f"scenes/{name}.toml")
        assert scenes.from_dict(scenes.to_dict(s), source=s.source) == s, name
