"""Every failure a user can cause ends with a message and a documented exit code.

The whole CLI (``fsi.cli.main`` in-process: an internal error escapes it as an exception, so
any traceback fails the test) over a list of failing scenes, files, folders and options. The
reference is the EXIT table of fsi/cli.py, which ``fsi --help`` prints: 2 for anything the
user can change (a scene, a file, a folder, an option), 4-7 for a run that diverged, and 1
only for a bug.
"""

from __future__ import annotations

import copy
import errno
import json
import os

import pytest
from conftest import PLATE, RIGID_2D

from fsi import cli
from fsi.io import toml_writer
from fsi.io.output import MANIFEST

DOCUMENTED = {v for k, v in cli.EXIT.items() if k != "error"}


def _tank(tmp_path, name="scene.toml", **changes):
    data = copy.deepcopy(RIGID_2D)
    data["scene"]["duration"] = 0.01
    data["fluid"]["numerics"]["threads"] = 1
    for key, value in changes.items():
        node = data
        *head, last = key.split(".")
        for part in head:
            node = node.setdefault(part, {})
        node[last] = value
    path = tmp_path / name
    path.write_text(toml_writer.dumps(data))
    return path


def _record(tmp_path, text):
    (tmp_path / "quake.csv").write_text(text)
    return _tank(tmp_path, excitation={"kind": "record", "record": str(tmp_path / "quake.csv")})


def _fake_run(tmp_path, checkpoint_bytes=None, summary=None):
    """A folder that looks like a stopped run: manifest, scene, and a checkpoint file."""
    out = tmp_path / "run"
    (out / "checkpoint").mkdir(parents=True)
    entries = ["scene.resolved.toml", "checkpoint"]
    (out / "scene.resolved.toml").write_text(_tank(tmp_path).read_text())
    if checkpoint_bytes is not None:
        (out / "checkpoint" / "state.npz").write_bytes(checkpoint_bytes)
    if summary is not None:
        (out / "summary.json").write_text(json.dumps(summary))
        entries.append("summary.json")
    manifest = {"written_by": "fsi", "version": "0.1.0", "entries": entries, "run_id": "x"}
    (out / MANIFEST).write_text(json.dumps(manifest))
    return out


def _mesh_shell(tmp_path):
    data = copy.deepcopy(PLATE)
    data["shell"][0].update(kind="mesh", mesh_file=str(tmp_path / "missing.msh"))
    path = tmp_path / "plate.toml"
    path.write_text(toml_writer.dumps(data))
    return path


