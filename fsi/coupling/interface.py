"""The contract between the coupling and each partner: every call that `fsi.coupling.scheme`
and `fsi.coupling.transfer` make on the fluid, on the structure and on the structure's bound
points, and nothing else (``tests/coupling/test_interface.py`` checks that the solvers, and any
test double, have each member with a compatible signature).

The fluid (`fsi.fluid.solver.FluidSolver`) and the structure (`fsi.structure.solver.ShellSolver`)
implement these protocols; neither imports the other, and a test may drive either alone
against a fake partner. Points are (M, 3) arrays in the tank frame (2D scenes: the x–z plane,
y = 0); particle ids are the fluid's stable ids (`wall_particles`).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Bound(Protocol):
    """Points bound to material points of a structural part (`Structure.bind`)."""

    x0: np.ndarray  # (M, 3) reference positions of the points
    offset: np.ndarray  # (M,) their signed distances from the mid-surface along its normal


@runtime_checkable
class Fluid(Protocol):
    """The SPH side: boundary particles that can be moved, pressures and forces to sample."""

    time: float

    def advance(self, t_end: float, before_step=None, callback=None) -> int:
        """Step to ``t_end`` exactly (variable Δt, the last step shortened), calling
        ``before_step(fluid)`` before and ``callback(fluid)`` after every step."""

    def wall_particles(self, side: str) -> np.ndarray:
        """Stable ids of the boundary particles of a tank side."""

    def wall_positions(self, ids) -> tuple[np.ndarray, np.ndarray]:
        """(positions, velocities) of those particles."""

    def set_wall_motion(self, indices, positions, velocities) -> None:
        """Move those particles (held until set again): eq. (25)."""

    def sample_pressure(self, points, radius=None, order=None, planes=None) -> np.ndarray:
        """Pressure at points from the fluid particles within ``radius`` (default 2h): eq. (27);
        ``order`` as `fsi.coupling.transfer.PRESSURE_ORDER`; ``planes`` (M, 6): each point's
        average over the particles on the positive side of its plane (point, normal) only (a
        face of a part wet on both faces; a zero normal cuts nothing)."""

    def wall_forces(self, ids) -> np.ndarray:
        """Force (M, 3) of the fluid on each of those particles (load = "particle_force")."""

    def wall_force(self, ids) -> np.ndarray:
        """Their resultant (3,)."""

    def save_state(self) -> dict:
        """Everything that evolves (the implicit scheme's restart from t_n)."""

    def restore_state(self, state: dict) -> None:
        """Back to a state of `save_state`, bitwise."""


@runtime_checkable
class Structure(Protocol):
    """The shell side: a wet surface with material points, an interface load, Newmark steps."""

    @property
    def time(self) -> float: ...

    @property
    def time_step(self) -> float: ...

    def bind(self, points, part=None, offset=None, patch=None) -> Bound:
        """Bind spatial points to material points of a part (``patch``: each moving with, and
        loading, the square of that side about its foot)."""

    def pressure_binding(self, part=None) -> Bound:
        """The points where the part takes its pressure (the wet face), bound."""

    def state_arrays(self, predict: float = 0.0) -> dict:
        """{part: (d, v)} now, or predicted ``predict`` seconds ahead."""

    def surface_state(self, binding, state=None) -> tuple[np.ndarray, np.ndarray]:
        """(positions, velocities) of bound points for a part state (d, v) (default: now; v
        None: the positions only, velocities None)."""

    def set_pressure(self, values, part=None) -> None:
        """The pressure at the points of `pressure_binding`: the load f = −Q·P of eq. (28)."""

    def set_point_forces(self, forces, binding) -> None:
        """Forces (M, 3) at bound points, as consistent nodal loads (load = "particle_force")."""

    def interface_force(self, part=None) -> dict:
        """Resultant of the interface load: {"nodal": (3,), "integral": (3,)}."""

    def setup_dynamics(self, static: bool = True) -> None:
        """Newmark from the static state under the loads and the pressure set (``static``), or
        from rest undeformed with every load applied suddenly."""

    def advance(self, dt: float) -> float:
        """One step of the structure's own Δt."""

    def save_state(self) -> dict:
        """Everything that evolves."""

    def restore_state(self, state: dict) -> None:
        """Back to a state of `save_state`."""
