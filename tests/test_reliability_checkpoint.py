"""Trusted checkpoints and a resume that checks what it resumes.

References: the checkpoint's own SHA-256 (any change to the file after it was written must be
found), the zip format (a file cut short or zeroed is not a whole .npz), and the rule that a
refused resume leaves the run folder exactly as it was (every file's bytes and mtime compared).
"""

from __future__ import annotations

import copy
import json
import shutil

import numpy as np
import pytest
from conftest import RIGID_2D

from fsi import cli
from fsi.io import checkpoint, toml_writer


def _scene(tmp_path, **output):
    data = copy.deepcopy(RIGID_2D)
    data["tank"]["length"] = 0.4
    data["scene"]["duration"] = 0.05
    data["fluid"]["numerics"].update(spacing=0.05, threads=1)
    data["probe"][0]["position"] = [0.39, 0.0, 0.0]
    data["probe"][1]["position"] = [0.2, 0.0, 0.03]
    # a checkpoint after every step (the interval is in minutes of wall time)
    data["output"] = {"interval": 0.02, "checkpoint_interval": 1e-9, **output}
    path = tmp_path / "scene.toml"
    path.write_text(toml_writer.dumps(data))
    return path


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A completed run (every step checkpointed) and a second run of the same scene."""
    tmp = tmp_path_factory.mktemp("ckpt")
    scene = _scene(tmp)
    for name in ("a", "b"):
        code = cli.main(["-q", "run", str(scene), "--out", str(tmp / name)])
        assert code == 0
    return tmp


def _stopped(finished, tmp_path, name="a"):
    """A copy of the run as a kill -9 before its end leaves it: no summary.json."""
    out = tmp_path / name
    shutil.copytree(finished / name, out)
    (out / "summary.json").unlink()
    (out / "report.html").unlink(missing_ok=True)
    return out


def _state_of(folder):
    """Every file's bytes and mtime under ``folder``: what a refused resume must not change."""
    return {
        str(p.relative_to(folder)): (p.read_bytes(), p.stat().st_mtime_ns)
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def _resume(out, *extra):
    return cli.main(["-q", "run", "--resume", str(out), *extra])


def test_save_keeps_the_previous_and_records_step_and_time(tmp_path):
    for step in (1, 2, 3):
        checkpoint.save(tmp_path, {"x": np.arange(step)}, step=step, time=0.1 * step)
    state, meta = checkpoint.read_verified(checkpoint.path_of(tmp_path))
    prev_state, prev = checkpoint.read_verified(checkpoint.path_of(tmp_path, "previous"))
    assert (meta["step"], meta["time"]) == (3, 0.30000000000000004)
    assert (prev["step"], prev["time"]) == (2, 0.2)
    np.testing.assert_array_equal(state["x"], [0, 1, 2])
    np.testing.assert_array_equal(prev_state["x"], [0, 1])
    assert meta["fsi_version"] == checkpoint.code_identity()["fsi_version"]
    assert not list((tmp_path / checkpoint.FOLDER).glob(".*"))  # no temporary file left


def test_resume_refuses_a_completed_run(finished, capsys):
    out = finished / "a"
    before = _state_of(out)
    assert _resume(out) == cli.EXIT["refused"]
    err = capsys.readouterr().err
    assert "completed" in err and "nothing left to run" in err and "Traceback" not in err
    assert _state_of(out) == before
    assert _resume(out, "--force") == cli.EXIT["refused"]  # --force does not reopen it
    assert _state_of(out) == before


def test_resume_of_a_stopped_run_completes_it(finished, tmp_path, capsys):
    out = _stopped(finished, tmp_path)
    assert _resume(out) == 0
    assert json.loads((out / "summary.json").read_text())["status"] == "complete"
    assert (out / "probes.csv").read_bytes() == (finished / "a" / "probes.csv").read_bytes()


def _truncate(path):
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _empty(path):
    path.write_bytes(b"")


def _zero_middle(path):
    data = bytearray(path.read_bytes())
    n = len(data)
    data[n // 3 : n // 3 + 4096] = bytes(min(4096, n - n // 3))
    path.write_bytes(bytes(data))


def _flip_byte(path):
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))


def _rewrite_array(path):
    """A whole zip whose content was changed (an array edited, the header kept)."""
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    key = next(k for k in arrays if k.startswith("a") and arrays[k].dtype == np.float64)
    arrays[key] = arrays[key] + 1e-12
    with open(path, "wb") as f:
        np.savez(f, **arrays)


def _no_checksum(path):
    """A checkpoint of the format before checksums: the skeleton and the arrays only."""
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files if k != "__meta__"}
    with open(path, "wb") as f:
        np.savez(f, **arrays)


