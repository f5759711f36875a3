"""The deformable side wall of a cylinder tank (fsi.structure.binding, fsi.coupling.transfer):
the boundary particles bound to the nearest point of the curved mid-surface, the wet-face
pressure along the local normal, and the coupled tank at rest against the membrane and bending
theory of a clamped cylindrical tank (Timoshenko & Woinowsky-Krieger 1959, §117; the
`cylinder_tank` study's formulas)."""

from __future__ import annotations

import numpy as np
import pytest

from fsi.coupling.cases import CYLINDER, cylinder_tank_data, cylinder_tank_scene
from fsi.scene import SceneError

C = CYLINDER
RHO_G = 1000.0 * 9.81


def test_binding_on_the_cylinder_is_the_radial_projection():
    """On the cylinder r = R_m the nearest point of x is R_m (x, y)/r at its height, the normal
    −(x, y)/r (towards the liquid), the offset R_m − r: exact geometry, to the quadratic cells'
    error (64 nodes around: 1e-4 of R in position, 1e-3 in the normal)."""
    from fsi.structure.binding import bind
    from fsi.structure.parts import wall_part

    scene = cylinder_tank_scene()
    part = wall_part(scene.walls[0], scene, "reduced", fake_fluid=True)
    rm = C["R"] + C["t"] / 2
    rng = np.random.default_rng(1)
    n = 300
    th, z = rng.uniform(0, 2 * np.pi, n), rng.uniform(0, C["height"], n)
    r = rng.uniform(3.5, 5.2, n)
    pts = np.column_stack([r * np.cos(th), r * np.sin(th), z])
    b = bind(part, pts)
    radial = np.column_stack([np.cos(th), np.sin(th), 0 * th])
    assert np.abs(np.hypot(b.xi[:, 0], b.xi[:, 1]) - rm).max() < 1e-4 * rm, "foot off the wall"
    assert np.abs(b.xi[:, 2] - z).max() < 1e-4 * rm, "foot at another height"
    assert np.abs(b.normal + radial).max() < 2e-3, "normal not radial inward"
    assert np.abs(b.offset - (rm - r)).max() < 1e-4 * rm, "offset is not R_m - r"
    np.testing.assert_allclose(b.x0, pts, atol=1e-12, err_msg="bound point not where it was")
    # beyond the top edge: the foot on the edge, the point keeps its distance above it
    above = bind(part, [[0.0, 4.8, C["height"] + 0.3]])
    assert abs(above.xi[0, 2] - C["height"]) < 1e-9 and abs(above.offset[0] - (rm - 4.8)) < 1e-3
    np.testing.assert_allclose(above.x0[0], [0.0, 4.8, C["height"] + 0.3], atol=1e-9)


def test_points_behind_the_wall_move_with_its_outer_face():
    """A point beyond the wall's thickness (the boundary particles' layers, up to 2.5 dx behind
    the wet face) moves as the fibre's end on the nearer face, u + (±t/2) θ × n0, not on its
    own lever d (fsi.structure.binding): for any wall state, the point 2 m out and the point
    on the outer face at its foot have the same displacement (to 1e-9: the foot found again by
    the projection), and a point
    inside the thickness (d = t/4, towards the liquid) keeps its own lever."""
    from dolfinx import fem

    from fsi.structure.binding import bind, surface_state
    from fsi.structure.parts import wall_part

    scene = cylinder_tank_scene()
    part = wall_part(scene.walls[0], scene, "reduced", fake_fluid=True)
    rm, t = C["R"] + C["t"] / 2, C["t"]
    th, z = np.radians([10.0, 100.0, 250.0]), np.array([1.0, 4.0, 7.5])
    radial = np.column_stack([np.cos(th), np.sin(th), 0 * th])
    foot = np.column_stack([rm * radial[:, :2], z])
    far = bind(part, foot + 2.0 * radial)
    face, inner = (bind(part, far.xi, offset=d) for d in (-t / 2, t / 4))
    rng = np.random.default_rng(3)
    state = (rng.standard_normal(fem.Function(part.model.V).x.array.size), None)
    moved = {k: surface_state(part, b, state)[0] - b.x0 for k, b in
             {"far": far, "face": face, "inner": inner}.items()}  # fmt: skip
    scale = np.abs(moved["face"]).max()
    assert np.abs(moved["far"] - moved["face"]).max() < 1e-9 * scale, (
        "a point behind the wall swings on its own lever"
    )
    assert np.abs(moved["inner"] - moved["face"]).max() > 1e-6 * np.abs(moved["face"]).max(), (
        "a point inside the thickness lost its lever"
    )


