"""The deformable bottom of a cylinder tank (fsi.structure.meshing.disc, fsi.structure.binding,
fsi.coupling): a steel disc held at its rim under the water of scenes/cylindrical_tank_bottom.
toml, against the axisymmetric circular plate (Timoshenko & Woinowsky-Krieger 1959, §15, with
Mindlin's shear term; `fsi.coupling.cases.circular_plate_reference`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fsi.scene as scenes
from fsi.coupling.cases import (
    BOTTOM,
    circular_plate_reference,
    cylinder_bottom_data,
    cylinder_bottom_scene,
    cylinder_joined_data,
    joined_tank_reference,
)
from fsi.scene import SceneError

ROOT = Path(__file__).resolve().parents[2]
C = BOTTOM
RHO_G = 1000.0 * 9.81


def test_disc_mesh_is_the_disc():
    """The O-grid's cells number m² + 4 m n_radial; their area is that of the rim's polygon of
    n = n_circ sides plus, on each side, the parabolic segment of its quadratic arc (chord
    2R sin(π/n), height R (1 − cos(π/n)), area 2/3 chord × height; 1.27e-6 short of π R² at
    n = 40), to round-off; the nodes lie in the plane z and within r <= R."""
    import ufl
    from dolfinx import fem

    from fsi.structure import meshing

    n_circ, n_radial = meshing.disc_counts(256)
    sm = meshing.disc(C["R"], n_circ, n_radial, grading=3.0, z=-0.01)
    m = n_circ // 4
    assert sm.mesh.topology.index_map(2).size_local == m * m + 4 * m * n_radial
    assert len(sm.facets("rim")) == n_circ
    area = fem.assemble_scalar(fem.form(1.0 * ufl.dx(domain=sm.mesh)))
    b, R = np.pi / n_circ, C["R"]
    exact = n_circ * R**2 * (0.5 * np.sin(2 * b) + 4 / 3 * np.sin(b) * (1 - np.cos(b)))
    assert abs(area / exact - 1) < 1e-10, f"disc area {area} against {exact}"
    x = sm.mesh.geometry.x
    assert np.allclose(x[:, 2], -0.01), "the disc is not flat at its height"
    assert np.hypot(x[:, 0], x[:, 1]).max() < R * (1 + 1e-12)


@pytest.mark.parametrize(
    ("support", "kind"),
    [
        ("clamped", "clamped"),
        ("soft_simply_supported", "simply_supported"),
        ("simply_supported", "simply_supported"),
    ],
)
def test_bottom_alone_is_the_circular_plate(support, kind):
    """The bottom alone under the liquid's head at its mid-surface, q = ρ g (H + t/2): the
    centre deflection and the one at r = a/2 within 0.05 % of the Reissner–Mindlin plate
    (measured at 256 cells: −6e-5 clamped, −2e-5 simply supported; at 64 cells −1e-3 and
    −1.1e-4; at 1024 −1.2e-6 and −6e-7: the mesh error; the hard rim, a twist penalty, gives
    −2.0e-5 and −5.5e-5, within 4e-6 of the soft one: no twist under an axisymmetric load).
    Profile, with κ = 5/6:
    clamped w = q (a² − r²)² / (64 D) + q (a² − r²) / (4 κ G t),
    simply supported w = q (a² − r²) ((5 + ν)/(1 + ν) a² − r²) / (64 D) + the same shear term
    (Timoshenko & Woinowsky-Krieger 1959, §15)."""
    from fsi.structure import loads
    from fsi.structure.solver import ShellSolver

    s = ShellSolver(cylinder_bottom_scene(rim=support), fake_fluid=True)
    part = s.parts[0]
    L, pts = loads.load_terms(part.model, part.loads)
    w = part.model.solve_static(L, pts)
    Vu, dmap = part.model.V.sub(0).collapse()
    uz = fem_values(w, Vu, dmap, part.model, [[0, 0, -C["t"] / 2], [0.5, 0, -C["t"] / 2]])
    q = RHO_G * (C["H"] + C["t"] / 2)
    a, nu, t = C["R"], C["nu"], C["t"]
    D = C["E"] * t**3 / (12 * (1 - nu**2))
    shear = q / (4 * 5 / 6 * C["E"] / (2 * (1 + nu)) * t)
    k = 1.0 if kind == "clamped" else (5 + nu) / (1 + nu)
    ref = [
        q * (a**2 - r**2) * (k * a**2 - r**2) / (64 * D) + shear * (a**2 - r**2) for r in (0, a / 2)
    ]
    assert ref[0] == pytest.approx(circular_plate_reference(q, kind), rel=1e-12)
    err = -uz / np.array(ref) - 1
    assert np.abs(err).max() < 5e-4, f"{kind}: centre, r = a/2 off the plate by {err}"


def fem_values(w, Vu, dmap, model, points) -> np.ndarray:
    """u_z of the state w at points of the mid-surface."""
    from dolfinx import fem

    u = fem.Function(Vu)
    u.x.array[:] = w.x.array[np.asarray(dmap)]
    return model.evaluate(u, np.asarray(points, float))[:, 2]


def test_binding_on_the_disc_follows_the_fibre_and_the_rim():
    """A point above the disc binds to its foot (x, y, −t/2) at the offset z + t/2; one beyond
    the rim to the rim's point radially inside it (the circle inscribed in the rim polygon at
    most, R cos(π/40) = 0.997 R), keeping where it is."""
    from fsi.structure.binding import bind
    from fsi.structure.parts import wall_part

    scene = cylinder_bottom_scene()
    part = wall_part(scene.walls[0], scene, "reduced", fake_fluid=True)
    rng = np.random.default_rng(2)
    n = 200
    th, r, z = rng.uniform(0, 2 * np.pi, n), rng.uniform(0, 0.99, n), rng.uniform(-0.3, 0.3, n)
    pts = np.column_stack([r * np.cos(th), r * np.sin(th), z])
    b = bind(part, pts)
    np.testing.assert_allclose(b.xi[:, :2], pts[:, :2], atol=1e-12, err_msg="foot moved in plane")
    np.testing.assert_allclose(b.xi[:, 2], -C["t"] / 2, atol=1e-12)
    np.testing.assert_allclose(b.offset, z + C["t"] / 2, atol=1e-12)
    out = np.array([[1.2, 0.0, -0.05], [0.0, -1.1, -0.2], [0.8, 0.8, -0.1]])
    bo = bind(part, out)
    rf = np.hypot(bo.xi[:, 0], bo.xi[:, 1])
    assert np.all((rf <= C["R"] + 1e-12) & (rf >= C["R"] * np.cos(np.pi / 40) * (1 - 1e-6)))
    np.testing.assert_allclose(
        np.arctan2(bo.xi[:, 1], bo.xi[:, 0]), np.arctan2(out[:, 1], out[:, 0])
    )
    np.testing.assert_allclose(bo.x0, out, atol=1e-12, err_msg="bound point not where it was")


@pytest.mark.parametrize("rim", ["clamped", "soft_simply_supported", "simply_supported"])
def test_coupled_bottom_holds_the_plate_deflection(rim):
    """The tank at rest (R/dx = 8, 256 cells, Δt_s = 1 ms): the hydrostatic initial state's
    centre deflection within 0.1 % of the plate's w0 under q = ρ g H + ρs g t (the sampled
    wet-face pressure is exact at rest, `fsi.coupling.transfer`; the mesh error is 6e-5), and
    over a 0.3 s run (2.3 acoustic periods 4H/c0 of the column) its mean within 1 % of w0 and
    every value within 3 % of it: no ringing. Measured: the mean +0.42 % clamped, +0.39 %
    simply supported (+0.45 % at R/dx = 10, +0.44 % at 12; the hard rim, a twist penalty,
    as the soft one: static −2.1e-5, mean +0.39 %, −0.75 … +1.85 %), the values within
    −0.8 … +2.2 %;
    the pressure's resultant on the disc +0.5 % of ρ g H π R² on average at R/dx = 8, 10 and
    12 alike, ±2 % at any instant (the SPH wall pressure's error, which the tolerances carry
    at twice its size)."""
    from fsi.driver import CoupledModel

    scene = cylinder_bottom_scene(duration=0.3, rim=rim)
    m = CoupledModel(scene)
    q = RHO_G * C["H"] + C["rho"] * 9.81 * C["t"]
    w0 = circular_plate_reference(q, "clamped" if rim == "clamped" else "simply_supported")
    static = -m.probe_values()["w"]
    assert abs(static / w0 - 1) < 1e-3, f"static state {static:.6e} m against w0 = {w0:.6e} m"
    ws = []
    while m.time < 0.3 - 1e-9:
        m.step()
        ws.append(-m.probe_values()["w"])
    ws = np.array(ws) / w0 - 1
    assert len(ws) == 300
    print(f"{rim}: static {static / w0 - 1:+.2e}, mean {ws.mean():+.4f}, "
          f"range {ws.min():+.4f} .. {ws.max():+.4f}")  # fmt: skip
    assert abs(ws.mean()) < 0.01, f"mean deflection off w0 by {ws.mean():+.4f}"
    assert np.abs(ws).max() < 0.03, f"the bottom rings: {ws.min():+.4f} .. {ws.max():+.4f}"


@pytest.mark.parametrize(
    ("name", "case"),
    [
        ("cylindrical_tank_bottom", cylinder_bottom_data),
        ("cylindrical_tank_joined", cylinder_joined_data),
    ],
)
def test_the_scene_file_is_the_case(name, case):
    """scenes/NAME.toml is the user's copy of its case in `fsi.coupling.cases`."""
    from fsi import cli

    path = ROOT / "scenes" / f"{name}.toml"
    got = scenes.load(path)
    want = scenes.from_dict(case(duration=got.duration))
    assert got.walls == want.walls and got.tank == want.tank
    assert got.fluid.numerics.spacing == want.fluid.numerics.spacing
    assert cli.main(["check", str(path)]) == 0


