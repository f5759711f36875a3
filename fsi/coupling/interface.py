"""What the coupling needs of each participant (duck typing, checked with ``isinstance``).

The fluid (`fsi.fluid.solver.FluidSolver`) and the structure (`fsi.structure.solver.ShellSolver`)
implement these protocols; tests drive either one alone against a fake partner that implements
the other. Points are (M, 3) arrays in the tank frame (2D scenes: the x–z plane, y = 0).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Fluid(Protocol):
    """The SPH side: boundary particles that can be moved, pressures that can be sampled."""

    time: float

    def advance(self, t_end: float, before_step=None, callback=None) -> int:
        """Step to ``t_end`` exactly (variable Δt, the last step shortened), calling
        ``before_step(fluid)`` before and ``callback(fluid)`` after every step."""

    def wall_particles(self, side: str) -> np.ndarray:
        """Stable ids of the boundary particles of a tank side."""

    def wall_positions(self, ids) -> tuple[np.ndarray, np.ndarray]:
        """(positions, velocities) of those particles."""

    def set_wall_motion(self, ids, positions, velocities) -> None:
        """Move those particles (held until set again)."""

    def sample_pressure(self, points, radius=None, order=None) -> np.ndarray:
        """Pressure at points from the fluid particles within ``radius`` (default 2h)."""

    def wall_force(self, ids) -> np.ndarray:
        """Force (3,) of the fluid on those particles."""

    def save_state(self) -> dict: ...

    def restore_state(self, state: dict) -> None: ...


@runtime_checkable
class Structure(Protocol):
    """The shell side: a wet surface with material points, a pressure load, Newmark steps."""

    @property
    def time(self) -> float: ...

    @property
    def time_step(self) -> float: ...

    def bind(self, points, part=None, offset=None):
        """Bind spatial points to material points of a part (a `Binding`)."""

    def pressure_binding(self, part=None):
        """The points where the part wants its pressure (the wet face), bound."""

    def state_arrays(self, predict: float = 0.0) -> dict:
        """{part: (d, v)} now, or predicted ``predict`` seconds ahead."""

    def surface_state(self, binding, state=None) -> tuple[np.ndarray, np.ndarray]:
        """(positions, velocities) of bound points for a part state (default: now)."""

    def set_pressure(self, values, part=None) -> None:
        """The pressure at the points of `pressure_binding`."""

    def interface_force(self, part=None) -> dict:
        """Resultant of the interface load: {"nodal": (3,), "integral": (3,)}."""

    def setup_dynamics(self) -> None:
        """Static initial state under the loads and the pressure set; Newmark from there."""

    def advance(self, dt: float) -> float:
        """One step of the structure's own Δt."""

    def save_state(self) -> dict: ...

    def restore_state(self, state: dict) -> None: ...
