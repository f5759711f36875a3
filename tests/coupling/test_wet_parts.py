"""Parts wet on both faces ([[wet_part]]): the pressure-jump transfer at rest, the refusals of
`fsi check`, and the elastic gate of Antoci et al. (2007) against the experiment (slow tier).

References, each stated where it is used: hydrostatics ρ0 g (H − z) on one face, a zero jump
with the same liquid on both; the experiment's free-end peak (fsi/studies/elastic_gate.py).
"""

from __future__ import annotations

import copy
import tomllib
from pathlib import Path

import numpy as np
import pytest

import fsi.scene as scenes
from fsi.driver import CoupledModel
from fsi.scene.schema import SceneError
from fsi.studies.common import tip_history

RHO, G = 1000.0, 9.81
ROOT = Path(__file__).resolve().parents[2]
GATE = ROOT / "scenes" / "elastic_gate.toml"


def _gate_data() -> dict:
    return tomllib.loads(GATE.read_text())


def _band_force(H, a, b) -> float:
    """∫_a^b ρ0 g (H − z) dz [N/m]: the hydrostatic load on a face spanning a ≤ z ≤ b ≤ H."""
    return RHO * G * (H * (b - a) - 0.5 * (b * b - a * a))


def test_package_copy_is_the_scene():
    """The study's package copy (fsi/studies/elastic_gate.toml) is scenes/elastic_gate.toml."""
    assert (ROOT / "fsi" / "studies" / "elastic_gate.toml").read_text() == GATE.read_text()


def test_gate_takes_the_hydrostatic_load_of_one_face():
    """The Antoci gate at rest (no time stepping), water upstream only: the jump p⁺ − p⁻ it
    receives is the upstream face's ρ0 g (H − z), the resultant of the nodal forces within 3 % of
    ∫ ρ0 g (H − z) dz over the gate, pushing it downstream (+x); no vertical force (the
    pressure acts along the normal); the nodal sum equals ∫ p ds to round-off (load =
    "pressure"; the shipped scene takes the particle force)."""
    data = _gate_data()
    data["coupling"]["load"] = "pressure"
    data["structure"]["numerics"]["time_step"] = 1.0e-5  # the jump's group 0.073 (fsi check)
    scene = scenes.from_dict(data)
    m = CoupledModel(scene)
    wp = scene.wet_parts[0]
    f = m.structure.structure.interface_force(wp.name)
    exact = _band_force(scene.tank.fill_depth, wp.end[2], wp.start[2])
    err = f["integral"][0] / exact - 1.0
    print(f"gate resultant {f['integral'][0]:.3f} N/m vs {exact:.3f} N/m: {err:+.2%}")
    assert abs(err) < 0.03
    assert abs(f["integral"][2]) < 1e-9 * exact
    assert np.allclose(f["nodal"], f["integral"], rtol=1e-10, atol=1e-9 * exact)


def test_rigid_gate_takes_the_hydrostatic_particle_force():
    """The Antoci gate made rigid (E = 1e11 Pa), load = "particle_force": the fluid's force on
    its boundary particles, averaged over 2–10 ms (after the liquid has pressed the particles,
    which start at ρ0: fsi/coupling/transfer.py), within 10 % of ∫ ρ0 g (H − z) dz, the load of
    the upstream face at rest (a few per cent of it flows out under the foot meanwhile)."""
    from fsi.studies import elastic_gate as study

    scene = study.scene(0.002, 0.01, 1.0e11)
    assert scene.coupling.load == "particle_force"
    m = CoupledModel(scene)
    wp = scene.wet_parts[0]
    exact = _band_force(scene.tank.fill_depth, wp.end[2], wp.start[2])
    fx = []
    while m.time < 0.01 - 1e-9:
        m.step()
        if m.time > 0.002 - 1e-9:
            fx.append(m.structure.structure.interface_force(wp.name)["integral"][0])
    err = np.mean(fx) / exact - 1.0
    print(f"mean {np.mean(fx):.2f} N/m (min {min(fx):.2f}, max {max(fx):.2f}) vs {exact:.2f}")
    assert abs(err) < 0.10, f"{err:+.1%}"


