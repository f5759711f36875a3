"""[excitation] kind = "record" (components) and kind = "spectrum" in a scene: what is read,
how it is processed, and what ``fsi check`` refuses, field by field."""

from __future__ import annotations

import numpy as np
import pytest

from fsi import scene as scenes
from fsi.io.toml_writer import dumps
from fsi.motion import processing, records, spectra
from fsi.motion.ground import GroundMotion

ELC = "fsi:elcentro_1940_ns.csv"


def _record(rigid_2d, **fields):
    exc = {"kind": "record", "components": [{"file": ELC, "direction": "x", "units": "g"}]}
    rigid_2d["excitation"] = {**exc, **fields}
    return rigid_2d


def test_record_components_processed_in_the_stated_order(rigid_2d):
    s = scenes.from_dict(_record(rigid_2d, filter_low=0.1, filter_high=20.0, baseline_order=3,
                                 scale_to="pga", target_pga_g=0.2))  # fmt: skip
    motion = s.excitation.ground_motion()
    raw = records.read(ELC, units="g")
    want = processing.baseline_correct(processing.band_pass(raw.acc, raw.dt, 0.1, 20.0), 0.02, 3)
    factor = 0.2 * 9.81 / np.abs(want).max()  # target_pga_g in the scene's g
    np.testing.assert_allclose(motion.acc["x"], want * factor, rtol=1e-12)
    assert motion.peak("x") == pytest.approx(0.2 * 9.81)
    # the solvers' view: linear between samples, zero after the record
    t = 2.03
    assert s.excitation.acceleration_vector(t)[0] == pytest.approx(
        np.interp(t, raw.times, motion.acc["x"])
    )
    assert s.excitation.acceleration_vector(40.0) == (0.0, 0.0, 0.0)


def test_scaling_to_a_spectral_acceleration(rigid_2d):
    s = scenes.from_dict(_record(rigid_2d, scale_to="sa", target_sa_g=0.5, target_period=1.0))
    m = s.excitation.ground_motion()
    sa = spectra.spectral_acceleration(m.acc["x"], m.dt, 1.0, 0.05)
    assert sa == pytest.approx(0.5 * 9.81, rel=1e-9)


def test_two_horizontal_and_the_vertical_from_csv_columns(tmp_path):
    # one CSV with three columns (cm/s2); a 3D scene takes x, y and z
    t = 0.01 * np.arange(500)
    cols = np.stack([t, 100 * np.sin(t), 50 * np.cos(t), 20 * np.sin(3 * t)], axis=1)
    path = tmp_path / "three.csv"
    np.savetxt(path, cols, delimiter=",", header="t,ns,ew,up", comments="")
    data = {
        "scene": {"dimension": 3, "duration": 1.0},
        "tank": {"length": 0.8, "width": 0.5, "height": 0.6, "fill_depth": 0.3},
        "fluid": {"numerics": {"spacing": 0.05}},
        "excitation": {"kind": "record", "components": [
            {"file": str(path), "direction": d, "units": "cm/s2", "column": c}
            for d, c in (("x", "ns"), ("y", "ew"), ("z", "up"))]},
    }  # fmt: skip
    s = scenes.from_dict(data)
    ax, ay, az = s.excitation.acceleration_vector(1.0)
    assert (ax, ay, az) == pytest.approx((np.sin(1.0), 0.5 * np.cos(1.0), 0.2 * np.sin(3.0)))
    assert s.excitation.axes == ("x", "y", "z")


def test_resolved_scene_reads_back_the_same(rigid_2d, tmp_path):
    s = scenes.from_dict(_record(rigid_2d, baseline_order=2, scale_to="pga", target_pga=1.0))
    text = dumps(scenes.to_dict(s))
    assert "record_scale" in text and "seed" not in text, "only the kind's fields are written"
    path = tmp_path / "scene.resolved.toml"
    path.write_text(text)
    again = scenes.load(path)
    assert again.excitation == s.excitation


def test_spectrum_kind_in_a_scene(rigid_2d):
    rigid_2d["excitation"] = {"kind": "spectrum", "amplitude_g": 0.2, "ground_type": "B",
                              "directions": ["x", "z"], "fundamental_period": 0.5}  # fmt: skip
    s = scenes.from_dict(rigid_2d)
    m: GroundMotion = s.excitation.ground_motion()
    assert set(m.acc) == {"x", "z"} and m.band == (0.1, 1.0)
    assert min(m.min_ratio.values()) >= 0.9
    # the horizontal and vertical components come from different seeds: nearly uncorrelated
    n = min(a.size for a in m.acc.values())
    r = np.corrcoef(m.acc["x"][:n], m.acc["z"][:n])[0, 1]
    assert abs(r) < 0.2, f"components correlated: r = {r:.2f}"


