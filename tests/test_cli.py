"""The ``fsi`` command: exit codes and messages."""

from __future__ import annotations

import subprocess
import sys

from fsi import cli


def test_check_prints_derived_values(root, capsys):
    assert cli.main(["check", str(root / "scenes/rigid_tank.toml")]) == 0
    text = capsys.readouterr().out
    assert "first sloshing frequency = 0.898 Hz" in text
    assert cli.main(["check", str(root / "scenes/deformable_tank.toml")]) == 0
    text = capsys.readouterr().out
    assert "first sloshing frequency = 0.393 Hz" in text and "coupling" in text


def test_check_bad_scene_exits_2_with_the_field(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text('[scene]\nname = "x"\ndimension = 5\n')
    assert cli.main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and "scene.dimension" in err


def test_set_overrides_and_bad_set(root, capsys):
    scene = str(root / "scenes/rigid_tank.toml")
    assert cli.main(["check", scene, "--set", "fluid.numerics.spacing=0.05"]) == 0
    assert "spacing = 0.05" in capsys.readouterr().out
    assert cli.main(["check", scene, "--set", "fluid.numerics.spacing=-1"]) == 2
    assert "fluid.numerics.spacing" in capsys.readouterr().err
    assert cli.main(["check", scene, "--set", "nonsense"]) == 2


def test_coupled_run_is_refused_clearly(root, tmp_path, capsys):
    code = cli.main(
        ["-q", "run", str(root / "scenes/deformable_tank.toml"), "--out", str(tmp_path / "o")]
    )
    assert code == 3
    assert "coupling" in capsys.readouterr().err
    assert not (tmp_path / "o").exists(), "a refused run must not leave an output directory"


def test_unknown_study_exits_2(capsys):
    assert cli.main(["study", "no_such_study"]) == 2
    assert "no study" in capsys.readouterr().err


def test_console_script_entry_point(root):
    proc = subprocess.run(
        [sys.executable, "-m", "fsi.cli", "--version"], capture_output=True, text=True, cwd=root
    )
    assert proc.returncode == 0 and proc.stdout.startswith("fsi ")
