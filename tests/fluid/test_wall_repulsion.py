"""The repulsive wall force (`fsi.fluid.equations.wall_repulsion`, Monaghan 1994) on the case
it is for: the 2D tank of `fsi study stability` shaken at a0 = 0.5 g at 10 f1 for 1 s, with
the low-dissipation numerics (Wendland, h = 3 dx, laminar viscosity, MLS every 30 steps).

Reference: the kinematic wall condition v·n = 0, no liquid crosses a wall face; the guard's
count of fluid particles inside the wall layers (`fsi.guard.outside_counts`) must stay 0 at
every step. The same run without the force lets the contact line at the free surface drift
into the walls (measured: 2 particles, up to 3.4 mm, i.e. 0.17 dx), which shows the case
tells the two apart. The force's reach (`wall_reach`) covers the whole wall face and no
lattice site in front of it.
"""

import copy
import math

import pytest

from fsi import scene as scenes
from fsi.fluid.equations import wall_reach
from fsi.fluid.solver import FluidSolver
from fsi.guard import outside_counts
from fsi.studies import stability

NUMERICS = {"kernel": "wendland", "h_ratio": 3.0, "viscosity": "laminar", "alpha": 0.0,
            "density_diffusion": 0.0, "reinit": "mls", "boundary_layers": 5}  # fmt: skip


def most_in_walls(repulsion: float) -> int:
    d = copy.deepcopy(stability.fluid_cases(False)["high_frequency"])
    d["fluid"]["numerics"] |= NUMERICS | {"wall_repulsion": repulsion}
    sc = scenes.from_dict(d)
    s = FluidSolver(sc)
    worst = 0
    while s.time < sc.duration:
        s.step(dt_max=sc.duration - s.time, land=True)
        beyond, inside = outside_counts(s.pos, s.kind, sc)
        worst = max(worst, beyond + inside)
    return worst


@pytest.mark.slow
def test_the_shaken_contact_line_stays_out_of_the_walls():
    assert most_in_walls(0.01) == 0, "fluid particles crossed the wall face with the force on"
    assert most_in_walls(0.0) > 0, "the case no longer shows the drift the force is for"


@pytest.mark.parametrize("dim", [2, 3])
def test_the_reach_covers_the_face_and_spares_the_lattice(dim):
    # first boundary layer dx/2 behind the face: the face point farthest from its particles
    # (between 2 of them in 2D, 4 in 3D) is (dx/2) √dim away; a fluid lattice site dx/2 in
    # front of the face lies dx from its nearest wall particle
    dx = 0.02
    r0 = wall_reach(dx, dim)
    assert 0.5 * dx * math.sqrt(dim) < r0 < dx