def _bottom(**changes) -> dict:
    data = cylinder_bottom_data()
    data["wall"][0].update(changes)
    return data


@pytest.mark.parametrize(
    ("data", "field", "words"),
    [
        (_bottom(supports={}), "wall[0].supports.rim", "required"),
        (_bottom(supports={"rim": "free"}), "wall[0].supports.rim", "three displacement"),
        (_bottom(supports={"rim": "clamped", "left": "free"}), "wall[0].supports.left", "rim"),
        (_bottom(mesh_file="meshes/cylinder_tank.py"), "wall[0].mesh_file", "meshed"),
        (
            _bottom(point_supports=[{"position": [0, 0, 0], "u": "fixed"}]),
            "wall[0].point_supports",
            "",
        ),
    ],
)
def test_what_a_cylinder_bottom_does_not_honour_is_refused(data, field, words):
    with pytest.raises(SceneError, match=field.replace("[", r"\[").replace("]", r"\]")) as err:
        scenes.from_dict(data)
    assert words in str(err.value)


@pytest.mark.parametrize(
    ("ring", "tolerance"),
    [("clamped", 5e-4), ("soft_simply_supported", 5e-3)],
)
def test_joined_wall_and_bottom_alone_against_the_tied_corner(ring, tolerance):
    """The side wall and the bottom as one folded shell, alone under the liquid's head at the
    mid-surfaces (q = ρ g (H + t/2) on the disc, ρ g (H + t/2 − z') up the wall from its
    base): the centre deflection against `joined_tank_reference` — clamped ring: the clamped
    plate of radius R + t/2 (measured −6e-5: the mesh); pinned ring: the plate and the wall
    turning together at the corner, which holds the bottom near clamped (1.25 against the
    clamped 1.05 and the free-rim 4.27 mm) — measured +0.21 % on these 260 + 520 cells, the
    same on 260 + 1040 and 969 + 2052 (the reference's neglect of the shear strain at the
    ring, O(t/a))."""
    from fsi.structure import loads
    from fsi.structure.solver import ShellSolver

    s = ShellSolver(scenes.from_dict(cylinder_joined_data(ring=ring)), fake_fluid=True)
    (part,) = s.parts
    assert part.sides == ("wall", "bottom")
    L, pts = loads.load_terms(part.model, part.loads)
    part.result["w"] = part.model.solve_static(L, pts)
    w = -s.probe_values()["w"]
    head = C["H"] + C["t"] / 2
    ref = joined_tank_reference(RHO_G * head, head, ring)
    assert abs(w / ref - 1) < tolerance, f"{ring}: {w:.6e} m against {ref:.6e} m"