@pytest.mark.parametrize(
    "damage, words",
    [
        (_truncate, "is damaged"),
        (_empty, "is damaged"),
        (_zero_middle, "is damaged"),
        (_flip_byte, "is damaged"),
        (_rewrite_array, "SHA-256 does not match"),
        (_no_checksum, "has no checksum"),
    ],
    ids=["truncated", "empty", "zeroed", "byte_flipped", "content_changed", "no_checksum"],
)
def test_damaged_checkpoint_is_named_and_the_previous_offered(
    finished, tmp_path, capsys, damage, words
):
    out = _stopped(finished, tmp_path)
    latest = checkpoint.path_of(out)
    damage(latest)
    before = _state_of(out)
    assert _resume(out) == cli.EXIT["refused"]
    err = capsys.readouterr().err
    assert "Traceback" not in err and "BadZipFile" not in err.split(":")[0]
    assert str(latest) in err and words in err, err
    assert f"fsi run --resume {out} --checkpoint previous" in err
    assert _state_of(out) == before  # nothing changed by the refusal
    assert _resume(out, "--checkpoint", "previous") == 0  # the offer works
    got = (out / "probes.csv").read_bytes()
    assert got == (finished / "a" / "probes.csv").read_bytes()


def test_both_checkpoints_damaged(finished, tmp_path, capsys):
    out = _stopped(finished, tmp_path)
    _truncate(checkpoint.path_of(out))
    _zero_middle(checkpoint.path_of(out, "previous"))
    assert _resume(out) == cli.EXIT["refused"]
    err = capsys.readouterr().err
    assert "no whole previous checkpoint either" in err
    assert _resume(out, "--checkpoint", "previous") == cli.EXIT["refused"]
    assert str(checkpoint.path_of(out, "previous")) in capsys.readouterr().err


def test_checkpoint_of_another_run_needs_force(finished, tmp_path, capsys):
    out = _stopped(finished, tmp_path)
    shutil.copy(checkpoint.path_of(finished / "b"), checkpoint.path_of(out))
    before = _state_of(out)
    assert _resume(out) == cli.EXIT["refused"]
    err = capsys.readouterr().err
    assert "written by another run" in err and "--force" in err
    assert _state_of(out) == before
    assert _resume(out, "--force") == 0


def test_checkpoint_of_another_scene_needs_force(finished, tmp_path, capsys, caplog):
    out = _stopped(finished, tmp_path)
    resolved = out / "scene.resolved.toml"
    resolved.write_text(resolved.read_text().replace("duration = 0.05", "duration = 0.06"))
    before = _state_of(out)
    assert _resume(out) == cli.EXIT["refused"]
    assert "not the scene it was written from" in capsys.readouterr().err
    assert _state_of(out) == before
    with caplog.at_level("WARNING", logger="fsi"):
        assert _resume(out, "--force") == 0  # goes on, to the longer duration
    assert "resuming anyway (--force): scene.resolved.toml" in caplog.text
    assert json.loads((out / "summary.json").read_text())["time"] >= 0.06 - 1e-9


@pytest.mark.parametrize(
    "code, words",
    [
        ({"fsi_version": "0.0.1"}, "written by fsi 0.1.0, this is fsi 0.0.1"),
        ({"source_sha256": "0" * 64}, "the SHA-256 of fsi's source differs"),
    ],
    ids=["version", "source"],
)
def test_checkpoint_of_another_fsi_needs_force(
    finished, tmp_path, capsys, monkeypatch, code, words
):
    out = _stopped(finished, tmp_path)
    now = {**checkpoint.code_identity(), **code}
    monkeypatch.setattr(checkpoint, "code_identity", lambda: now)
    before = _state_of(out)
    assert _resume(out) == cli.EXIT["refused"]
    assert words in capsys.readouterr().err
    assert _state_of(out) == before
    assert _resume(out, "--force") == 0


@pytest.mark.parametrize(
    "make, words",
    [
        (lambda p: p, "no such folder"),
        (lambda p: (p.write_text("x"), p)[1], "is not a folder"),
        (lambda p: (p.mkdir(), (p / "f").write_text("x"), p)[2], "not the folder of an fsi run"),
    ],
    ids=["missing", "a_file", "not_a_run"],
)
def test_resume_of_nothing(tmp_path, capsys, make, words):
    out = make(tmp_path / "o")
    assert _resume(out) == cli.EXIT["refused"]
    assert words in capsys.readouterr().err


def test_resume_without_checkpoints(finished, tmp_path, capsys):
    out = _stopped(finished, tmp_path)
    shutil.rmtree(out / checkpoint.FOLDER)
    assert _resume(out) == cli.EXIT["refused"]
    assert "no checkpoint/state.npz to resume from" in capsys.readouterr().err


def test_resume_whose_model_cannot_be_set_up_diverges(finished, tmp_path, monkeypatch):
    """A resumed scene whose initial static state fails (fsi.structure.collapse raises a
    Diverged while the model is built) ends as a divergence, exit 7, not a traceback."""
    from fsi import driver, guard

    def collapse(scene):
        raise guard.Diverged("newton", "structure: the wall cannot carry the liquid", time=0.0)

    out = _stopped(finished, tmp_path)
    monkeypatch.setattr(driver, "model_for", collapse)
    assert _resume(out) == cli.EXIT["newton"]
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "diverged" and s["diverged"]["reason"] == "newton"
