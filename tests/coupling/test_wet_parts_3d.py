"""3D parts wet on both faces ([[wet_part]] of a 3D scene: a flat shell standing in the liquid):
its particles and their binding, the refusals of `fsi check`, the shipped scene run, and the
weir at rest against hydrostatics and the cantilever strip (slow tier).

References, each stated where it is used: the hydrostatic force ρ g d² W / 2 and moment
ρ g d³ W / 6 on one face; the Kirchhoff/Mindlin cantilever strip under the triangular load
(fsi/studies/wet_part_3d.py); a zero net load with the same liquid on both faces.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
from test_wet_parts import _refused  # the 2D parts' refusal check (the same messages)

import fsi.scene as scenes
from fsi import cli
from fsi.studies import wet_part_3d as study

ROOT = Path(__file__).resolve().parents[2]
SCENE = ROOT / "scenes" / "gate_3d.toml"


def test_package_copy_is_the_scene():
    """The study's package copy (fsi/studies/gate_3d.toml) is scenes/gate_3d.toml."""
    assert (ROOT / "fsi" / "studies" / "gate_3d.toml").read_text() == SCENE.read_text()


def test_scene_checks_and_runs(tmp_path, capsys):
    """`fsi check` accepts scenes/gate_3d.toml and `fsi run` runs it coupled (10 structure
    steps): the weir's shell series written, the cost split into fluid, structure, transfer."""
    assert cli.main(["check", str(SCENE)]) == 0
    out = tmp_path / "o"
    assert (
        cli.main(["-q", "run", str(SCENE), "--out", str(out), "--set", "scene.duration=0.01"]) == 0
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["model"] == "coupled" and summary["structure_steps"] == 10
    assert set(summary["cost_s"]) == {"fluid", "structure", "transfer"}
    assert (out / "shell" / "weir.xdmf").exists()


def test_plate_particles_fill_the_thickness_and_bind_to_the_mid_surface():
    """The weir's particles: the plate's thickness filled on the liquid's lattice (10 across the
    width, 16 up the height, 2 through the thickness at Δ = 10 mm), plus the tank's particles
    in its shadow inside the side walls and the floor it touches (fsi/fluid/wet_parts.py), all
    within the thickness; bound to the shell's mid-surface with |d| ≤ t/2 along n0 = e_x, each
    foot ξ the particle's projection clipped to the plate."""
    from fsi.driver import CoupledModel

    sc = scenes.load(SCENE)
    wp = sc.wet_parts[0]
    m = CoupledModel(sc)
    fl, wet = m.fluid.fluid, m.scheme.wet[0]
    x, _ = fl.wall_positions(wet.ids)
    half = 0.5 * wp.thickness
    assert np.all(np.abs(x[:, 0] - wp.start[0]) < half)
    inside = (x[:, 1] > 0) & (x[:, 1] < 0.1) & (x[:, 2] > 0) & (x[:, 2] < 0.16)
    assert inside.sum() == 10 * 16 * 2
    shadow = x[~inside]
    layers = sc.fluid.numerics.boundary_layers * sc.fluid.numerics.spacing
    assert np.all((shadow[:, 1] > -layers) & (shadow[:, 1] < 0.1 + layers))
    assert np.all((shadow[:, 2] > -layers) & (shadow[:, 2] < 0.16))
    b = wet.particles
    assert np.allclose(b.normal, [1.0, 0.0, 0.0])
    assert np.all(np.abs(b.offset) < half)
    assert np.allclose(b.xi[:, 0], wp.start[0])
    assert np.allclose(b.xi[:, 1:], np.clip(x[:, 1:], 0.0, [0.1, 0.16]))


def test_plate_particles_move_with_the_shell():
    """After the weir's static deflection under the liquid, each of its particles stands at
    x0 + u(ξ) + d θ(ξ) × n0 (the fibre through its foot ξ, fsi/structure/binding.py), u and θ
    evaluated here with DOLFINx's own point evaluation rather than the binding's interpolation
    matrix; the top row's two faces part vertically by their distance times θ_y (the rotation
    turns the fibre), one rotation across the width (a strip), and the row moves downstream
    (+x) with the tip probe."""
    from dolfinx import fem

    from fsi.driver import CoupledModel

    m = CoupledModel(scenes.load(SCENE))
    m.scheme.initialise()
    s = m.structure.structure
    wet = m.scheme.wet[0]
    part = s._part("weir")
    d, _ = s.state_arrays()["weir"]
    w = fem.Function(part.model.V)
    w.x.array[:] = d
    b = wet.particles
    u = np.asarray(w.sub(0).collapse().eval(b.xi, b.cells)).reshape(len(b.xi), -1)
    rot = np.asarray(w.sub(1).collapse().eval(b.xi, b.cells)).reshape(len(b.xi), -1)
    expected = b.x0 + u + b.offset[:, None] * np.cross(rot, b.normal)
    x, _ = s.surface_state(b)
    assert np.allclose(x, expected, rtol=0.0, atol=1e-12)
    tip = s.probe_values()["tip_x"]
    assert tip > 1e-3  # the weir leans downstream under the liquid
    top = np.isclose(b.xi[:, 2], b.xi[:, 2].max()) & (b.xi[:, 1] > 0) & (b.xi[:, 1] < 0.1)
    # the top row, Δ/2 below the probe: the fibre there lags the tip by about θ Δ/2, 4 % of it
    assert 0.9 * tip < (x - b.x0)[top, 0].mean() < tip
    assert np.ptp(rot[top, 1]) < 0.05 * np.abs(rot[top, 1]).max()  # a strip: one tip rotation
    plus = top & (b.offset > 0)
    minus = top & (b.offset < 0)
    spread = (x - b.x0)[minus, 2].mean() - (x - b.x0)[plus, 2].mean()
    width = b.offset[plus].mean() - b.offset[minus].mean()
    assert rot[top, 1].mean() > 0.0  # about +y: the fibre leans downstream, +z towards +x
    assert np.isclose(spread, width * rot[top, 1].mean(), rtol=1e-6)


def test_plate_with_free_edges_in_the_liquid_claims_only_the_floor():
    """A plate over the middle 0.06 m of the width, its left and right edges free inside the
    liquid: `fsi check` accepts it, and of the tank's particles only the floor's under its
    foot (2 layers × 6 across × 2 through) follow it, none of the side walls'."""
    from fsi.fluid.solver import FluidSolver

    data = _data()
    data["wet_part"][0].update(start=[0.16, 0.02, 0.0], end=[0.16, 0.08, 0.16])
    fl = FluidSolver(scenes.from_dict(data))
    x, _ = fl.wall_positions(fl.wall_particles("weir"))
    assert np.all((x[:, 1] > 0.02) & (x[:, 1] < 0.08))
    assert (x[:, 2] > 0).sum() == 6 * 16 * 2 and (x[:, 2] < 0).sum() == 2 * 6 * 2


def test_plate_frame_keeps_the_edges_of_vertical_plates_and_turns_with_the_normal():
    """(e1, e2, n0) of `plate_frame`: the vertical plates' frames as their edges were named
    (left/right along the horizontal axis, bottom/top along z, n0 the positive axis), a
    horizontal plate's along x and y with n0 = +z, an inclined plate's e1 horizontal and e2
    up its slope, each right-handed up to the sign of e1 × e2 · n0 and orthonormal."""
    from fsi.fluid.wet_parts import plate_frame

    eye = np.eye(3)
    assert np.array_equal(plate_frame([0.16, 0.0, 0.0], [0.16, 0.1, 0.16]), eye[[1, 2, 0]])
    assert np.array_equal(plate_frame([0.3, 0.1, 0.0], [0.0, 0.1, 0.2]), eye[[0, 2, 1]])
    assert np.array_equal(plate_frame([0.0, 0.0, 0.06], [0.15, 0.1, 0.06]), eye)
    a = np.radians(30.0)
    n = [-np.sin(a), 0.0, np.cos(a)]
    f = plate_frame([0.1, 0.0, 0.0], [0.1 + np.cos(a), 0.1, np.sin(a)], n)
    assert np.allclose(f @ f.T, eye, atol=1e-15)
    assert np.allclose(f, [[0, 1, 0], [np.cos(a), 0, np.sin(a)], n], atol=1e-15)
    down = plate_frame([0.0, 0.0, 0.06], [0.15, 0.1, 0.06], [0.0, 0.0, -2.0])
    assert np.allclose(down, [[1, 0, 0], [0, 1, 0], [0, 0, -1]])  # the "+" face down
    assert plate_frame([0.1, 0.0, 0.0], [0.2, 0.1, 0.1], [1.0, 0.0, 0.0]) is None


@pytest.mark.parametrize("case", ["shelf", "tilted_30"])
def test_turned_plates_particles_fill_the_thickness_and_bind_to_the_mid_surface(case):
    """A horizontal shelf and one tilted by 30° about its length (fsi/studies/
    submerged_plate.py): the plate's own particles fill its box on the plate's lattice,
    15 × 6 × 2 at Δ = 10 mm, within ±t/2 of the mid-surface; each bound with the normal n0,
    its foot ξ on the mid-plane, inside the rectangle in the plate's frame, its offset the
    distance along n0; the liquid no nearer the faces than Δ/2 (the lattice's clearance); the
    tilted shelf's bottom and top edges, whose in-plane normal ±e2 lies off the axes, record
    no axis (their hard support is the twist penalty), its left and right ones ±e_x."""
    from fsi.driver import CoupledModel
    from fsi.fluid.equations import FLUID
    from fsi.fluid.wet_parts import plate_frame
    from fsi.studies import submerged_plate

    sc = submerged_plate.scene(case)
    wp = sc.wet_parts[0]
    m = CoupledModel(sc)
    fl, wet = m.fluid.fluid, m.scheme.wet[0]
    e = plate_frame(wp.start, wp.end, wp.normal)
    x, _ = fl.wall_positions(wet.ids)
    q = (x - np.asarray(wp.start)) @ e.T
    size = (np.subtract(wp.end, wp.start) @ e.T)[:2]
    half = 0.5 * wp.thickness
    own = np.all((q[:, :2] > 0.0) & (q[:, :2] < size), axis=1)
    assert own.sum() == round(size[0] / 0.01) * round(size[1] / 0.01) * 2
    assert np.all(np.abs(q[:, 2]) < half)
    b = wet.particles
    assert np.allclose(b.normal, e[2], atol=1e-15)
    assert np.allclose(b.offset, q[:, 2], atol=1e-12)
    xi = (b.xi - np.asarray(wp.start)) @ e.T
    assert np.allclose(xi[:, 2], 0.0, atol=1e-12)
    assert np.all((xi[:, :2] > -1e-12) & (xi[:, :2] < size + 1e-12))
    assert np.allclose(xi[own, :2], q[own, :2], atol=1e-12)
    liquid = fl.pos[fl.kind == FLUID]
    ql = (liquid - np.asarray(wp.start)) @ e.T
    over = np.all((ql[:, :2] > 0.0) & (ql[:, :2] < size), axis=1)
    assert np.abs(ql[over, 2]).min() >= half + 0.5 * 0.01 * (1.0 - 1e-9)
    edges = m.structure.structure._part("plate").model.sm.edges
    turned = {"bottom", "top"} if case != "shelf" else set()  # in-plane normal ±e2, off the axes
    assert {k for k, info in edges.items() if info.normal < 0} == turned


def test_tilted_plate_from_rounded_numbers_lies_on_one_plane():
    """A scene's corners and normal written to a few digits (the 30° shelf's, to 6 and 3):
    `fsi check` accepts them, (end − start)·n being 6e-6 of |end − start|, within the 1e-3
    allowed; the shell's nodes lie on the plane through the corners' midpoint normal to n,
    and its particles' feet on the same plane."""
    from fsi.driver import CoupledModel
    from fsi.studies import submerged_plate

    data = submerged_plate.scene("tilted_30")
    wp = data.wet_parts[0]
    raw = _data()
    raw["tank"].pop("column_length")
    raw["wet_part"][0].update(
        start=[round(v, 6) for v in wp.start], end=[round(v, 6) for v in wp.end],
        normal=[0.0, -0.5, 0.866], supports={"left": "clamped"}, name="plate",
    )  # fmt: skip
    raw["probe"] = []
    sc = scenes.from_dict(raw)
    m = CoupledModel(sc)
    n = np.array([0.0, -0.5, 0.866]) / np.linalg.norm([0.0, -0.5, 0.866])
    mid = 0.5 * (np.asarray(sc.wet_parts[0].start) + np.asarray(sc.wet_parts[0].end))
    x = m.structure.structure._part("plate").model.mesh.geometry.x
    assert np.abs((x - mid) @ n).max() < 1e-12
    assert np.abs((m.scheme.wet[0].particles.xi - mid) @ n).max() < 1e-12
    raw["wet_part"][0]["normal"] = [0.0, -0.5, 0.8]  # 1.3e-2 off the plane: refused
    assert "(end − start)·n = " in _refused(raw, "wet_part[0].end")


def _data() -> dict:
    return copy.deepcopy(study.scene_data())


@pytest.mark.parametrize(
    ("change", "field", "words"),
    [
        (lambda d: d["wet_part"][0].update(end=[0.2, 0.1, 0.16]), "wet_part[0].end",
         "share exactly one of their x, y, z"),
        (lambda d: d["wet_part"][0].update(end=[0.16, 0.1, 0.0]), "wet_part[0].end",
         "share exactly one of their x, y, z"),
        (lambda d: d["wet_part"][0].update(normal=[1.0, 0.0, 1.0]), "wet_part[0].end",
         "in the plane normal to it"),
        (lambda d: d["wet_part"][0].update(normal=[0.0, 0.0, 0.0]), "wet_part[0].normal",
         "non-zero"),
        (lambda d: d["wet_part"][0].update(end=[0.16, 0.015, 0.16]), "wet_part[0].end", "width"),
        (lambda d: d["wet_part"][0].update(supports={"start": "clamped"}),
         "wet_part[0].supports.start", "allowed ['bottom', 'top', 'left', 'right']"),
        (lambda d: d["wet_part"][0].update(supports={"top": "free"}), "wet_part[0].supports",
         "needs a support"),
        (lambda d: d["wet_part"][0].update(thickness=0.01), "wet_part[0].thickness", "at least"),
        (lambda d: d["wet_part"][0].update(start=[0.16, -0.05, 0.0]), "wet_part[0].start",
         "cuts a wall"),
        (lambda d: (d["coupling"].update(load="pressure"),
                    d["structure"]["numerics"].update(time_step=5e-4, rayleigh_beta=1e-4)),
         "structure.numerics.time_step", "(wet_part[0]: 0.271;"),
        (lambda d: d["fluid"]["numerics"].update(wall="mdbc", boundary_layers=3),
         "fluid.numerics.wall", "dbc"),
    ],
)  # fmt: skip
def test_fsi_check_refuses(change, field, words):
    """Corners that span no rectangle normal to an axis (they differ in all three coordinates,
    or share two), a normal that end − start does not lie across, a zero normal, a plate
    narrower than two spacings, a 2D end's name as a
    support, no support, a plate too thin for the kernel, one cutting a side wall, and what a
    3D wet part does not honour reliably (the pressure jump at the structure step 0.5 ms,
    ρf c0 Δt_s / (ρs t) = 1000 · 10.85 · 5e-4 / (1000 · 0.02) = 0.271, where it grows slowly,
    fsi/coupling/transfer.py; mDBC): refused with the field named and the allowed values or
    the reason."""
    data = _data()
    change(data)
    assert words in _refused(data, field)


def test_fsi_check_accepts_the_jump_on_a_thin_plate():
    """At Δ = 10 mm the plate (t = 20 mm) is thinner than 2h + Δ/2 = 35 mm, so the kernel
    support about a point on one face reaches the far face's liquid; each face's average reads
    its own side only (fsi/coupling/transfer.py), and `fsi check` accepts the pressure jump at
    the structure step 0.25 ms, ρf c0 Δt_s / (ρs t) = 1000 · 10.85 · 2.5e-4 / (1000 · 0.02) =
    0.136 ≤ 0.14, at Δ = 10 and 5 mm; it refuses 0.5 ms (0.271, where the jump still grows
    slowly) with the step's bound in the message."""
    data = _data()
    data["coupling"]["load"] = "pressure"
    data["structure"]["numerics"]["time_step"] = 2.5e-4
    for dx in (0.01, 0.005):
        data["fluid"]["numerics"]["spacing"] = dx
        assert scenes.from_dict(data).coupling.load == "pressure"
    data["structure"]["numerics"]["time_step"] = 5.0e-4
    msg = _refused(data, "structure.numerics.time_step")
    assert "(wet_part[0]: 0.271; Δt_s ≤ 0.000258 s)" in msg, msg


@pytest.mark.parametrize("case", ["weir", "submerged"])
def test_pressure_jump_at_rest(case):
    """load = "pressure" (the study's structure step 0.5 ms, set past `fsi check`, and damping
    β = 1e-4 s) at the hydrostatic initial state (no time step), Δ = 10 mm, the plate (20 mm)
    thinner than 2h + Δ/2 = 35 mm: each sample on its face, its average over its own side's
    liquid (cut at the mid-surface, fsi/coupling/transfer.py), reads ρ g (d − z)⁺ (every
    particle starts at its hydrostatic pressure, and the coupling's average carries each one's
    pressure to the sample along the body-force gradient), a sample in the dry reads zero
    though the wet face's liquid lies within 2h of it, and the Q1 interpolant of the jump is
    exact since the free surface z = d = 0.12 m is a row of pressure dofs (every 0.02 m). So,
    to round-off:

    - the weir: the dry face's samples all zero, the samples on the faces x = 0.16 ± t/2 m,
      cut at the mid-surface x = 0.16 m with the normals ±e_x, the jump's resultant ρ g d² W / 2
      along +x (towards the dry side) and its moment about the floor ρ g d³ W / 6; and its
      static tip within 0.5 % of the Mindlin cantilever strip's (fsi/studies/wet_part_3d.py;
      the shell's 4 × 8 quadratic cells: measured +0.002 %);
    - the plate submerged with the same water on both faces: no net load (|F| < 1e-9 of one
      face's ρ g W (d L − L² / 2))."""
    from fsi.coupling.transfer import pressures_from_fluid
    from fsi.driver import CoupledModel

    sc = study.scene(None, 0.6, case, "pressure")
    ref = study.references(sc)
    m = CoupledModel(sc)
    s = m.structure.structure
    force, moment = study.PlateLoad().jump(s, "weir")
    if case == "submerged":
        assert abs(force) < 1e-9 * ref["force_N"], force
        assert abs(moment) < 1e-9 * ref["moment_Nm"], moment
        return
    wet = m.scheme.wet[0]
    x0 = wet.pressure_points.x0
    planes = wet.planes(x0)
    faces = pressures_from_fluid(m.fluid.fluid, {"w": x0}, m.scheme.order, {"w": planes})
    n = len(faces["w"]) // 2  # the "+" face's samples (+x, downstream, dry), then the "−" face's
    x_mid, half = sc.wet_parts[0].start[0], 0.5 * sc.wet_parts[0].thickness
    assert np.allclose(x0[:n, 0], x_mid + half) and np.allclose(x0[n:, 0], x_mid - half)
    normal = np.zeros((2 * n, 3))
    normal[:n, 0], normal[n:, 0] = 1.0, -1.0
    assert np.allclose(planes[:, 0], x_mid) and np.allclose(planes[:, 1:3], x0[:, 1:3])
    assert np.allclose(planes[:, 3:], normal, rtol=0.0, atol=1e-15)
    assert np.all(faces["w"][:n] == 0.0), "the dry face reads no pressure"
    assert faces["w"][n:].max() > 0.0
    assert abs(force / ref["force_N"] - 1.0) < 1e-9, force
    assert abs(moment / ref["moment_Nm"] - 1.0) < 1e-9, moment
    tip = s.probe_values()["tip_x"]
    assert abs(tip / ref["tip_m"] - 1.0) < 0.005, tip


def _mean_case(case: str, load: str = "particle_force"):
    sc = study.scene(None, 0.6, case, load)
    ref = study.references(sc)
    h = study.history(sc)
    return sc, ref, study.means(h, 0.3)


def _assert_weir_within(ref: dict, mean: dict) -> None:
    """The weir's mean force, moment and tip within 3, 4 and 4 % of the hydrostatic force, its
    moment and the cantilever strip's tip (the bounds and their reasons: the tests' docstrings)."""
    errors = {
        "force": mean["force"] / ref["force_N"] - 1.0,
        "moment": mean["moment"] / ref["moment_Nm"] - 1.0,
        "tip": mean["tip"] / ref["tip_m"] - 1.0,
    }
    print({k: f"{v:+.2%}" for k, v in errors.items()})
    assert abs(errors["force"]) < 0.03
    assert abs(errors["moment"]) < 0.04
    assert abs(errors["tip"]) < 0.04


@pytest.mark.slow
def test_weir_at_rest_against_hydrostatics_and_the_strip():
    """The weir of scenes/gate_3d.toml at Δ = 10 mm (d = 12 Δ, W = 10 Δ), the means over
    0.3–0.6 s (the damped plate settled on its static deflection; about 7 s CPU):

    - the fluid's force on its particles within 3 % of ρ g d² W / 2 (hydrostatics): the free
      surface and the floor corner are smoothed over h = 1.5 Δ, and a surface layer h deep
      carries (h/d)² = 1.6 % of the load;
    - its moment about the floor within 4 % of ρ g d³ W / 6: the particle forces act at the
      particles' centres, which place the load's centroid d/3 = 4 Δ up only to about Δ/6;
    - the tip deflection within 4 % of the Mindlin cantilever strip's under ρ g (d − z)
      (fsi/studies/wet_part_3d.py: the root moment's error carries over, the shell's 4 × 8
      quadratic cells add < 0.5 %).

    Measured: −0.09 %, −1.73 %, −0.01 %; at Δ = 5 mm −0.66 %, −1.78 %, −1.63 %, the load's
    centroid 0.66 mm (Δ/15) below d/3 at 10 mm, 0.45 mm at 5 mm
    (benchmarks/results/wet_part_3d/)."""
    _assert_weir_within(*_mean_case("weir")[1:])


@pytest.mark.slow
def test_plate_wet_on_both_faces_takes_no_net_load():
    """The same plate with water 0.12 m deep on both faces (0.11 m of liquid on one side, 0.17 m
    on the other, so the balance is not a mirror image's; about 14 s CPU): the net force on
    its particles within 1 % of the one face's hydrostatic ρ g d² W / 2, its moment within 2 %
    of ρ g d³ W / 6, its tip within 3 % of the one-sided strip's deflection (a conservation
    check: the two faces carry the same hydrostatic column, the residual is the two sides'
    slight sloshing after the start). Measured: −0.18 %, −0.42 %, +1.05 %."""
    _, ref, mean = _mean_case("both_faces")
    print(mean, ref)
    assert abs(mean["force"]) < 0.01 * ref["force_N"]
    assert abs(mean["moment"]) < 0.02 * ref["moment_Nm"]
    assert abs(mean["tip"]) < 0.03 * ref["tip_m"]


@pytest.mark.slow
def test_weir_takes_the_pressure_jump_of_hydrostatics():
    """The weir of scenes/gate_3d.toml under load = "pressure" (the jump p⁺ − p⁻ sampled on each
    face over its own side's liquid, at the structure step 0.25 ms that `fsi check` accepts and
    the damping β = 1e-4 s; fsi/coupling/transfer.py), Δ = 10 mm, the plate thinner than
    2h + Δ/2, the means over 0.3–0.6 s (about 15 s CPU), against the same references as the
    particle force:

    - the jump's resultant on the mid-surface within 3 % of ρ g d² W / 2: the free surface is
      smoothed over h = 1.5 Δ, a surface layer h deep carries (h/d)² = 1.6 % of the load;
    - its moment about the floor within 4 % of ρ g d³ W / 6 (the same surface layer at
      the lever d);
    - the tip within 4 % of the Mindlin cantilever strip's under ρ g (d − z)
      (fsi/studies/wet_part_3d.py: the moment's error carries over, the shell's cells < 0.5 %).

    Measured: −1.46 %, −0.67 %, +0.22 %; at Δ = 5 mm −0.96 %, −0.89 %, −0.70 %
    (benchmarks/results/wet_part_3d/)."""
    _assert_weir_within(*_mean_case("weir", "pressure")[1:])


@pytest.mark.slow
def test_submerged_plate_takes_no_net_pressure_jump():
    """A plate 0.08 m high, its free top 0.04 m under the 0.12 m of water that wets both faces
    (0.11 m of liquid on one side, 0.17 m on the other), load = "pressure" (each face sampled on
    it over its own side's liquid, which shares the liquid above the top edge out by the side of
    the mid-surface it lies on), Δ = 10 mm, the means over 0.3–0.6 s (about 24 s CPU):
    hydrostatics cancel across it, so the jump's resultant within 1 % of one face's ρ g W (d L −
    L² / 2) = 6.28 N, its moment within 2 % of one face's ρ g W (d L² / 2 − L³ / 3), the tip
    within 3 % of the one-sided strip's (the bounds of the particle force's plate through the
    surface: the residual is the two sides' slight sloshing after the start). Measured: −0.02 %,
    −0.04 %, −0.05 %; at Δ = 5 mm −0.05 %, −0.04 %, −0.03 %
    (benchmarks/results/wet_part_3d/)."""
    _, ref, mean = _mean_case("submerged", "pressure")
    print(mean, ref)
    assert abs(mean["force"]) < 0.01 * ref["force_N"]
    assert abs(mean["moment"]) < 0.02 * ref["moment_Nm"]
    assert abs(mean["tip"]) < 0.03 * ref["tip_m"]


@pytest.mark.slow
def test_thin_plate_wet_on_both_faces_stays_at_rest_under_the_jump():
    """The plate through the surface with water 0.12 m deep on both faces (as
    `test_plate_wet_on_both_faces_takes_no_net_load`) under load = "pressure" at Δ = 10 mm,
    where it is thinner (20 mm) than 2h + Δ/2 = 35 mm, each face sampled on it over its own
    side's liquid (fsi/coupling/transfer.py), at the study's structure step 0.25 ms
    (ρf c0 Δt_s / (ρs t) = 0.136, which `fsi check` accepts), 0.6 s (about 22 s CPU): at rest —
    the net load's part above 100 Hz below 0.5 % of one face's ρ g d² W / 2 = 7.06 N in every
    0.1 s (a vibration the staggered jump feeds grows from window to window: at 0.5 ms it passed
    1.2 % at 0.3–0.4 s and 10 % at 0.5–0.6 s), and over 0.3–0.6 s the net force, moment and tip
    within the particle force's bounds, 1, 2 and 3 % of one face's and of the one-sided strip's
    tip (hydrostatics cancel across the plate). Measured: above 100 Hz 0.0007–0.0036 N (at most
    0.05 % of one face's), the means −0.03 %, −0.02 %, +0.01 %."""
    sc = study.scene(None, 0.6, "both_faces", "pressure")
    assert sc.structure.time_step == 2.5e-4
    ref = study.references(sc)
    h = study.history(sc)
    hf = np.array(study.high_frequency_rms(h)) / ref["force_N"]
    mean = study.means(h, 0.3)
    print("above 100 Hz, of one face's:", hf, mean, ref)
    assert np.all(hf < 0.005), f"the plate sways: {hf}"
    assert abs(mean["force"]) < 0.01 * ref["force_N"]
    assert abs(mean["moment"]) < 0.02 * ref["moment_Nm"]
    assert abs(mean["tip"]) < 0.03 * ref["tip_m"]


def test_liquid_against_a_tilted_plate_starts_at_rest():
    """Hydrostatics is a state of rest (u = 0). The liquid's lattice clipped at a shelf tilted
    by 30° about its length is a staircase whose gaps the dynamic boundary holds
    (fsi/fluid/packing.py): unrelaxed, its rms speed reaches 0.026–0.029 √(g d) over the first
    20 ms at Δ = 10 mm. Relaxed (E = Σ V ∇W → 0 within 2h of the turned faces), the gap the
    clipping leaves taken back, it is held under 0.0065 √(g d) (measured 0.0055, and 0.0058 at
    60°; 0.0071 and 0.0080 with the gap left empty; the untilted shelf, on the lattice,
    0.0033), and no liquid particle lies nearer a solid than the lattice's clearance Δ/2."""
    from fsi.fluid.equations import FLUID
    from fsi.fluid.solver import FluidSolver
    from fsi.fluid.wet_parts import plate_shape
    from fsi.studies import submerged_plate

    sc = submerged_plate.scene("tilted_30")
    fl = FluidSolver(sc)
    plate = plate_shape(sc.wet_parts[0], 3)
    assert fl.n_packed > 0
    liquid = fl.pos[fl.kind == FLUID]
    gap = 0.5 * sc.fluid.numerics.spacing * (1.0 - 1e-6)
    assert plate.signed_distance(liquid).min() >= gap
    assert -fl.shape.signed_distance(liquid).max() >= gap
    rms = 0.0
    for t in (0.005, 0.01, 0.015, 0.02):
        fl.advance(t)
        v = np.linalg.norm(fl.vel[fl.kind == FLUID], axis=1)
        rms = max(rms, float(np.sqrt(np.mean(v**2))))
    assert rms < 0.0065 * np.sqrt(sc.fluid.gravity * sc.tank.fill_depth), rms


@pytest.mark.slow
@pytest.mark.parametrize(
    ("case", "load"),
    [("shelf", "particle_force"), ("tilted_30", "particle_force"), ("shelf", "pressure"),
     ("tilted_30", "pressure")],
)  # fmt: skip
def test_submerged_plate_at_rest_against_archimedes_and_the_strip(case, load):
    """A shelf wholly under water, clamped at a tank wall, twice the water's density, Δ = 10 mm
    (t = 2Δ), horizontal or tilted by 30° about its length, the means over 0.3–0.6 s
    (fsi/studies/submerged_plate.py; 40–110 s CPU each):

    - the liquid's vertical force on its particles against Archimedes' ρf g V and its y force
      against zero: within 3 % (the weir's bound). Tilted, its faces lie off the lattice, and
      the liquid is packed against them and the gap the clipping leaves taken back
      (fsi/fluid/packing.py): with the gap left empty the force was +4.7 %;
    - the tip's deflection normal to it against the Mindlin cantilever strip under its weight
      less its buoyancy, q = (ρs − ρf) g t cos α: within 4 % (the weir's bound: the shell's
      cells and the load's smoothing); the buoyancy's excess is the net load's deficit in full
      (ρs = 2 ρf), −6.1 % with the gap left empty.

    Under load = "pressure" (the jump p⁺ − p⁻ sampled on each face over its own side's liquid,
    at the structure step 0.5 ms, ρf c0 Δt_s / (ρs t) = 0.136), the jump, whose resultant acts
    along the normal only, within 3 % of ρf g t L B cos α and the tip within 4 % (the same
    bounds; tilted with the gap left empty −12.2 % and +10.9 %).

    Measured (force / tip): shelf −0.24 % / +0.76 %, tilted +1.20 % / −0.45 % (y +0.60 %);
    the jump: shelf −1.87 % / +1.24 %, tilted −1.93 % / +2.01 %
    (benchmarks/results/submerged_plate/)."""
    from fsi.studies import submerged_plate

    row = submerged_plate.run_case(case, 0.01, 0.6, load)
    force, tip = 0.03, 0.04
    assert abs(row["normal_force_error"]) < force
    assert abs(row["tip_error"]) < tip
    if load == "particle_force":
        assert abs(row["buoyancy_error"]) < force
        assert abs(row["sideways_force_fraction"]) < force