def test_coupled_joined_tank_holds_the_tied_corner():
    """The joined tank at rest, coupled (R/dx = 8, the ring pinned): one wet surface carrying
    the boundary particles of the side wall and of the floor; the hydrostatic initial state's
    centre deflection within 0.5 % of `joined_tank_reference` under q = ρ g H + ρs g t (its
    own +0.2 % and the mesh), the mean over 0.3 s within 1.2 % (that and twice the SPH wall
    pressure's +0.5 %) and every value within 3 %. Measured: +0.17 %, +0.60 %, −0.4 … +2.4 %."""
    from fsi.driver import CoupledModel

    m = CoupledModel(scenes.from_dict(cylinder_joined_data(duration=0.3)))
    (wet,) = m.scheme.wet
    fluid = m.scheme.fluid
    both = np.sort(np.concatenate([fluid.wall_particles(s) for s in ("wall", "bottom")]))
    assert np.array_equal(np.sort(wet.ids), both), "the wet surface is not the wall and floor"
    q = RHO_G * C["H"] + C["rho"] * 9.81 * C["t"]
    w0 = joined_tank_reference(q, C["H"] + C["t"] / 2, "soft_simply_supported")
    static = -m.probe_values()["w"] / w0 - 1
    assert abs(static) < 5e-3, f"static state {static:+.4f} off the tied corner"
    ws = []
    while m.time < 0.3 - 1e-9:
        m.step()
        ws.append(-m.probe_values()["w"])
    ws = np.array(ws) / w0 - 1
    print(
        f"joined: static {static:+.4f}, mean {ws.mean():+.4f}, {ws.min():+.4f} .. {ws.max():+.4f}"
    )
    assert abs(ws.mean()) < 0.012, f"mean deflection off by {ws.mean():+.4f}"
    assert np.abs(ws).max() < 0.03, f"the bottom rings: {ws.min():+.4f} .. {ws.max():+.4f}"


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (lambda d: d["wall"][1].update(thickness=0.03), r"wall\[1\]\.thickness"),
        (lambda d: d["wall"][1]["material"].update(E=7e10), r"wall\[1\]\.material"),
        (
            lambda d: d["wall"][1]["supports"].update(bottom="clamped"),
            r"wall\[1\]\.supports\.bottom",
        ),
        (
            lambda d: d["probe"].append({"name": "f", "kind": "force", "shell": "bottom"}),
            r"probe\[1\]\.shell",
        ),
        (
            lambda d: [
                d["wall"][0]["supports"].update(rim="simply_supported"),
                d["wall"][1]["supports"].update(bottom="simply_supported"),
            ],
            r"wall\[0\]\.supports\.rim.*fold",
        ),  # fmt: skip
    ],
)
def test_what_the_joined_tank_does_not_honour_is_refused(change, field):
    """One folded shell: one section, one ring support (not the hard simple support: the ring
    is a fold, not a boundary), one interface force."""
    data = cylinder_joined_data()
    change(data)
    with pytest.raises(SceneError, match=field):
        scenes.from_dict(data)