def _at_rest(elements: int, grading: float, duration: float) -> tuple[np.ndarray, float]:
    """The coupled tank at rest (hydrostatic initial state, R/dx = 6), sampled every 2 ms from
    0.02 s to ``duration``: (the time-mean hoop force N_θ over N_θ = p R of the membrane
    solution, p = ρ g (H − z), at z = 1..5 m on four generators (4, 5); the time-mean base
    moment over the clamped tank's M₀ = (1 − 1/(βH)) ρ g H / (2β²), β⁴ = 3(1 − ν²)/(R t)²)."""
    from fsi.driver import CoupledModel

    model = CoupledModel(cylinder_tank_scene(elements=elements, grading=grading, time_step=2e-4))
    part = model.scheme.structure.parts[0]
    m = part.model
    rm = C["R"] + C["t"] / 2
    zs = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    angles = np.radians([0.0, 45.0, 90.0, 225.0])  # on generators of nodes
    pts = np.concatenate(
        [np.column_stack([rm * np.cos(a) + 0 * zs, rm * np.sin(a) + 0 * zs, zs]) for a in angles]
    )
    hoop, base = [], []
    while model.time < duration - 1e-9:
        for _ in range(10):
            model.step()
        if model.time < 0.02 - 1e-9:
            continue
        res = m.resultants(part.integrator.function("d"), "DG", 1)
        hoop.append(m.evaluate(res["membrane_forces"], pts)[:, 1])
        base.append(m.evaluate(res["bending_moments"], [[rm, 0.0, 0.0]])[0, 0])
    assert len(hoop) == round((duration - 0.02) / 2e-3) + 1, "the samples were not taken"
    hoop_ref = np.tile(RHO_G * (C["H"] - zs) * C["R"], len(angles))
    beta = (3 * (1 - C["nu"] ** 2)) ** 0.25 / np.sqrt(C["R"] * C["t"])
    m0_ref = (1 - 1 / (beta * C["H"])) * RHO_G * C["H"] / (2 * beta**2)
    ratio = (np.mean(hoop, axis=0) / hoop_ref).reshape(len(angles), -1)
    return ratio, float(np.mean(base)) / m0_ref


def test_coupled_tank_at_rest_gives_the_membrane_hoop_force():
    """The time-mean hoop force within 3 % of p R at 1 <= z <= 5 m on every generator (β z >=
    5.9: the base layer's e^(−βz) below 0.3 %; 3 m or more under the surface, where the coarse
    liquid's pressure noise averages out: measured ±3 % instantaneous at 1–4 m, ±15–35 % at
    2 m under the surface). Measured on this mesh (40 x 13 cells, 0.06 s): within 0.6 %."""
    ratio, _ = _at_rest(512, 10.0, 0.06)
    err = ratio - 1
    assert np.abs(err).max() < 0.03, f"mean hoop force off p R (angle x z): {np.round(err, 4)}"


