"""Curved shell kinds in scenes: validation when the scene is read, and a static run."""

from __future__ import annotations

import re

import numpy as np
import pytest

import fsi.scene as scenes
from fsi.structure.solver import ShellSolver

MAT = {"E": 2.1e11, "nu": 0.3, "density": 7850.0}


def _scene(**shell):
    base = {
        "name": "c",
        "kind": "cylinder",
        "radius": 1.0,
        "height": 1.0,
        "thickness": 0.01,
        "nx": 8,
        "ny": 8,
        "material": MAT,
        "edges": {"bottom": "clamped"},
    }
    base.update(shell)
    return scenes.from_dict(
        {"scene": {"name": "c", "dimension": 3}, "shell": [base],
         "load": [{"kind": "uniform", "pressure": 1.0e4}]}
    )  # fmt: skip


@pytest.mark.parametrize(
    ("shell", "field"),
    [
        ({"edges": {"x0": "clamped"}}, "shell[0].edges.x0"),
        ({"nx": 6}, "shell[0].nx"),
        ({"kind": "hemisphere", "edges": {"top": "clamped"}}, "shell[0].edges.top"),
    ],
)
def test_bad_curved_shells_are_refused_when_read(shell, field):
    with pytest.raises(scenes.SceneError, match=re.escape(field)):
        _scene(**shell)


@pytest.mark.parametrize(
    "shell",
    [
        {"edges": {"bottom": "simply_supported"}},
        {"kind": "hemisphere", "nx": 4, "edges": {"equator": "simply_supported"}},
        {
            "kind": "cylindrical_panel",
            "angle": 90.0,
            "edges": {e: "simply_supported" for e in ("bottom", "top", "side0", "side1")},
        },
    ],  # fmt: skip
)
def test_a_curved_edge_takes_the_hard_simple_support(shell):
    """Read and built: the hard simple support of a curved edge is the twist penalty of
    fsi.structure.shell (tested against references in test_curved_hard_support)."""
    s = _scene(**shell)
    model = ShellSolver(s).parts[0].model
    assert model.twist_edges == tuple(shell["edges"])


def test_cylinder_scene_static_run_gives_the_membrane_hoop_displacement(tmp_path):
    # internal pressure, clamped base, free top: u_r = p R²/(E t) away from the base
    from fsi.io import RunOutput

    sc = _scene(nx=16, ny=24, grading=4.0)
    solver = ShellSolver(sc)
    out = RunOutput(tmp_path / "run", sc)
    solver.run(out)
    m, w = solver.parts[0].model, solver.parts[0].result["w"]
    u = m.deflection(w, np.array([[1.0, 0.0, 0.8]]))[0]
    assert abs(u[0] / (1.0e4 / (2.1e11 * 0.01)) - 1) < 2e-3, u
    assert (tmp_path / "run" / "shell" / "c.xdmf").exists()


def test_the_cylindrical_tank_scene_file_reads():
    sc = scenes.load("scenes/cylindrical_tank.toml")
    assert sc.shells[0].kind == "cylinder" and sc.shells[0].edges["bottom"] == "clamped"
