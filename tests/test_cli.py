"""The ``fsi`` command: exit codes and messages."""

from __future__ import annotations

import json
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
    assert "# derived: structure.numerics.newmark_gamma = 0.6 because" in text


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


def test_coupled_run_writes_fluid_and_shell(tmp_path, capsys):
    """A scene with a [[wall]] runs coupled: particles, the wall's shell series, the cost split."""
    scene = tmp_path / "coupled.toml"
    scene.write_text(
        "[scene]\nname = 'coupled'\ndimension = 2\nduration = 0.02\n"
        "[tank]\nlength = 0.8\nheight = 0.6\nfill_depth = 0.3\n"
        "[fluid.numerics]\nspacing = 0.05\nkernel = 'wendland'\n"
        "[[wall]]\nside = 'x+'\nthickness = 0.02\nelements = 8\n"
        "material = { E = 2.1e11, nu = 0.3, density = 7850.0 }\n"
        "supports = { bottom = 'clamped', top = 'free' }\n"
        "[structure.numerics]\nanalysis = 'dynamic'\ntime_step = 0.002\n"
        "[output]\ninterval = 0.01\n"
    )
    out = tmp_path / "o"
    assert cli.main(["-q", "run", str(scene), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["model"] == "coupled" and summary["structure_steps"] == 10
    assert set(summary["cost_s"]) == {"fluid", "structure", "transfer"}
    assert (out / "shell" / "x+.xdmf").exists() and (out / "particles" / "particles.pvd").exists()


def test_unknown_study_exits_2(capsys):
    assert cli.main(["study", "no_such_study"]) == 2
    assert "no study" in capsys.readouterr().err


def test_console_script_entry_point(root):
    proc = subprocess.run(
        [sys.executable, "-m", "fsi.cli", "--version"], capture_output=True, text=True, cwd=root
    )
    assert proc.returncode == 0 and proc.stdout.startswith("fsi ")