@pytest.mark.slow
def test_coupled_tank_at_rest_base_moment():
    """On a mesh that resolves the base's bending layer (56 x 18 cells, the first 0.05 m tall
    against 1/β = 0.17 m): the time-mean base moment within 5 % of the classical M₀ and the
    hoop force within 3 % of p R (measured: M₀ −0.9 %, hoop within 1.3 %; on 40 x 13 cells,
    the first 0.19 m tall: M₀ −15 %)."""
    ratio, m0 = _at_rest(1024, 40.0, 0.1)
    assert np.abs(ratio - 1).max() < 0.03, f"mean hoop force off p R: {np.round(ratio - 1, 4)}"
    assert abs(m0 - 1) < 0.05, f"base moment {m0:.4f} of the classical M0"


def _water_sound_speed(duration: float, record=None) -> dict:
    """The coupled steel tank at c0 = 1480 m/s (water's; the liquid's breathing stiffness
    ρ c0² 2/R = 8.8e8 Pa/m ten times the wall's hoop stiffness E t/R² = 8.4e7 Pa/m), R/dx = 6,
    the study's load (particle force) and Δt_s = 2e-5 s, on 40 x 13 cells, from the
    hydrostatic state; ``record``: a base acceleration record along x. Sampled every 12 steps
    (0.24 ms):
    the breathing (the mean over θ of the radial displacement from the static state) on the
    ring of nodes nearest z = H/2, the wall load F_x, and the static hoop deflection
    ρ g (H − z) R²/(E t) at that ring."""
    from dolfinx import fem

    from fsi.driver import CoupledModel

    excitation = None if record is None else {"kind": "record", "record": str(record),
                                              "direction": "x"}  # fmt: skip
    scene = cylinder_tank_scene(
        spacing=C["R"] / 6, duration=duration, elements=256, grading=10.0, time_step=2e-5,
        sound_speed=1480.0, load="particle_force", excitation=excitation,
    )  # fmt: skip
    model = CoupledModel(scene)
    part = model.scheme.structure.parts[0]
    m, d = part.model, fem.Function(part.model.V)
    x = m.mesh.geometry.x
    z = x[np.argmin(np.abs(x[:, 2] - C["H"] / 2)), 2]
    ring = x[np.abs(x[:, 2] - z) < 1e-9]
    radial = ring / np.hypot(ring[:, 0], ring[:, 1])[:, None]
    radial[:, 2] = 0.0

    def breathing() -> float:
        part.integrator.d.copy(d.vector)
        d.x.scatter_forward()
        return float(np.mean(np.sum(m.deflection(d, ring) * radial, axis=1)))

    b0, rows = breathing(), []
    ids = model.scheme.wet[0].ids
    while model.time < duration - 1e-9:
        for _ in range(12):
            model.step()
        f = model.fluid.fluid.wall_forces(ids)
        rows.append((model.time, breathing() - b0, f[:, 0].sum()))
    static = RHO_G * (C["H"] - z) * C["R"] ** 2 / (C["E"] * C["t"])
    return {"rows": np.array(rows), "static": static, "z": z}


@pytest.mark.slow
def test_steel_tank_at_water_sound_speed_stays_at_rest():
    """At rest the coupled tank stays in its static state: the breathing below a quarter of the
    static hoop deflection (0.50 mm at the ring, z = 3.75 m) over 0.03 s. The liquid starts in
    equilibrium with the deflected wall; what moves it is the coarse lattice settling, a few per
    cent of the load (measured: 0.017 mm, 3.4 %; 33 s, most of it binding the 9 sample points
    of each particle's patch). The wall particles swinging on the lever of their distance
    behind a 10 mm wall (fsi.structure.binding) made the particle-force coupling diverge
    within 1 ms and the pressure coupling's breathing pass the static deflection by 0.025 s."""
    res = _water_sound_speed(0.03)
    b = res["rows"][:, 1]
    assert len(b) == 125, "the samples were not taken"
    assert np.abs(b).max() < 0.25 * res["static"], (
        f"breathing {1e3 * np.abs(b).max():.4f} mm against the static {1e3 * res['static']:.3f} mm"
    )