@pytest.mark.parametrize(
    ("fields", "component", "match"),
    [
        ({}, {"file": "missing.csv"}, r"components\[0\].file.*file not found"),
        ({}, {"units": None}, r"components\[0\].units.*needs its units"),
        ({}, {"units": "ft/s2"}, r"components\[0\].units.*must be one of"),
        ({}, {"direction": "y"}, r"components\[0\].direction.*axes are \['x', 'z'\]"),
        ({"filter_high": 30.0}, {}, r"filter_high.*Nyquist frequency .* 25 Hz"),
        ({"filter_low": 5.0, "filter_high": 2.0}, {}, r"filter_low.*below filter_high"),
        ({"scale_to": "pga"}, {}, r"target_pga.*needs target_pga"),
        ({"target_pga": 1.0}, {}, r"target_pga.*needs scale_to = 'pga'"),
        ({"seed": 4}, {}, r"excitation.seed.*not used by kind = 'record'"),
        ({"baseline_order": 1}, {}, r"baseline_order.*0 \(none\) or 2 to 6"),
        ({"direction": "x"}, {}, r"excitation.direction.*in each component"),
    ],
)
def test_check_refuses_with_the_field_named(rigid_2d, tmp_path, fields, component, match):
    data = _record(rigid_2d, **fields)
    comp = {**data["excitation"]["components"][0], **component}
    data["excitation"]["components"] = [{k: v for k, v in comp.items() if v is not None}]
    with pytest.raises(scenes.SceneError, match=match):
        scenes.from_dict(data, source=tmp_path / "scene.toml")


def test_check_refuses_a_non_uniform_step_and_an_unreadable_file(rigid_2d, tmp_path):
    bad = tmp_path / "gappy.csv"
    bad.write_text("0,0\n0.01,0.1\n0.03,0.2\n0.04,0.1\n")
    data = _record(rigid_2d)
    data["excitation"]["components"][0]["file"] = str(bad)
    with pytest.raises(scenes.SceneError, match=r"components\[0\].file.*not uniform"):
        scenes.from_dict(data)
    bad.write_bytes(b"\xff\xfe\x00binary")
    with pytest.raises(scenes.SceneError, match=r"components\[0\].file.*cannot be read"):
        scenes.from_dict(data)


def test_spectrum_refusals(rigid_2d):
    base = {"kind": "spectrum", "amplitude_g": 0.2}
    for extra, match in [
        ({"directions": ["y"]}, r"directions.*axes of this scene, \['x', 'z'\]"),
        ({"strong_duration": 5.0}, r"strong_duration.*>= 10.0 s.*§3.2.3.1.2"),
        ({"fundamental_period": 0.5, "period_max": 2.0}, r"fundamental_period.*not both"),
        ({"ground_type": "F"}, r"ground_type.*must be one of"),
        ({"filter_low": 0.1}, r"filter_low.*not used by kind = 'spectrum'"),
    ]:
        rigid_2d["excitation"] = {**base, **extra}
        with pytest.raises(scenes.SceneError, match=match):
            scenes.from_dict(rigid_2d)
    rigid_2d["excitation"] = {"kind": "spectrum"}
    with pytest.raises(scenes.SceneError, match=r"excitation.amplitude.*a_g"):
        scenes.from_dict(rigid_2d)


def test_seed_scene_runs_and_its_report_shows_the_motion(root, tmp_path):
    from fsi.io import report
    from fsi.run import run

    s = scenes.load(root / "scenes/rigid_tank_elcentro.toml")
    assert s.excitation.ground_motion().peak("x") == pytest.approx(0.1 * 9.81)
    summary = run(s.with_overrides({"scene.duration": 0.05}), tmp_path / "o", pictures=False)
    assert summary["status"] == "complete"
    result = {"errors": []}
    report._ground_motion(tmp_path / "o", result)
    assert result["ground_motion"]["peaks"]["x"]["pga"] == pytest.approx(0.1 * 9.81)
    assert (tmp_path / "o" / "ground_motion.png").is_file()


def test_fsi_check_prints_the_motion_and_names_a_bad_field(root, tmp_path, capsys):
    from fsi import cli

    scene = str(root / "scenes/rigid_tank_elcentro.toml")
    assert cli.main(["check", scene]) == 0
    text = capsys.readouterr().out
    assert "ground motion            = x: dt = 0.02 s, 31.18 s long" in text
    assert "PGA along x" in text and "scale factor" in text
    assert cli.main(["check", scene, "--set", "excitation.filter_high=40.0"]) == 2
    err = capsys.readouterr().err
    assert "excitation.filter_high" in err and "Nyquist" in err
    assert cli.main(["check", scene, "--set", "excitation.components.0.direction=y"]) == 2
    assert "excitation.components[0].direction" in capsys.readouterr().err
