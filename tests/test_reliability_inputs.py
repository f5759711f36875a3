"""Every bad input a hostile new user tried is refused by `fsi check` / `fsi run`
with exit 2, a message naming the field or the folder, no traceback, and no file lost.

Each case runs the CLI in-process (cli.main) on a scene or folder it builds; the reference is
the issue's list of reproduced failures (each of which failed on the code before this branch).
"""

from __future__ import annotations

import copy
import errno
import json
import os
import stat
import subprocess
import sys
import time

import pytest
from conftest import PLATE, RIGID_2D, write_quad_msh

from fsi import cli
from fsi import scene as scenes
from fsi.io import toml_writer
from fsi.io.output import MANIFEST, RunOutput


def _write(path, data):
    path.write_text(toml_writer.dumps(data))
    return path


def _tank(**changes):
    data = copy.deepcopy(RIGID_2D)
    data["scene"]["duration"] = 0.01
    for key, value in changes.items():
        node = data
        *head, last = key.split(".")
        for part in head:
            node = node.setdefault(part, {})
        if value is None:
            node.pop(last, None)
        else:
            node[last] = value
    return data


def _plate(**edges):
    data = copy.deepcopy(PLATE)
    data["shell"][0]["nx"] = data["shell"][0]["ny"] = 4
    data["shell"][0]["edges"] = {"x0": "free", "x1": "free", "y0": "free", "y1": "free", **edges}
    return data


def _skewed_msh(path, n=2):
    """A parallelogram plate (edges x0 and x1 slanted at 27°) meshed with quads by gmsh."""
    return write_quad_msh(path, ((0, 0, 0), (1, 0, 0), (1.5, 1, 0), (0.5, 1, 0)), n)


def _mesh_plate(tmp_path, edges, shear="reduced"):
    data = copy.deepcopy(PLATE)
    sh = data["shell"][0]
    sh.update(kind="mesh", mesh_file=str(_skewed_msh(tmp_path / "skew.msh")), edges=edges)
    data["structure"] = {"numerics": {"shear_integration": shear}}
    data["probe"][0]["position"] = [0.75, 0.5, 0.0]
    return data


# (id, scene data, extra CLI args, the text the message must contain)
SCENES = [
    ("name_dot", _tank(**{"scene.name": "."}), [], "scene.name"),
    ("name_abs", _tank(**{"scene.name": "/tmp/abs"}), [], "scene.name"),
    ("name_up", _tank(**{"scene.name": "../x"}), [], "scene.name"),
    ("gravity_0", _tank(**{"fluid.gravity": 0.0}), [], "fluid.gravity"),
    ("length_1e300", _tank(**{"tank.length": 1e300}), [], "tank.length = 1e+300"),
    (
        "amplitude_g_negative",
        _tank(**{"excitation.amplitude": None, "excitation.amplitude_g": -0.1}),
        [],
        "excitation.amplitude_g' = -0.1",
    ),
    ("set_index_out_of_range", _tank(), ["--set", "probe.5.name=x"], "index '5'"),
    ("set_index_not_a_number", _tank(), ["--set", "probe.first.name=x"], "index 'first'"),
    ("set_into_a_number", _tank(), ["--set", "scene.duration.x=1"], "is a value"),
    ("plate_no_supports", _plate(), [], "singular"),
    ("plate_one_soft_edge", _plate(x0="soft_simply_supported"), [], "ry"),
]


@pytest.mark.parametrize("case", SCENES, ids=[c[0] for c in SCENES])
@pytest.mark.parametrize("command", ["check", "run"])
def test_bad_scene_is_refused_with_the_field(case, command, tmp_path, capsys):
    _, data, extra, text = case
    path = _write(tmp_path / "scene.toml", data)
    argv = [command, str(path), *extra] + (
        ["--out", str(tmp_path / "o")] if command == "run" else []
    )
    assert cli.main(["-q", *argv]) == 2
    err = capsys.readouterr().err
    assert text in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_structure_refusals_are_found_by_check(tmp_path, capsys):
    """'mitc' on skewed cells (deep in the structure code, found only mid-run before) is
    refused by `fsi check`, naming the shell; the hard simple support of the slanted edge
    (the twist penalty, fsi.structure.shell) and the clamped plate are fine."""
    clamped = {"y0": "clamped", "x0": "free", "x1": "free", "y1": "free"}
    path = _write(tmp_path / "skew.toml", _mesh_plate(tmp_path, clamped, "mitc"))
    assert cli.main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "shell[0]" in err and "rectangular" in err, err
    for name, edges in (("ok", clamped), ("hard", {**clamped, "x0": "simply_supported"})):
        path = _write(tmp_path / f"{name}.toml", _mesh_plate(tmp_path, edges))
        assert cli.main(["check", str(path)]) == 0, capsys.readouterr().err


