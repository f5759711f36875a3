"""Output writers: VTK series read back by meshio, atomic writes, the run directory contract."""

from __future__ import annotations

import json

import meshio
import numpy as np
import pytest

from fsi import scene as scenes
from fsi.io import OutputExistsError, PvdSeries, RunOutput, atomic_path, read_pvd
from fsi.io.output import OutputError


def test_vtu_series_reads_back_with_meshio(tmp_path):
    rng = np.random.default_rng(1)
    series = PvdSeries(tmp_path / "particles", "particles")
    written = []
    for k in range(3):
        pts = rng.random((50, 3))
        fields = {
            "pressure": rng.random(50),
            "velocity": rng.random((50, 3)),
            "kind": np.zeros(50, np.int32),
        }
        series.add(0.1 * k, pts, fields)
        written.append((pts, fields))
    entries = read_pvd(tmp_path / "particles" / "particles.pvd")
    assert [t for t, _ in entries] == pytest.approx([0.0, 0.1, 0.2])
    for (_, path), (pts, fields) in zip(entries, written, strict=True):
        mesh = meshio.read(path)
        np.testing.assert_allclose(mesh.points, pts, rtol=0, atol=0)
        for name, values in fields.items():
            np.testing.assert_array_equal(mesh.point_data[name], values, err_msg=name)
    assert not list((tmp_path / "particles").glob("*.part")), "temporary files left behind"


def test_interrupted_write_leaves_no_partial_file(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old, whole")
    with pytest.raises(KeyboardInterrupt):
        with atomic_path(target) as tmp:
            tmp.write_text("new but half")
            raise KeyboardInterrupt
    assert target.read_text() == "old, whole"
    assert list(tmp_path.iterdir()) == [target]


def test_run_output_contract(tmp_path, rigid_2d):
    scene = scenes.from_dict(rigid_2d)
    out = RunOutput(tmp_path / "run", scene)
    for k in range(5):
        out.probe_row(0.1 * k, {"gauge_right": 0.3 + 0.01 * np.sin(k), "p_bottom": 2700.0 + k})
    out.particles(0.0, np.zeros((4, 3)), {"pressure": np.ones(4)})
    summary = out.finish({"steps": 5})
    on_disk = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert on_disk == summary
    assert {"scene", "version", "wall_time_s", "steps", "probes"} <= set(summary)
    assert summary["probes"]["p_bottom"] == {
        "min": 2700.0,
        "max": 2704.0,
        "final": 2704.0,
        "t_at_max": pytest.approx(0.4),
    }
    csv = np.loadtxt(tmp_path / "run" / "probes.csv", delimiter=",", skiprows=1)
    assert csv.shape == (5, 3)
    header = (tmp_path / "run" / "probes.csv").read_text().splitlines()[0]
    assert header == "t,gauge_right,p_bottom"
    again = scenes.load(tmp_path / "run" / "scene.resolved.toml")
    assert again == scene


def test_existing_output_needs_force(tmp_path, rigid_2d):
    scene = scenes.from_dict(rigid_2d)
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "keep.txt").write_text("results")
    for force in (False, True):  # not written by fsi: refused, --force or not
        with pytest.raises(OutputError, match="not written by fsi"):
            RunOutput(tmp_path / "run", scene, force=force)
    assert (tmp_path / "run" / "keep.txt").exists()
    (tmp_path / "run" / "keep.txt").unlink()
    RunOutput(tmp_path / "run", scene).finish({})
    with pytest.raises(OutputExistsError, match="--force"):
        RunOutput(tmp_path / "run", scene)
    RunOutput(tmp_path / "run", scene, force=True).finish({})
    assert not (tmp_path / "run" / "keep.txt").exists()
