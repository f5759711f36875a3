"""The paper's deformable tank (scenes/deformable_tank.toml) coupled with nonlinear walls: where
the response is small it is the linear run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fsi.scene as scenes

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_nonlinear_tank_walls_equal_the_linear_ones_where_the_response_is_small(tmp_path):
    """Reference: the linear run. The total-Lagrangian strains are the linear ones plus terms
    of second order in the displacement gradients (fsi.structure.kinematics), so the two
    models differ by O((w/t)²). With the paper's tank, water, ground motion and wall thickness,
    but steel walls (E = 200 GPa instead of the paper's 5 GPa: the hydrostatic bulge w/t = 0.006
    instead of 0.23, where the membrane stiffening is already a few per cent), the wall-top
    displacement histories of both walls agree within 1 % of their largest value over the first
    0.3 s, at a coarse particle spacing (0.4 m)."""
    from fsi.run import run

    scene = scenes.load(ROOT / "scenes" / "deformable_tank.toml")
    common = {
        "scene.duration": 0.3,
        "fluid.numerics.spacing": 0.4,
        "wall.0.material.E": 2.0e11,
        "wall.1.material.E": 2.0e11,
        "output.interval": 0.3,
    }
    top = {}
    for g in ("linear", "nonlinear"):
        sc = scene.with_overrides({**common, "structure.numerics.geometry": g})
        summary = run(sc, tmp_path / g, pictures=False)
        assert summary["status"] == "complete", summary.get("status")
        csv = tmp_path / g / "probes.csv"
        names = csv.read_text().split("\n", 1)[0].strip().split(",")
        data = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
        top[g] = {n: data[:, names.index(n)] for n in ("wall_top_centre", "wall_top_centre_left")}
    for probe, lin in top["linear"].items():
        nl = top["nonlinear"][probe]
        assert len(nl) == len(lin) > 50
        scale = np.abs(lin).max()
        assert scale > 0
        err = np.abs(nl - lin).max() / scale
        assert err < 0.01, f"{probe}: nonlinear - linear = {err:.2%} of the largest displacement"