def test_bad_scene_files(tmp_path, capsys):
    cases = {
        "binary.toml": (bytes(range(256)), "UTF-8"),
        "utf16.toml": ('[scene]\nname = "x"\n'.encode("utf-16"), "UTF-8"),
    }
    for name, (content, text) in cases.items():
        (tmp_path / name).write_bytes(content)
        assert cli.main(["check", str(tmp_path / name)]) == 2
        err = capsys.readouterr().err
        assert text in err and name in err
    (tmp_path / "folder").mkdir()
    assert cli.main(["check", str(tmp_path / "folder")]) == 2
    assert "is a folder" in capsys.readouterr().err


def test_accelerogram_with_nan_fails_check(tmp_path, capsys):
    (tmp_path / "quake.csv").write_text("0.0, 0.0\n0.1, nan\n0.2, 0.5\n")
    data = _tank(excitation={"kind": "record", "record": "quake.csv"})
    path = _write(tmp_path / "scene.toml", data)
    assert cli.main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "excitation.record" in err and "row 2" in err


def test_set_keys_the_scene_was_written_with(tmp_path, capsys):
    """amplitude_g and frequency_ratio can be overridden; the ratio follows a new tank."""
    data = _tank(**{"excitation.amplitude": None, "excitation.amplitude_g": 0.05})
    path = _write(tmp_path / "scene.toml", data)
    s = scenes.load(path)
    s2 = s.with_overrides({"excitation.amplitude_g": 0.1, "excitation.frequency_ratio": 0.5})
    assert s2.excitation.amplitude == pytest.approx(0.1 * 9.81, rel=1e-12)
    assert s2.excitation.frequency == pytest.approx(0.5 * s.derived.f1, rel=1e-12)
    s3 = s.with_overrides({"tank.length": 0.9})  # f1 of the new tank (linear theory)
    assert s3.excitation.frequency == pytest.approx(scenes.sloshing_frequency(0.9, 0.3), 1e-12)
    s4 = s.with_overrides({"excitation.amplitude": 2.0})  # one form replaces the other
    assert s4.excitation.amplitude == 2.0
    assert cli.main(["check", str(path), "--set", "excitation.amplitude_g=0.2"]) == 0
    assert "1.962 m/s²" in capsys.readouterr().out


# ---- output folders -----------------------------------------------------------------------


def _scene_file(tmp_path, **changes):
    return _write(tmp_path / "scene.toml", _tank(**changes))


def _old_run(path, scene_path):
    RunOutput(path, scenes.load(scene_path)).finish({"status": "complete"})
    return sorted(p.name for p in path.iterdir())


def test_out_dot_force_keeps_the_folder(tmp_path, monkeypatch, capsys):
    """`cd DIR && fsi run scene.toml --out . --force` once emptied DIR: it must keep it."""
    path = _scene_file(tmp_path)
    (tmp_path / "notes.txt").write_text("mine")
    monkeypatch.chdir(tmp_path)
    before = sorted(p.name for p in tmp_path.iterdir())
    for out in (".", str(tmp_path), "sub/..", "/"):
        assert cli.main(["-q", "run", "scene.toml", "--out", out, "--force"]) == 2
        assert "Traceback" not in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    assert path.read_text() and (tmp_path / "notes.txt").read_text() == "mine"


def test_force_removes_only_fsi_runs(tmp_path, capsys):
    path = _scene_file(tmp_path)
    foreign = tmp_path / "data"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("years of work")
    assert cli.main(["-q", "run", str(path), "--out", str(foreign), "--force"]) == 2
    assert "not written by fsi" in capsys.readouterr().err
    assert (foreign / "thesis.tex").read_text() == "years of work"
    run = tmp_path / "run"
    _old_run(run, path)
    (run / "thesis.tex").write_text("added later")  # an fsi run with a foreign file in it
    assert cli.main(["-q", "run", str(path), "--out", str(run), "--force"]) == 2
    assert "thesis.tex" in capsys.readouterr().err
    assert (run / "thesis.tex").exists() and (run / "summary.json").exists()


def test_dotdot_path_to_an_existing_run_needs_force(tmp_path, capsys):
    path = _scene_file(tmp_path)
    old = tmp_path / "a" / "old"
    names = _old_run(old, path)
    out = tmp_path / "a" / "nothere" / ".." / "old"
    assert cli.main(["-q", "run", str(path), "--out", str(out)]) == 2
    assert "--force" in capsys.readouterr().err
    assert sorted(p.name for p in old.iterdir()) == names
    assert not (tmp_path / "a" / "nothere").exists()


def test_out_is_a_file_a_symlink_or_not_creatable(tmp_path, capsys):
    path = _scene_file(tmp_path)
    (tmp_path / "file").write_text("x")
    run = tmp_path / "run"
    _old_run(run, path)
    (tmp_path / "link").symlink_to(run)
    for out, text in (
        ("file", "not a folder"),
        ("link", "symbolic link"),
        ("file/sub", "cannot create"),
    ):
        code = cli.main(["-q", "run", str(path), "--out", str(tmp_path / out), "--force"])
        err = capsys.readouterr().err
        assert code == 2 and text in err and "Traceback" not in err, (out, err)
    assert (run / MANIFEST).exists() and (tmp_path / "file").read_text() == "x"