def test_submerged_gate_takes_no_net_load():
    """A gate standing in still water that wets both faces alike: the jump is zero up to the
    sampling error; its resultant within 3 % of the load one face alone carries (load =
    "pressure")."""
    data = _gate_data()
    data["coupling"]["load"] = "pressure"
    data["structure"]["numerics"]["time_step"] = 1.0e-5  # the jump's group 0.073 (fsi check)
    data["tank"].pop("column_length")
    data.pop("obstacle")
    data["wet_part"][0]["start"] = [0.2025, 0.0, 0.1]
    data["wet_part"][0]["end"] = [0.2025, 0.0, 0.0025]
    scene = scenes.from_dict(data)
    m = CoupledModel(scene)
    f = m.structure.structure.interface_force("gate")
    one_face = _band_force(scene.tank.fill_depth, 0.0025, 0.1)
    print(f"submerged gate: net {f['integral'][0]:.4f} N/m, one face {one_face:.3f} N/m")
    assert abs(f["integral"][0]) < 0.03 * one_face


def test_each_face_reads_its_own_side_of_the_turned_mid_surface():
    """`WetSide.planes` for a part wet on both faces whose fibres have turned by θ in the x–z
    plane (samples x± = c ± (t/2) n, n = (cos θ, 0, sin θ)): each "+" sample's plane passes
    through the fibre's mid-surface point c with the normal n towards its face, each "−"
    sample's through c with −n (geometry: x⁺ − x⁻ = t n); a wall (one face) is not cut."""
    from fsi.coupling.transfer import WetSide

    theta = np.array([0.0, 0.3, -1.1])
    n = np.stack([np.cos(theta), 0.0 * theta, np.sin(theta)], axis=1)
    c = np.array([[0.1, 0.0, 0.02], [0.2, 0.0, 0.05], [0.3, 0.0, 0.08]])
    xp = np.concatenate([c + 0.0025 * n, c - 0.0025 * n])
    wet = WetSide("gate", np.arange(3), None, None, faces=2)
    planes = wet.planes(xp)
    np.testing.assert_allclose(planes[:, :3], np.concatenate([c, c]), rtol=0, atol=1e-15)
    # the direction from the difference of positions ~0.3 m over t = 5 mm: their rounding
    # 1e-16 · 0.3 / 0.005 ≈ 1e-14
    np.testing.assert_allclose(planes[:, 3:], np.concatenate([n, -n]), rtol=0, atol=1e-13)
    assert WetSide("x+", np.arange(3), None, None).planes(xp) is None


def _strip_through_the_surface(spacing: float, duration: float) -> dict:
    """The 2D counterpart of the 3D plate wet on both faces (fsi/studies/wet_part_3d.py): a
    strip 0.16 m high, 0.02 m thick, clamped at the floor at x = 0.12 m of a 0.3 m tank, water
    0.12 m deep on both faces (0.11 m of liquid on one side, 0.17 m on the other), loaded by
    the jump at the study's structure step 0.25 ms (ρf c0 Δt_s / (ρs t) = 0.136, which
    `fsi check` accepts) and damping β = 1e-4 s."""
    return {
        "scene": {"name": "strip", "dimension": 2, "duration": duration},
        "tank": {"length": 0.3, "height": 0.2, "fill_depth": 0.12},
        "fluid": {"density": RHO, "numerics": {"spacing": spacing, "alpha": 0.1}},
        "wet_part": [{
            "name": "strip", "start": [0.12, 0.0, 0.0], "end": [0.12, 0.0, 0.16],
            "thickness": 0.02, "elements": 8, "supports": {"start": "clamped"},
            "material": {"E": 8.6e6, "nu": 0.0, "density": 1000.0},
        }],
        "structure": {"numerics": {"time_step": 2.5e-4, "rayleigh_alpha": 20.0,
                                   "rayleigh_beta": 1.0e-4}},
        "coupling": {"load": "pressure"},
    }  # fmt: skip