# (id, argv builder (tmp_path -> argv), the exit code, words the message must hold)
CASES = [
    ("check_missing_scene", lambda p: ["check", str(p / "none.toml")], 2, "none.toml"),
    ("run_missing_scene", lambda p: ["run", str(p / "none.toml")], 2, "none.toml"),
    ("not_toml", lambda p: ["check", str((p / "x.toml", (p / "x.toml").write_text("[[a"))[0])],
     2, "x.toml"),
    ("bad_field", lambda p: ["check", str(_tank(p, **{"fluid.numerics.spacing": -1.0}))], 2,
     "fluid.numerics.spacing"),
    ("unknown_key", lambda p: ["check", str(_tank(p, **{"tank.lenght": 1.0}))], 2, "lenght"),
    ("bad_set", lambda p: ["check", str(_tank(p)), "--set", "novalue"], 2, "KEY=VALUE"),
    ("set_unknown_field", lambda p: ["check", str(_tank(p)), "--set", "tank.depth=2"], 2,
     "depth"),
    ("record_missing", lambda p: ["check", str(_tank(p, excitation={
        "kind": "record", "record": str(p / "gone.csv")}))], 2, "gone.csv"),
    ("record_garbage", lambda p: ["check", str(_record(p, "t,a\n0,x\n1,y\n"))], 2,
     "excitation.record"),
    ("record_time_backwards", lambda p: ["check", str(_record(p, "0,0\n1,1\n0.5,0\n"))], 2,
     "increase"),
    ("mesh_missing", lambda p: ["check", str(_mesh_shell(p))], 2, "missing.msh"),
    ("unknown_study", lambda p: ["study", "nope"], 2, "no study 'nope'"),
    ("unknown_bench", lambda p: ["bench", "nope"], 2, "invalid choice"),
    ("unknown_command", lambda p: ["frobnicate"], 2, "invalid choice"),
    ("run_without_scene", lambda p: ["run"], 2, "give a SCENE"),
    ("checkpoint_without_resume", lambda p: ["run", str(_tank(p)), "--checkpoint", "previous"],
     2, "--checkpoint goes with --resume"),
    ("resume_with_scene", lambda p: ["run", str(_tank(p)), "--resume", str(p)], 2,
     "--resume OUT takes no SCENE"),
    ("resume_nothing", lambda p: ["run", "--resume", str(p / "none")], 2, "nothing to resume"),
    ("resume_a_file", lambda p: ["run", "--resume", str(_tank(p))], 2, "not a folder"),
    ("resume_not_a_run", lambda p: ["run", "--resume", str(p)], 2, "not the folder of an fsi"),
    ("resume_no_checkpoint", lambda p: ["run", "--resume", str(_fake_run(p))], 2,
     "no checkpoint/state.npz"),
    ("resume_garbage_checkpoint", lambda p: ["run", "--resume", str(_fake_run(p, b"PK\x03\x04"
     + bytes(100)))], 2, "is damaged"),
    ("resume_empty_checkpoint", lambda p: ["run", "--resume", str(_fake_run(p, b""))], 2,
     "is damaged"),
    ("resume_completed", lambda p: ["run", "--resume", str(_fake_run(p, b"", {
        "status": "complete"}))], 2, "completed"),
    ("out_is_a_file", lambda p: ["run", str(_tank(p)), "--out", str(
        (p / "f", (p / "f").write_text("x"))[0])], 2, "not a folder"),
    ("out_not_ours", lambda p: ["run", str(_tank(p)), "--out", str(
        (p / "d", (p / "d").mkdir(), (p / "d" / "mine.txt").write_text("x"))[0])], 2,
     "not written by fsi"),
    ("view_not_a_run", lambda p: ["view", str(p)], 2, ""),
    ("render_not_a_run", lambda p: ["render", str(p)], 2, ""),
    ("bad_size", lambda p: ["view", str(p), "--size", "0x0"], 2, "WIDTHxHEIGHT"),
]  # fmt: skip


def _call(argv, capsys):
    try:
        code = cli.main(["-q", *argv])
    except SystemExit as exit_:  # argparse's usage errors
        code = exit_.code
    captured = capsys.readouterr()
    return code, captured.out + captured.err


@pytest.mark.parametrize("build, code, words", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_failure_is_a_message_and_a_documented_code(tmp_path, capsys, build, code, words):
    argv = build(tmp_path)
    got, text = _call(argv, capsys)
    assert "Traceback" not in text
    assert got in DOCUMENTED and got == code, (got, text)
    assert words in text, text
    assert "error" in text.lower() or "fsi:" in text


def _deny(errno_code):
    def fail(*args, **kwargs):
        raise OSError(errno_code, os.strerror(errno_code), str(args[0]) if args else None)

    return fail


@pytest.mark.parametrize(
    "target, code, words",
    [
        ("tempfile.mkdtemp", errno.EROFS, "cannot create it"),  # the output's folder
        ("os.replace", errno.EACCES, "permission denied"),  # a file being written
        ("os.replace", errno.EROFS, "read-only file system"),
        ("os.replace", errno.EDQUOT, "disk quota exceeded"),
    ],
    ids=["folder_read_only", "file_permission", "file_read_only", "quota"],
)
def test_unwritable_output_is_a_message(tmp_path, capsys, monkeypatch, target, code, words):
    """A folder the user cannot write (simulated: the process runs as root here, which
    permission bits do not stop; the errors are those of a read-only mount, a folder of
    another user, a quota)."""
    import importlib

    module, name = target.split(".")
    monkeypatch.setattr(importlib.import_module(module), name, _deny(code))
    got, text = _call(["run", str(_tank(tmp_path)), "--out", str(tmp_path / "o")], capsys)
    assert "Traceback" not in text and got == 2, text
    assert words in text


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes through permission bits")
def test_read_only_folder_for_real(tmp_path, capsys):
    parent = tmp_path / "ro"
    parent.mkdir()
    parent.chmod(0o500)
    try:
        got, text = _call(["run", str(_tank(tmp_path)), "--out", str(parent / "o")], capsys)
    finally:
        parent.chmod(0o700)
    assert "Traceback" not in text and got == 2, text
