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


def test_vtu_reads_back_with_vtk(tmp_path):
    # VTK's own XML reader (through pyvista) is the reference for the format the writer makes
    # by hand (fsi/io/vtk.py): particles with float and integer point data, and a shell mesh of
    # quads and lines with cell data, every value back to the bit
    pv = pytest.importorskip("pyvista")
    from fsi.io.vtk import write_vtu

    rng = np.random.default_rng(2)
    pts = rng.random((70_000, 3))  # more than one 32 KiB block an array
    fields = {"velocity": rng.random((70_000, 3)), "kind": rng.integers(0, 3, 70_000, np.int32),
              "id": np.arange(70_000, dtype=np.int64)}  # fmt: skip
    write_vtu(tmp_path / "p.vtu", pts, fields)
    grid = pv.read(tmp_path / "p.vtu")
    np.testing.assert_array_equal(grid.points, pts)
    for name, values in fields.items():
        np.testing.assert_array_equal(grid.point_data[name], values, err_msg=name)
    assert (grid.celltypes == pv.CellType.VERTEX).all() and grid.n_cells == 70_000

    quads = np.array([[0, 1, 4, 3], [1, 2, 5, 4]])
    lines = np.array([[0, 1], [1, 2]])
    mesh_pts = np.array([[x, y, 0.0] for y in (0.0, 1.0) for x in (0.0, 1.0, 2.0)])
    strain = np.array([0.5, 0.25, 1.0, 2.0])
    write_vtu(tmp_path / "s.vtu", mesh_pts, {"u": mesh_pts[:, :2].copy()},
              cells=[("quad", quads), ("line", lines)], cell_data={"strain": strain})  # fmt: skip
    grid = pv.read(tmp_path / "s.vtu")
    assert list(grid.celltypes) == [pv.CellType.QUAD] * 2 + [pv.CellType.LINE] * 2
    assert [list(grid.get_cell(i).point_ids) for i in range(4)] == [
        *quads.tolist(),
        *lines.tolist(),
    ]
    np.testing.assert_array_equal(grid.cell_data["strain"], strain)
    np.testing.assert_array_equal(grid.point_data["u"], mesh_pts[:, :2])
    back = meshio.read(tmp_path / "s.vtu")
    assert [(c.type, c.data.tolist()) for c in back.cells] == [
        ("quad", quads.tolist()), ("line", lines.tolist())]  # fmt: skip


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


def _snapshots(k: int, n: int = 40):
    rng = np.random.default_rng(k)
    fields = {"velocity": rng.random((n, 3)), "pressure": rng.random(n), "kind": np.zeros(n, int)}
    return rng.random((n, 3)), fields


def test_background_snapshots_are_the_synchronous_files(tmp_path, rigid_2d):
    """The writer thread writes the files a synchronous `PvdSeries` writes, byte for byte, with
    the values handed over (the arrays are copied: changed after the call, the file keeps the
    old values)."""
    out = RunOutput(tmp_path / "run", scenes.from_dict(rigid_2d))
    ref = PvdSeries(tmp_path / "ref", "particles")
    for k in range(4):
        pts, fields = _snapshots(k)
        ref.add(0.1 * k, pts, fields)
        path = out.particles(0.1 * k, pts, fields)
        pts[:] = -1.0  # the run goes on with its arrays
        fields["pressure"][:] = -1.0
        assert path.name == f"particles_{k:05d}.vtu"
    assert len(out.pvd_entries()) == 4  # a checkpoint's list: every snapshot on disk first
    out.finish({"steps": 4})
    got = sorted((tmp_path / "run" / "particles").iterdir())
    assert [p.name for p in got] == sorted(p.name for p in (tmp_path / "ref").iterdir())
    for p in got:
        assert p.read_bytes() == (tmp_path / "ref" / p.name).read_bytes(), p.name


def test_failed_background_write_is_the_runs_error(tmp_path, rigid_2d, monkeypatch):
    """A snapshot that cannot be written is raised in the run's thread (at the next snapshot
    or when the writer is joined), later snapshots are not written (no gap in the series),
    and no temporary file is left."""
    import fsi.io.vtk as vtk
    from fsi.io.background import WriteError

    real, calls = vtk.write_vtu, []

    def flaky(path, *a, **k):
        calls.append(path.name)
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        real(path, *a, **k)

    monkeypatch.setattr(vtk, "write_vtu", flaky)
    out = RunOutput(tmp_path / "run", scenes.from_dict(rigid_2d))
    out.particles(0.0, *_snapshots(0))
    out.particles(0.1, *_snapshots(1))
    with pytest.raises(WriteError, match="particles_00001.vtu.*No space left"):
        out.wait()
    out.wait()  # reported once
    out.particles(0.2, *_snapshots(2))  # handed over, never written after the failure
    out.wait()
    folder = tmp_path / "run" / "particles"
    assert sorted(p.name for p in folder.iterdir()) == ["particles.pvd", "particles_00000.vtu"]
    assert [f.name for _, f in read_pvd(folder / "particles.pvd")] == ["particles_00000.vtu"]


def test_drive_raises_a_failed_snapshot_write(tmp_path, rigid_2d, monkeypatch):
    """The time loop joins the writer before it returns: a snapshot that failed is the run's
    error even when it was the last one."""
    import fsi.io.vtk as vtk
    from fsi.driver import drive
    from fsi.io.background import WriteError

    def full(path, *a, **k):
        raise OSError(28, "No space left on device")

    class Model:  # the loop's interface, one snapshot per step
        stopped_by, time, steps = None, 0.0, 0

        def step(self):
            self.time += 0.1
            self.steps += 1

        def probe_values(self):
            return {}

        def snapshot(self, out, t):
            out.particles(t, *_snapshots(self.steps))

        def close(self):
            pass

    rigid_2d["scene"]["duration"] = 0.1
    rigid_2d.setdefault("output", {})["interval"] = 0.1
    scene = scenes.from_dict(rigid_2d)
    monkeypatch.setattr(vtk, "write_vtu", full)
    out = RunOutput(tmp_path / "run", scene)
    with pytest.raises(WriteError, match="particles_00000.vtu"):
        drive(Model(), scene, out)