@pytest.mark.slow
def test_strip_wet_on_both_faces_through_the_surface_stays_at_rest():
    """The strip of `_strip_through_the_surface` at Δ = 5 mm (about 8 s CPU): the same water at
    rest on both faces, so the jump's resultant vanishes (hydrostatics); its rms over 0.4–0.6 s
    within 1.5 % of one face's ρ g d² / 2 = 70.6 N/m (what the start-up slosh leaves: the
    particle force, whose transfer is conservative, reads 0.55 % there).

    Each face's sample lies on the face. Sampled h = 7.5 mm off the faces, the jump read the
    liquid's answer to the strip's 200 Hz vibration a quarter of a period late and fed it
    (fsi/coupling/transfer.py): measured at 0.5 ms 3.5 % rms, peaks 8.9 %, at 200 Hz; on the
    face 0.52 %, and 0.92 % at this 0.25 ms."""
    from fsi.driver import drive
    from fsi.observers import Recorder

    scene = scenes.from_dict(_strip_through_the_surface(0.005, 0.6))
    m = CoupledModel(scene)
    jump = Recorder("jump", lambda model: model.structure.structure.interface_force("strip"))
    drive(m, scene, None, observers=[jump])
    t = np.asarray(jump.t)
    force = np.array([f["integral"][0] for f in jump.values])
    one_face = _band_force(0.12, 0.0, 0.12)
    rms = np.sqrt(np.mean(force[t >= 0.4 - 1e-12] ** 2)) / one_face
    print(f"net jump rms over 0.4-0.6 s: {rms:.2%} of one face's {one_face:.1f} N/m")
    assert rms < 0.015


def _refused(data: dict, field: str) -> str:
    with pytest.raises(SceneError) as err:
        scenes.from_dict(data)
    msg = str(err.value)
    assert f"'{field}'" in msg, msg
    return msg


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (lambda d: d["wet_part"][0].update(supports={}), "wet_part[0].supports"),
        (lambda d: d["wet_part"][0].update(supports={"start": "free"}), "wet_part[0].supports"),
        (lambda d: d["wet_part"][0].update(end=[0.1025, 0.0, -0.01]), "wet_part[0].start"),
        (lambda d: d["wet_part"][0].update(thickness=0.003), "wet_part[0].thickness"),
        (lambda d: d["wet_part"][0].update(name="x+"), "wet_part[0].name"),
        (lambda d: d["fluid"]["numerics"].update(wall="mdbc", boundary_layers=3),
         "fluid.numerics.wall"),
        (lambda d: (d.pop("obstacle"), d["scene"].update(dimension=3),
                    d["tank"].update(width=0.1)), "wet_part[0].supports.start"),
        (lambda d: d["coupling"].update(load="pressure"), "structure.numerics.time_step"),
        (lambda d: d["wet_part"][0].update(normal=[1.0, 0.0, 0.0]), "wet_part[0].normal"),
    ],
)  # fmt: skip
def test_fsi_check_refuses(change, field):
    """A gate with no support, a part cutting the floor, a part too thin for the kernel, a name
    taken by a tank side, what the wet part does not honour, a normal given in 2D (where it
    is e_y × (end − start)), a 2D gate's ends named in a 3D
    scene (whose plate has edges), and the pressure jump at the scene's 0.1 ms, whose group
    ρf c0 Δt_s / (ρs t) is 0.73 (fsi/coupling/transfer.py: the 2D strip sways at 0.27):
    refused with the field named."""
    data = copy.deepcopy(_gate_data())
    change(data)
    _refused(data, field)


def test_part_above_the_liquid_is_refused():
    """A wet part above the tank's top: no liquid can reach it."""
    data = _gate_data()
    data["tank"]["height"] = 0.16
    data["wet_part"][0].update(start=[0.3, 0.0, 0.25], end=[0.3, 0.0, 0.2])
    msg = _refused(data, "wet_part[0].start")
    assert "no liquid reaches it" in msg or "cuts a wall" in msg