@pytest.mark.slow
def test_steel_tank_at_water_sound_speed_rings_no_higher_after_a_pulse(tmp_path):
    """After a 0.1 g sin² base pulse of 0.05 s (the study's), the wall load's high-frequency
    part (F_x less its 2.2 ms running mean: above about 400 Hz, the wet shell–acoustic modes;
    the impulsive mode is 12.5 Hz) stays below 1 % of the code's impulsive base shear m_i S
    (6.6e5 N, EN 1998-4 A.3.2.2 at the potential-flow frequency) over 0.06–0.1 s, a few times
    the liquid's own acoustic noise (0.6–2.9 kN rms in the same tank with a wall 100 times
    stiffer): measured 2.0 kN over 0.06–0.08 s and 4.6 kN over 0.08–0.1 s (the coupled
    default Newmark γ = 0.6; 90 s). With the wall particles given the wall's velocity
    interpolated instead of their chord's (fsi.coupling.scheme), which compresses the liquid
    half a structure step late, it grew ×2 every 10 ms (the particles loading the wall at
    their feet): 63 kN by 0.07 s, 540 kN by 0.09 s."""
    from fsi.studies.cylinder_flexible import code_histories, pulse

    ts, acc = pulse(0.1 * 9.81, 0.05, 0.1)
    record = tmp_path / "pulse.csv"
    np.savetxt(record, np.column_stack([ts, acc]), delimiter=",")
    rows = _water_sound_speed(0.1, record)["rows"]
    t, fx = rows[:, 0], rows[:, 2]
    mean = np.convolve(fx, np.ones(9) / 9, mode="same")
    late = (t > 0.06) & (t < 0.1 - 1.2e-3)  # clear of the running mean's end
    rms = float(np.sqrt(np.mean((fx - mean)[late] ** 2)))
    shear = np.abs(code_histories(t, ts, acc, 12.5)["shear"]).max()  # potential flow: 12.5 Hz
    assert rms < 0.01 * shear, f"wall load rings at {rms / 1e3:.1f} kN rms"
    assert np.abs(fx).max() > 0.5 * shear, "the pulse did not load the wall"


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"side": "x-"}, "wall[0].side"),
        ({"mesh_file": "meshes/cylinder_tank.py"}, "wall[0].mesh_file"),
        ({"supports": {"left": "free"}}, "wall[0].supports.left"),
    ],
)
def test_what_a_cylinder_wall_does_not_honour_is_refused(change, field):
    import fsi.scene as scenes

    data = cylinder_tank_data()
    data["wall"][0].update(change)
    with pytest.raises(SceneError, match=field.replace("[", r"\[").replace("]", r"\]")):
        scenes.from_dict(data)


def test_a_cylinder_wall_takes_a_hard_simple_support_at_its_base():
    """The base ring of the side wall (a curved boundary edge) takes the hard simple support:
    the scene is read and the wall's model holds it by the twist penalty (fsi.structure.shell,
    tested against references in tests/structure/test_curved_hard_support.py)."""
    import fsi.scene as scenes
    from fsi.structure.parts import wall_part

    data = cylinder_tank_data()
    data["wall"][0].update(supports={"bottom": "simply_supported", "top": "free"})
    scene = scenes.from_dict(data)
    part = wall_part(scene.walls[0], scene, "reduced", fake_fluid=True)
    assert part.model.twist_edges == ("bottom",)


def test_a_box_has_no_curved_wall_and_no_grading():
    import fsi.scene as scenes

    data = cylinder_tank_data()
    data["tank"] = {"length": 4.0, "width": 4.0, "height": 10.0, "fill_depth": 8.0}
    with pytest.raises(SceneError, match=r"wall\[0\]\.side"):
        scenes.from_dict(data)
    data["wall"][0].update(side="x-", grading=5.0)
    with pytest.raises(SceneError, match=r"wall\[0\]\.grading"):
        scenes.from_dict(data)
