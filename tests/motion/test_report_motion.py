"""The report's ground motion (fsi.io.ground_motion, fsi.io.report): made from the resolved
scene, it holds the samples the solvers used and the spectrum beside the target."""

from __future__ import annotations

import numpy as np
import pytest

from fsi import scene as scenes
from fsi.io import report
from fsi.io.toml_writer import dumps


def test_ground_motion_files_and_section(rigid_2d, tmp_path):
    rigid_2d["excitation"] = {"kind": "spectrum", "amplitude_g": 0.15, "ground_type": "B",
                              "directions": ["x", "z"], "seed": 2}  # fmt: skip
    s = scenes.from_dict(rigid_2d)
    (tmp_path / "scene.resolved.toml").write_text(dumps(scenes.to_dict(s)))
    result = {"errors": []}
    report._ground_motion(tmp_path, result)
    assert not result["errors"], result["errors"]
    m = result["ground_motion"]
    assert (tmp_path / "ground_motion.png").stat().st_size > 10_000
    data = np.loadtxt(tmp_path / "ground_motion.csv", delimiter=",", skiprows=1)
    motion = s.excitation.ground_motion()
    np.testing.assert_allclose(data[:, 1], motion.acc["x"], rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(data[:, 3], motion.acc["z"], rtol=1e-8, atol=1e-9)
    assert np.all(data[:, 2] == 0.0), "no y component"
    # the solver's view of the motion at a sample time equals the file's row
    i = 123
    ax = s.excitation.acceleration_vector(data[i, 0])[0]
    assert abs(ax - data[i, 1]) <= 1e-8 * abs(data[i, 1]) + 1e-9
    assert m["peaks"]["x"]["pga"] == np.abs(motion.acc["x"]).max()
    assert min(m["min_ratio"].values()) >= 0.9
    html = "".join(report._ground_motion_section(m, tmp_path))
    assert "Ground motion" in html and "§3.2.3.1.2" in html and "data:image/png;base64" in html


def test_no_ground_motion_for_a_harmonic_run(rigid_2d, tmp_path):
    s = scenes.from_dict(rigid_2d)
    (tmp_path / "scene.resolved.toml").write_text(dumps(scenes.to_dict(s)))
    result = {"errors": []}
    report._ground_motion(tmp_path, result)
    assert "ground_motion" not in result and not (tmp_path / "ground_motion.png").exists()


def test_one_column_record_is_shown_too(rigid_2d, tmp_path):
    # the older form record = "t, a" (m/s2) along direction: its motion is in the report too
    csv = tmp_path / "q.csv"
    t = 0.01 * np.arange(200)
    np.savetxt(csv, np.stack([t, np.sin(4 * t)], axis=1), delimiter=",")
    rigid_2d["excitation"] = {"kind": "record", "record": str(csv)}
    s = scenes.from_dict(rigid_2d)
    (tmp_path / "scene.resolved.toml").write_text(dumps(scenes.to_dict(s)))
    result = {"errors": []}
    report._ground_motion(tmp_path, result)
    assert not result["errors"], result["errors"]
    pga = result["ground_motion"]["peaks"]["x"]["pga"]
    assert pga == pytest.approx(np.abs(np.sin(4 * t)).max())
