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
faces follow the same beam. The pressure is sampled at two points per pressure dof, one on each
face, at ±t/2 along n0, and the part takes the jump P = p⁺ − p⁻ (eqs. 26–28 on each face: the
load −Q·p⁺ of the "+" face plus +Q·p⁻ of the other, whose outward normal is −n0). Each face's
sample is the body-corrected average of eq. (27) about its point over its own side's liquid
only: particle b counts where (r_b − m)·n ≥ 0, m = (x⁺ + x⁻)/2 the current mid-surface point of
the sample's fibre and n = ±(x⁺ − x⁻)/|x⁺ − x⁻| its current direction towards the face
(`WetSide.planes`, `fsi.fluid.probes.interpolate`). Uncut, the support 2h about a point on one
face reaches the far face's liquid (its first layer Δ/2 behind that face, t + Δ/2 away) wherever
t < 2h + Δ/2 — the Antoci gate at Δ = 2 mm (t = 5 mm, 2h = 6 mm), the plate of
scenes/gate_3d.toml at Δ = 10 mm (20 mm against 35 mm) — and a far particle enters the
normalised average with the full weight of its pressure: a face whose own side is dry reads the
other face's pressure in full (tests/fluid/test_probes.py). The cut is the mid-surface, not the
far face: the part's own particles are boundary particles and enter neither sum, so the two
planes differ only for liquid within the part's thickness — a far-side particle pressed in among
the part's particles at an impact, which the mid-surface keeps out unless it crossed the part's
middle, and the liquid beyond a free edge (the top of a submerged plate, its free sides), which
the mid-surface shares out, each particle to one face, where the far face's plane would count it
on both. A sample on its face reads the liquid's answer to the part's motion without the lag
s/c0 of a sample standing s off the face (a lag that feeds a vibration, below), and its
body-corrected average is exact at rest: a liquid at rest about a part inclined under gravity,
or in a tank accelerated along n0, loads it with the ρ0 |b·n| t of the volume it displaces (the
buoyancy; a sample s off each face would read ρ0 |b·n| (t + 2s)). Measured on the weir of
scenes/gate_3d.toml at Δ = 10 mm, its mean jump over 0.3–0.6 s at Δt_s = 0.25 ms: −1.46 %
(moment −0.67 %, tip +0.22 %), where uncut samples standing s = 2h − t off the faces read −8.6 %
(a margin of Δ/2 from the far face's liquid) and s = h off −0.75 %. Each face's sample is
clipped at zero before the difference, as for a wall.

A 3D part (the flat plate of `fsi.structure.wet_parts`) takes the jump the same way: the Q1
pressure dofs of its mid-surface are sampled on its faces, at ±t/2 along n0, each over its own
side's liquid, and the load is f = −Q·(p⁺ − p⁻) over the mid-surface; a dry sample (no liquid
within 2h on its side) reads 0, so a plate wet on one face takes that face's pressure alone.
The load covers the whole mid-surface, so the tank's particles in the plate's shadow
(`fsi.fluid.wet_parts`) carry none of it. Staggered, the pressure's answer to the plate's own
motion — the acoustic load ρf c0 v on each wet face — reaches the plate a step late, and the
group ρf c0 Δt_s / (ρs t) decides its stability (van Brummelen 2009: for a compressible fluid
the added mass of a step grows with Δt). A sample standing off the face adds a lag of its own:
the liquid's answer to the face's motion reaches it s/c0 later (ω s/c0 = 50° at 200 Hz for
s = 7.5 mm), and once that and the step's lag add up to a quarter period the acoustic load
feeds the vibration instead of damping it. Measured on the plate of scenes/gate_3d.toml through
the surface wet on both faces (ρs t = 20 kg/m², c0 = 10.85 m/s) at Δ = 5 mm, Δt_s = 0.5 ms
(group 0.27), β = 1e-4 s (below), its net load's part above 100 Hz in rms over successive
0.1 s (fsi/studies/wet_part_3d.py): sampled s = h = 7.5 mm off its faces, it grew at 200 Hz
(10 steps a period), 0.024, 0.041, 1.6 and 4.1 N from t = 0, the samples 0.02–0.08 m deep
±400 Pa about hydrostatics by 0.25–0.3 s, the tip ±0.3 mm by 0.4 s, while the liquid's level
at the faces stayed within 1.3 mm of rest and the particle force at rest (its mean net force
+0.5 % of one face's): not the samples at the free surface, the compartments' sloshing (2.1 and
2.7 Hz) or the 6 Hz first mode. Sampled on its faces: 0.001–0.0025 N over 0.6 s, the tip within
0.004 mm, the net force over 0.3–0.6 s −0.04 % of one face's. The 2D strip of the same section
(tests/coupling/test_wet_parts.py) sways the same way at s = h, 3.5 % of one face's load rms
over 0.4–0.6 s, the jump doing +1446 µJ/m of work on it there, all but 1 % above 100 Hz; at
s = h/2 and 0 it is at rest, 0.54 and 0.52 % (the particle force's 0.55 %), +1.4 and +1.6 µJ/m
of work, +0.2 and −0.1 above 100 Hz, and on its faces also at Δt_s = 1 ms (0.76 %).

On the faces the step's own lag remains, and the kernel's reach adds to it: the one-sided
average about a point on the face reads the liquid out to 2h from it, its weight's centroid
0.42 h deep (Wendland's W over a half-space: 3 mm at Δ = 5 mm, 6 mm at 10 mm, 20° and 40° of a
200 Hz period at c0), so the coarser the spacing the later it reads the face's motion. At
Δ = 5 mm (the plate's net load above 100 Hz, rms over successive 0.1 s): at 1 ms (group 0.54) it
grew from 0.02 to 0.47 N over 0.6 s at 190–220 Hz; at 0.5 ms (0.27) slowly, from 0.0025 N
at 0.3 s to 0.026 N at 1 s (0.37 % of one face's load); at 0.25 ms (0.135) it levelled off
at 0.001 N over 0.5–1 s. At Δ = 10 mm, where the plate (20 mm) is thinner than 2h + Δ/2 = 35 mm,
faster: at 1 ms from 0.018 N in the first 0.1 s to 13 N (1.8 times one face's load) by 0.3 s,
its mean over 0.5–1 s −1.7 % of one face's, the tip −11 % of the one-sided deflection; at 0.5 ms
from 0.0033 N to 0.082 N at 0.3–0.4 s, 0.7 N at 0.5–0.6 s and 5.6 N at 0.9–1 s (the same with
the far face's liquid left in the average, 0.0032 to 0.44 N by 0.6 s; the 2D strip 0.046
to 8.8 N/m, 10 % of one face's rms over 0.4–0.6 s, where s = h off its faces it stayed
at 0.06–0.19 N/m and 0.40 %, the plate at 0.0006–0.008 N, which swayed at 0.8 ms and at
Δ = 5 mm: a lag that happens to leave one spacing at rest); at 0.25 ms (0.136) between 0.0007
and 0.013 N over 1 s (0.18 % of one face's load), the mean net force over 0.5–1 s −0.05 %, the
tip +0.12 % (the 2D strip 0.9 %). The particle force at the scene's 1 ms grows at Δ = 5 mm too,
from 0.0016 N at 0.2 s to 0.21 N at 0.6 s at 250 Hz; at 0.5 ms, undamped, it stays between
0.0004 and 0.006 N over 1 s. So `fsi check` accepts the jump on a part, 2D or 3D, at a group of
at most 0.14 (`fsi.scene.validation.JUMP_GROUP`), whatever its thickness, and refuses it
otherwise: the 2D strip on its faces is at rest at 1 ms at Δ = 5 mm (0.76 %), but sways at
0.5 ms at 10 mm (10 %) and is at rest at 0.25 ms there (0.9 %).

The stiffness damping. Even at a stable step the jump sampled off the faces pumps the plate's
unresolved modes, which no sampled pressure resolves: measured on the weir at Δ = 5 mm,
Δt_s = 0.5 ms, s = h, the liquid layer at its face near the surface pressed to 640 Pa against
120 Pa hydrostatic, and over 0.3–0.6 s the jump's resultant read +3.3 %, its moment +12.5 %, the
tip +23 % (at Δ = 10 mm +2.1 %); with stiffness-proportional Rayleigh damping β = 1e-4 s (ζ = β
ω / 2: 0.2 % at the 6 Hz first mode, 68 % at c0/Δ = 2.2 kHz) the resultant −0.9 %, the tip
−0.5 %, the profile hydrostatic. Sampled on its faces (s = 0, Δ = 5 mm) the jump pumps nothing
the damping takes out: undamped at 0.5 ms the weir reads −1.00 % (force) and −0.75 % (tip), as
damped, and the plate wet on both faces −0.04 % of one face's load, its part above 100 Hz
0.0028, 0.0044 and 0.0081 N rms over the successive 0.1 s from 0.3 s (damped 0.0025, 0.0045 and
0.0079 N). The study runs the jump with both (0.25 ms, β = 1e-4 s). The shipped load is the
particle force, which gives the plate back what its particles give the liquid and needs no
damping, and at Δ = 10 mm not the short step (at Δ = 5 mm it too grows at 1 ms, above).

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
        patch: float | None = None,
        fluid_sides: tuple = (),
    ) -> WetSide:
        """``faces`` = 2: wet on both faces, each face sampled on it, one-sided (`planes`;
        module docstring); ``patch``: each particle of a wall (``faces`` = 1) moves with, and
        loads, the square of that side about its foot (the particle spacing, load =
        "particle_force"); ``fluid_sides``: the fluid's tank sides whose boundary particles the
        part carries, when they are several (a cylinder tank's wall and bottom as one shell;
        default: ``side`` alone)."""
        ids = np.concatenate([fluid.wall_particles(s) for s in fluid_sides or (side,)])
        if len(ids) == 0:
            raise ValueError(f"the fluid has no boundary particles on side {side!r}")
        pos, _ = fluid.wall_positions(ids)
        face = structure.pressure_binding(side)
        if faces == 2:  # the same dofs on the mid-line, on the faces at ±t/2 (module docstring)
            mid = np.concatenate([face.xi, face.xi])
            face = structure.bind(mid, side, offset=np.concatenate([face.offset, -face.offset]))
        patch = patch if faces == 1 else None
        return cls(side, ids, structure.bind(pos, side, patch=patch), face, faces)

    def planes(self, xp: np.ndarray) -> np.ndarray | None:
        """The plane each sample's average is cut at, (M, 6) point and normal: for the samples
        at xp on the "+" faces, then the "−" faces, the mid-surface point m = (x⁺ + x⁻)/2 of
        their fibre with its current direction n⁺ = (x⁺ − x⁻)/|x⁺ − x⁻| towards the "+" face,
        and −n⁺ towards the other; each face reads only the liquid on its own side of the
        mid-surface (`Fluid.sample_pressure`, module docstring). None on a wall (one face)."""
        if self.faces == 1:
            return None
        n = len(xp) // 2
        mid = 0.5 * (xp[:n] + xp[n:])
        fibre = xp[:n] - xp[n:]
        fibre /= np.linalg.norm(fibre, axis=1)[:, None]
        return np.concatenate([np.hstack([mid, fibre]), np.hstack([mid, -fibre])])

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


def pressures_from_fluid(fluid: Fluid, points: dict, order: int = 1, planes=None) -> dict:
    """The wet-face pressures of several sides in one sampling pass: {side: pressures} at
    {side: sample points (M, 3)}, each side's average cut at {side: planes (M, 6) or None}
    (`WetSide.planes`; None: uncut, a wall)."""
    sides = list(points)
    planes = planes or {}
    cuts = [planes.get(k) for k in sides]
    plane = None
    if any(c is not None for c in cuts):  # a zero normal cuts nothing (`Fluid.sample_pressure`)
        plane = np.concatenate(
            [
                np.zeros((len(points[k]), 6)) if c is None else c
                for k, c in zip(sides, cuts, strict=True)
            ]
        )
    p = wet_face_pressure(fluid, np.concatenate([points[k] for k in sides]), order, plane)
    split = np.cumsum([len(points[k]) for k in sides])[:-1]
    return dict(zip(sides, np.split(p, split), strict=True))


def wet_face_pressure(fluid: Fluid, points: np.ndarray, order: int = 1, planes=None) -> np.ndarray:
    """Fluid pressure [Pa] at wet-face points (particles within 2h; eq. 27; ``planes``: each
    point's average one-sided, `WetSide.planes`), never below zero: the liquid pushes the wall
    but does not pull it (as the wall particles' own pressure, `fsi.fluid.eos.pressures`); near
    the free surface the corrected interpolation extrapolates the linear profile to negative
    values within 2h above it."""
    return np.maximum(fluid.sample_pressure(points, order=order, planes=planes), 0.0)
