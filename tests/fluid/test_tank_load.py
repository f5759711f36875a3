"""The liquid's load on a rigid tank (force and moment probes): base shear, overturning moment.

References: at rest the boundary particles carry the liquid's weight (momentum balance of the
liquid, whose pair forces with the walls are equal and opposite), a symmetric tank carries no
net horizontal force and no moment about its base centre, and a side wall carries the
hydrostatic resultant ρ0 g H²/2 at H/3 above the base (moment ρ0 g H³/6), per metre in 2D."""

from __future__ import annotations

import pytest

from fsi import scene as scenes
from fsi.fluid.solver import FluidSolver
from fsi.scene.cases import hydrostatic_scene

RHO, G, H, L = 1000.0, 9.81, 0.2, 0.2


@pytest.fixture(scope="module")
def still_tank():
    s = FluidSolver(hydrostatic_scene(dim=2, length=L, depth=H, spacing=0.01, threads=1))
    s.advance(0.2)
    return s


def test_at_rest_the_tank_carries_the_weight_and_no_net_shear_or_moment(still_tank):
    s = still_tank
    weight = float(s.mass[s.kind == 0].sum()) * G  # [N/m]
    force, moment = s.tank_load()
    print(f"F = {force} N/m against the weight {weight:.2f} N/m; M = {moment}")
    # the residual motion of the settling liquid is well under 0.5 % of its weight
    assert abs(-force[2] / weight - 1) < 5e-3, "the tank must carry the liquid's weight"
    assert abs(force[0]) < 1e-3 * weight, "a symmetric tank at rest takes no base shear"
    assert abs(moment[1]) < 1e-3 * weight * L, "nor an overturning moment about its base centre"


def test_a_side_wall_carries_the_hydrostatic_resultant_and_its_moment(still_tank):
    force, moment = still_tank.tank_load("x+")
    F, M = RHO * G * H**2 / 2, RHO * G * H**3 / 6
    print(f"x+ wall: F_x {force[0]:.2f} vs {F:.2f} N/m, M_y {moment[1]:.3f} vs {M:.3f} N m/m")
    # the wall particles' force has a first-order discretisation error, measured -2.3 % at
    # H/dx = 20 against the transferred hydrostatic force (tests/coupling/test_coupling.py)
    assert abs(force[0] / F - 1) < 0.04, "x+ wall: hydrostatic resultant rho g H^2/2"
    assert force[0] > 0, "the liquid pushes the x+ wall outward"
    assert abs(moment[1] / M - 1) < 0.05, "x+ wall: moment rho g H^3/6 about the base"


def test_force_and_moment_probes_through_the_scene(tmp_path):
    from fsi.run import run

    base = scenes.to_dict(hydrostatic_scene(dim=2, length=L, depth=H, spacing=0.02, threads=1))
    base["scene"]["duration"] = 0.05
    base["probe"] = [
        {"name": "base_shear", "kind": "force", "component": "x"},
        {"name": "weight", "kind": "force", "component": "z"},
        {"name": "wall", "kind": "force", "component": "x", "shell": "x+"},
        {"name": "overturning", "kind": "moment", "component": "y"},
    ]
    summary = run(scenes.from_dict(base), tmp_path / "run", pictures=False)
    probes = summary["probes"]
    assert probes["weight"]["final"] < 0, "the bottom is pushed down"
    assert probes["wall"]["final"] > 0
    with pytest.raises(scenes.SceneError, match=r"probe\[0\]\.shell"):
        base["probe"] = [{"name": "f", "kind": "force", "shell": "roof"}]
        scenes.from_dict(base)