def test_failed_setup_keeps_the_old_run(tmp_path, monkeypatch):
    """--force used to delete the old run before the new one had started."""
    from fsi import run as runner
    from fsi.fluid import solver

    path = _scene_file(tmp_path)
    run = tmp_path / "run"
    names = _old_run(run, path)
    summary = (run / "summary.json").read_text()

    def broken(*args, **kwargs):
        raise RuntimeError("set-up failed")

    monkeypatch.setattr(solver, "FluidSolver", broken)
    with pytest.raises(RuntimeError, match="set-up failed"):
        runner.run(scenes.load(path), run, force=True)
    assert sorted(p.name for p in run.iterdir()) == names
    assert (run / "summary.json").read_text() == summary
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run", "scene.toml"], "staging left"


@pytest.mark.parametrize("umask", [0o022, 0o027])
def test_files_follow_the_umask(tmp_path, umask):
    path = _scene_file(tmp_path)
    old = os.umask(umask)
    try:
        _old_run(tmp_path / "run", path)
    finally:
        os.umask(old)
    for p in [tmp_path / "run", *(tmp_path / "run").rglob("*")]:
        want = (0o777 if p.is_dir() else 0o666) & ~umask
        assert stat.S_IMODE(p.stat().st_mode) == want, p


def test_full_disk_is_a_message(tmp_path, monkeypatch, capsys):
    """ENOSPC while writing (simulated: os.replace raises it, as a full disk would)."""
    from fsi.io import atomic

    path = _scene_file(tmp_path)

    def full(src, dst):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(dst))

    monkeypatch.setattr(atomic.os, "replace", full)
    assert cli.main(["-q", "run", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "no space left" in err and "Traceback" not in err
    assert not list(tmp_path.rglob("*.part"))


def test_too_many_particles_refused_by_run(tmp_path, capsys):
    """A spacing that needs ~1e9 particles: `fsi run` refuses it at once, with the figure."""
    path = _scene_file(tmp_path, **{"fluid.numerics.spacing": 2.5e-5})
    t0 = time.perf_counter()
    assert cli.main(["-q", "run", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "memory" in err and "--ignore-memory" in err and "particles" in err
    assert time.perf_counter() - t0 < 10 and not (tmp_path / "o").exists()
    assert cli.main(["check", str(path)]) == 0
    assert "EXCEEDS the memory available" in capsys.readouterr().out


@pytest.mark.parametrize("sig, code", [("SIGINT", 130), ("SIGTERM", 143)])
def test_signal_during_start_up(tmp_path, sig, code, root):
    """Ctrl-C (or SIGTERM) while fsi is still importing NumPy/Numba: a message, no traceback."""
    import signal

    path = _scene_file(tmp_path, **{"scene.duration": 5.0})  # cannot finish before the signal
    env = {**os.environ, "PYTHONPATH": str(root)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "fsi.cli", "run", str(path), "--out", str(tmp_path / "o")],
        stderr=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        env=env,
        cwd=tmp_path,
    )
    time.sleep(0.6)  # inside the imports (cold start-up takes seconds)
    proc.send_signal(getattr(signal, sig))
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err
    assert "Traceback" not in err
    out = tmp_path / "o"  # a fast machine may be in the loop already: then a clean stop
    assert not out.exists() or (out / "summary.json").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".o.")], "staging left"


def test_help_texts():
    def help_of(*argv):
        proc = subprocess.run(
            [sys.executable, "-m", "fsi.cli", *argv, "--help"], capture_output=True, text=True
        )
        assert proc.returncode == 0, proc.stderr
        return proc.stdout

    top = help_of()
    assert "exit codes" in top and "143" in top and "130" in top and "diverged" in top
    run = help_of("run")
    assert "manifest.json" in run and "TOML" in run and "probe.0" in run
    study = help_of("study")
    assert "sloshing_refinement" in study


def test_manifest_is_plain_json(tmp_path):
    path = _scene_file(tmp_path)
    _old_run(tmp_path / "run", path)
    m = json.loads((tmp_path / "run" / MANIFEST).read_text())
    assert m["written_by"] == "fsi" and "summary.json" in m["entries"]


def test_mesh_file_refusals(tmp_path, capsys):
    """A mesh file that is missing or not a gmsh mesh: refused by check, naming the field."""
    (tmp_path / "bad.msh").write_text("garbage\n")
    for name, text in (("bad.msh", "cannot be read"), ("missing.msh", "file not found")):
        data = copy.deepcopy(PLATE)
        data["shell"][0].update(kind="mesh", mesh_file=name, edges={"x0": "clamped"})
        del data["probe"]
        path = _write(tmp_path / "scene.toml", data)
        assert cli.main(["check", str(path)]) == 2
        err = capsys.readouterr().err
        assert "shell[0]" in err and text in err and "Traceback" not in err, err
