"""The wet surface and the two transfers across it (paper, section 4).

Wet surface. The boundary particles of a deformable tank side (a flat side of a box, the flat
bottom of a cylinder tank, or its curved side wall, bound along its local normal; the wall and
the bottom joined in one shell, the particles of both) are bound once, at the start, to
material points of the wall (`Structure.bind`): each keeps its material point ξ on the
mid-surface and its signed distance d along the reference normal n0 (the first layer sits half
a spacing behind the wet face, which is the tank's inner face; the mid-surface is a further t/2
out). Eq. (25): every coupling step the particle is put at its distance d behind the fibre
point of the wall's face nearest to it, the lever ℓ = clip(d, −t/2, t/2),

    x_p = ξ + d n0 + u(ξ) + ℓ θ(ξ) × n0,   v_p = u̇(ξ) + ℓ θ̇(ξ) × n0,

(the beam of a 2D scene: x_p = ξ + d n0 + U + ℓ β t0; geometry = "nonlinear": the section
turned exactly, ℓ ((cos β − 1) n0 + sin β t0)): the layers behind the face translate with it
and do not swing with the wall's rotation on the lever d, which would give a thin wall's
boundary layers a tangential motion it does not have and hang the liquid on the shell's small
rotational inertia (`fsi.structure.binding`). Particles beyond an edge of the wall follow the
edge (a clamped edge: they stay), so the corner with a rigid side does not open. Under
load = "particle_force" each particle of a tank wall stands for the wall patch of one particle
spacing square about its foot: it moves with the patch's mean motion and its force loads the
patch, the transpose (`fsi.structure.binding.patch_matrix`), so the liquid meets the wall's
compliance under a distributed load, not the dimple a point load makes in a thin wall.

Initial state. The particle tank is generated on the scene's lattice and taken as the tank whose
walls carry their static (hydrostatic) deflection — that deflection is a fraction of a spacing
(27 mm, 0.14 dx, on the paper's wall) — so the particles and pressure points follow the wall's
displacement *from its static state*: x_p = x0 + (x(t) − x_static). The fluid then starts in
equilibrium with the deflected walls and nothing rings at t = 0 (moving the wall particles out by
the static deflection instead opens a gap that the liquid falls into: −8 mm at the paper's wall
gauge within 0.1 s).

Pressure (eqs. 26–28). The wall's pressure space is Lagrange P1/Q1 on the wall mesh; at its
dof points, moved to the current wet face (offset +t/2 towards the liquid), the fluid pressure
is sampled from the fluid particles within 2h — by default the kernel-weighted average of
eq. (27) with each particle's pressure carried to the point by the body-force gradient
("body_average": exact at rest, and an average, so it does not amplify the particle noise where
the wall cuts the kernel support), or the plain average ("shepard", biased by O(ρ g h) at a
bottom), or the MLS-corrected interpolation ("mls", which extrapolates from one side at the
wet face: on the paper's tank the walls then start vibrating after 1 s, ±60 mm at the top by
3 s) — and handed to the structure, which
assembles the nodal forces f = −Q·P, Q = ∫ Nᵀ n N dA (`fsi.structure.loads.pressure_form`).

Parts wet on both faces (a scene's [[wet_part]]: a gate, a baffle). The boundary particles fill
the part's thickness and bind to its mid-line with signed distances −t/2 ≤ d ≤ t/2, so both
faces follow the same beam. The pressure is sampled at two points per pressure dof, one in
front of each face, at ±(t/2 + h) along n0, and the part takes the jump P = p⁺ − p⁻ (eqs. 26–28
on each face: the load −Q·p⁺ of the "+" face plus +Q·p⁻ of the other, whose outward normal is
−n0). The sample stands h off the face so that the liquid on the far face, at least t + h from
the point, lies beyond the kernel support 2h whenever t ≥ h: sampled on the face itself, a
liquid particle of the far side that comes a little closer to its face than Δ/2 enters the
normalised average with the full weight of its pressure (measured on the Antoci gate at Δ = 2 mm,
t = 5 mm, 2h = 6 mm: the jump then collapses as the gate opens and it swings back shut). Each
face's sample is clipped at zero before the difference, as for a wall.

The sampled jump reads low once an impact has pressed the part's boundary particles: dynamic
boundary particles (Crespo et al. 2007) keep the density the liquid pressed into them, and
their pressure holds the liquid off the face. Measured on the dam-break plate at Δ = 3.65 mm
(scenes/dam_break_plate.toml): the upstream face column at 1066 kg/m³ (23 kPa) at 0.2 s
against 1–2 kPa in the liquid beside it, the liquid 1.5–2.3 Δ off the face (Δ at rest), and
the first peak 9 % (17 % at 2.5 mm) below the published solutions. The shipped parts take the
particle force instead (load = "particle_force", `Fluid.wall_forces`): the fluid's force on
each of the part's particles, the force that does hold the liquid there, applied at the
particle's material point with its lever d, inside the part (`Structure.set_point_forces`:
the moment d t0·F of the linear kinematics; at its foot, not spread over a patch as on a tank
wall: the part is several spacings thick, `fsi check`, so its bending length exceeds the
spacing; the turned section's lever is d t_β·F, which the
d sin β |F| of the difference makes a distributed moment of a few per cent of the bending
moment, against the opening). With it the plate's first peak is 3 % above their mean. The
part's particles start at ρ0 (they stand beyond the column, `FluidSolver` gives them no head),
so at t = 0 the particle force on the Antoci gate is 41 % of the hydrostatic one (31.2 against
75.9 N/m); the liquid presses them to it in 2 ms (2L/c0 = 5 ms), after which it swings between
56 and 97 N/m over 2–10 ms, 82 N/m (+8 %) on average (the gate made rigid, E = 1e11 Pa: the
liquid runs against the particles until they carry it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .interface import Fluid, Structure

#: scene coupling.pressure -> order of `Fluid.sample_pressure` (1 MLS-corrected, 0 Shepard,
#: 2 Shepard with the body-force gradient)
PRESSURE_ORDER = {"mls": 1, "shepard": 0, "body_average": 2}


@dataclass
class WetSide:
    """One deformable side: its particle ids and bindings, and its pressure points."""

    side: str
    ids: np.ndarray
    particles: object  # Binding of the boundary particles
    pressure_points: object  # Binding of the pressure dofs (wet face; both faces: "+" then "−")
    faces: int = 1  # 2: wet on both faces, the load is the jump p⁺ − p⁻

    @classmethod
    def build(
        cls,
        fluid: Fluid,
        structure: Structure,
        side: str,
        faces: int = 1,
        standoff: float = 0.0,
        patch: float | None = None,
        fluid_sides: tuple = (),
    ) -> WetSide:
        """``faces`` = 2: wet on both faces, each sampled ``standoff`` (h) off its face into
        the liquid (module docstring); ``patch``: each particle of a wall (``faces`` = 1) moves
        with, and loads, the square of that side about its foot (the particle spacing, load =
        "particle_force"); ``fluid_sides``: the fluid's tank sides whose boundary particles
        the part carries, when they are several (a cylinder tank's wall and bottom as one
        shell; default: ``side`` alone)."""
        ids = np.concatenate([fluid.wall_particles(s) for s in fluid_sides or (side,)])
        if len(ids) == 0:
            raise ValueError(f"the fluid has no boundary particles on side {side!r}")
        pos, _ = fluid.wall_positions(ids)
        face = structure.pressure_binding(side)
        if faces == 2:  # the same dofs on the mid-line, offset ±(t/2 + h) (module docstring)
            mid = np.concatenate([face.xi, face.xi])
            off = face.offset + standoff
            face = structure.bind(mid, side, offset=np.concatenate([off, -off]))
        patch = patch if faces == 1 else None
        return cls(side, ids, structure.bind(pos, side, patch=patch), face, faces)

    def load(self, p: np.ndarray) -> np.ndarray:
        """The pressure the part takes from the sampled face pressures: p itself, or the jump
        p⁺ − p⁻ of a part wet on both faces."""
        if self.faces == 1:
            return p
        n = len(p) // 2
        return p[:n] - p[n:]


@dataclass
class SurfaceMotion:
    """Positions of a side's particles and pressure points at one instant."""

    x: np.ndarray
    xp: np.ndarray

    @classmethod
    def of(cls, structure: Structure, wet: WetSide, state, reference=None) -> SurfaceMotion:
        """The positions of a part state (d, v); with ``reference`` (the static state's
        motion) taken relative to it, x0 + (x − x_ref) (module docstring)."""
        x, _ = structure.surface_state(wet.particles, (state[0], None))
        xp, _ = structure.surface_state(wet.pressure_points, (state[0], None))
        if reference is not None:
            x = x - reference.x + wet.particles.x0
            xp = xp - reference.xp + wet.pressure_points.x0
        return cls(x, xp)

    def wall_towards(
        self, other: SurfaceMotion, a: float, dt: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """The particles inside a structure step of length ``dt`` from this motion to
        ``other``, at the fraction ``a`` of it: on the chord, (1 − a)·self + a·other, with the
        chord's velocity (other − self)/dt, the rate of the motion they are given, so that the
        wall motion the liquid integrates over the step (continuity, eq. 5) is the wall's
        (`fsi.coupling.scheme`)."""
        return (1.0 - a) * self.x + a * other.x, (other.x - self.x) / dt

    def points_towards(self, other: SurfaceMotion, a: float) -> np.ndarray:
        """The pressure points' positions, interpolated as in `wall_towards`."""
        return (1.0 - a) * self.xp + a * other.xp


def displacement_to_fluid(fluid: Fluid, wet: WetSide, x: np.ndarray, v: np.ndarray) -> None:
    """Put the side's boundary particles on the wall (eq. 25) at positions x, velocities v."""
    fluid.set_wall_motion(wet.ids, x, v)


def pressures_from_fluid(fluid: Fluid, points: dict, order: int = 1) -> dict:
    """The wet-face pressures of several sides in one sampling pass: {side: pressures} at
    {side: wet-face points (M, 3)}."""
    sides = list(points)
    p = wet_face_pressure(fluid, np.concatenate([points[k] for k in sides]), order)
    cuts = np.cumsum([len(points[k]) for k in sides])[:-1]
    return dict(zip(sides, np.split(p, cuts), strict=True))


def wet_face_pressure(fluid: Fluid, points: np.ndarray, order: int = 1) -> np.ndarray:
    """Fluid pressure [Pa] at wet-face points (particles within 2h; eq. 27), never
    below zero: the liquid pushes the wall but does not pull it (as the wall particles' own
    pressure, `fsi.fluid.eos.pressures`); near the free surface the corrected interpolation
    extrapolates the linear profile to negative values within 2h above it."""
    return np.maximum(fluid.sample_pressure(points, order=order), 0.0)