def test_the_rim_belongs_to_a_cylinder_bottom_only():
    box = cylinder_bottom_data()
    box["tank"] = {"length": 2.0, "width": 2.0, "height": 1.3, "fill_depth": 1.0}
    with pytest.raises(SceneError, match=r"wall\[0\]\.supports\.rim"):
        scenes.from_dict(box)
    wall = cylinder_bottom_data()
    wall["wall"][0].update(side="wall", supports={"rim": "clamped"})
    with pytest.raises(SceneError, match=r"wall\[0\]\.supports\.rim"):
        scenes.from_dict(wall)


def test_fsi_check_takes_a_hard_rim_and_refuses_it_at_a_fold(tmp_path, capsys):
    """`fsi check` (the scene and the structure's preflight) accepts the hard simple support of
    the bottom's rim (a boundary: the twist penalty of fsi.structure.shell) and refuses it on
    the ring of the joined tank, a fold of one shell, naming the field."""
    from fsi import cli
    from fsi.io import toml_writer

    path = tmp_path / "hard.toml"
    path.write_text(toml_writer.dumps(cylinder_bottom_data(rim="simply_supported")))
    assert cli.main(["check", str(path)]) == 0, capsys.readouterr().err
    data = cylinder_joined_data(ring="simply_supported")
    path.write_text(toml_writer.dumps(data))
    assert cli.main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "wall[0].supports.rim" in err and "fold" in err, err


def test_a_mesh_tank_has_no_deformable_bottom(tmp_path):
    """A tank given as a closed surface (tank.shape = "mesh") has no bottom to mesh as a
    shell: its [[wall]] is refused, the field named."""
    import itertools

    import meshio

    v = np.array(list(itertools.product((0.0, 1.0), (0.0, 1.0), (0.0, 1.3))))
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))])
    path = tmp_path / "box.stl"
    meshio.write(str(path), meshio.Mesh(v, [("triangle", tris)]))
    data = cylinder_bottom_data()
    data["tank"] = {"shape": "mesh", "mesh_file": str(path), "fill_depth": 1.0}
    with pytest.raises(SceneError, match=r"field 'wall'.*tank.shape is 'mesh'"):
        scenes.from_dict(data)