@pytest.mark.slow
def test_elastic_gate_against_the_experiment(tmp_path):
    """The Antoci gate at the coarse spacing (dx = 2 mm) to t = 0.2 s (fsi/studies/elastic_gate.py
    states the references and their sources):

    - with the paper's rubber (E = 12 MPa) the free end's horizontal peak and its time within
      the issue's 10 % of the experiment's bands (0.040–0.045 m, t = 0.10–0.15 s; known only as
      bands read from the published comparisons, no digitised curve), and within 10 % of the
      bands' middles too (0.0425 m at 0.125 s); the vertical peak within 10 % of its band
      (0.010–0.015 m); the gate opening downstream, its foot rising;
    - at SPHinXsys' bending stiffness (its plane-strain E/(1 − ν²) = 10.0 MPa) the horizontal
      peak within 10 % of SPHinXsys' own run of the gate (0.0464 m), and further than the
      stiffer paper's gate."""
    from fsi.studies import elastic_gate as study

    assert study.main(["--quick", "--out", str(tmp_path)]) == 0
    t, x, y = tip_history(tmp_path / "dx_2mm")
    p = study.peaks(t, x, y)
    j = study.judge(p)
    print(p, j)
    assert x[-1] > 0 and y.max() > 0, "the gate must open downstream and its foot rise"
    assert j["within"], f"peak {p} against the experiment's bands {study.EXPERIMENT}: {j}"
    assert abs(j["peak_x_vs_middle"]) <= study.TOLERANCE, f"peak {p}: {j}"
    assert abs(j["time_x_vs_middle"]) <= study.TOLERANCE, f"time of the peak {p}: {j}"
    assert abs(j["peak_y"]) <= study.TOLERANCE, f"vertical peak {p['peak_y']}: {j}"
    ts, xs, ys = tip_history(tmp_path / "sphinxsys_stiffness_dx_2mm")
    ps = study.peaks(ts, xs, ys)
    js = study.judge_sphinxsys(ps)
    print(ps, js)
    assert js["within"], f"peak {ps} against SPHinXsys' {study.SPHINXSYS}: {js}"
    assert ps["peak_x"] > p["peak_x"], "the softer gate must open further"


@pytest.mark.slow
def test_dam_break_plate_against_the_published_solutions(tmp_path):
    """scenes/dam_break_plate.toml to t = 0.3 s against the published solutions of the
    benchmark (fsi/studies/dam_break_plate.py: Meduri et al. 2018, Ryzhakov et al. 2010, read
    from solids4foam's digitised curves): the plate stays still (less than a tenth of a
    spacing) before 0.1 s; the surge reaches it, the top 5 mm downstream, within 10 % of the
    solutions' 0.157 s; its first excursion beyond two spacings is downstream; its first peak
    and the time of it within the issue's 10 % of the solutions' mean, 0.0451 m at 0.235 s
    (each solution lies within 9 % of it)."""
    from fsi.studies import dam_break_plate as study

    assert study.main(["--quick", "--out", str(tmp_path)]) == 0
    dx = study.scene(0.3).fluid.numerics.spacing
    t, x, _ = tip_history(tmp_path / f"dx_{dx * 1e3:g}mm")
    p = study.first_peak(t, x)
    j = study.judge(p)
    arrival = study.onset(t, x)
    print(p, j, f"onset {arrival:.3f} s, min {x.min():.4f} m")
    assert np.abs(x[t < 0.1]).max() < 0.1 * dx
    assert abs(arrival / study.ONSET - 1.0) <= 0.10, f"surge arrives at {arrival} s"
    first = np.argmax(np.abs(x) > 2 * dx)
    assert x[first] > 0, "the plate's first excursion must be downstream"
    assert j["within"], f"first peak {p} against {study.REFERENCE}: errors {j}"


def test_package_copy_is_the_plate_scene():
    """The plate study's package copy (fsi/studies/dam_break_plate.toml) is the scene."""
    shipped = ROOT / "fsi" / "studies" / "dam_break_plate.toml"
    assert shipped.read_text() == (ROOT / "scenes" / "dam_break_plate.toml").read_text()
