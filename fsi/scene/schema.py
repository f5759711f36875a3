"""The scene's schema: frozen dataclasses in SI units (m, s, kg, Pa), each field declared with
its default, its allowed range or choices and its unit, so that validation
(:mod:`fsi.scene.validation`) and its messages come from the declaration.

A default that depends on other fields is declared next to the field as an :class:`Implied`
with the reason; the reader fills it in where the scene does not give the field, and keeps a
note of it (``Scene.implied``) so that ``fsi check`` shows it as derived.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fsi.coupling.scheme import INITIAL_STATES, LOADS, SCHEMES
from fsi.coupling.transfer import PRESSURE_ORDER

from .derived import Derived, Implied

SIDES_3D = ("x-", "x+", "y-", "y+", "bottom")
#: the side of a tank that is not a box: its curved side wall (a cylinder tank's)
CURVED_SIDE = "wall"
#: the one edge of a cylinder tank's bottom (its circular rim)
RIM = "rim"
SIDES_2D = ("x-", "x+", "bottom")


class SceneError(ValueError):
    """A scene that cannot be run; the message says where and why."""


# --------------------------------------------------------------------------------------------
# Field declarations: the default, the allowed range or choices and the unit live next to the
# field, so that validation and the messages come from one place.


def _num(
    default=dataclasses.MISSING,
    *,
    gt=None,
    ge=None,
    le=None,
    lt=None,
    unit="",
    integer=False,
    hint="",
    implied: Implied | None = None,
):
    meta = {"kind": "int" if integer else "float", "gt": gt, "ge": ge, "le": le, "lt": lt}
    meta.update(unit=unit, hint=hint, implied=implied)
    return field(default=default, metadata=meta)


def _choice(default, options):
    return field(default=default, metadata={"kind": "choice", "options": tuple(options)})


def _meta(kind, default=dataclasses.MISSING, **extra):
    if isinstance(default, dict | list | tuple):
        return field(default_factory=lambda: default, metadata={"kind": kind, **extra})
    return field(default=default, metadata={"kind": kind, **extra})


@dataclass(frozen=True, kw_only=True)
class SceneInfo:
    name: str = _meta("name", "scene")  # a plain word: runs/NAME is its default output
    dimension: int = _choice(3, (2, 3))
    duration: float = _num(1.0, gt=0.0, unit="s")  # simulated time


TANK_SHAPES = ("box", "cylinder", "mesh")
#: the [tank] fields each shape is given by (the others must be left out)
TANK_SHAPE_FIELDS = {
    "box": ("length", "width", "height", "column_length"),
    "cylinder": ("radius", "height"),
    "mesh": ("mesh_file", "height"),
}


@dataclass(frozen=True, kw_only=True)
class Tank:
    """The liquid's container (fsi.fluid.geometry), open at the top unless a closed mesh:

    - "box": 0 ≤ x ≤ length, 0 ≤ y ≤ width, 0 ≤ z ≤ height;
    - "cylinder" (3D): upright about the z axis, x² + y² ≤ radius², 0 ≤ z ≤ height;
    - "mesh" (3D): the inside of the closed surface in ``mesh_file`` (gmsh .msh, STL, any
      format meshio reads), the liquid filled to ``fill_depth`` above its lowest point; its
      height is the mesh's (given, it must agree).
    """

    shape: str = _choice("box", TANK_SHAPES)
    length: float | None = _num(None, gt=0.0, unit="m")  # box: along x, the excitation direction
    width: float = _num(0.0, ge=0.0, unit="m")  # box: along y; ignored in 2D
    radius: float | None = _num(None, gt=0.0, unit="m")  # cylinder
    mesh_file: Path | None = _meta("path", None)  # mesh
    height: float | None = _num(None, gt=0.0, unit="m")
    fill_depth: float = _num(gt=0.0, unit="m")  # still-water depth H
    # "cosine" (box): z = H + initial_amplitude·cos(πx/length), the first sloshing mode at rest;
    # "first_mode" (box or cylinder): the first antisymmetric mode of the shape, for a cylinder
    # z = H + A J1(ξ1 r/R)/J1(ξ1) cos θ (the crest A at x = R)
    initial_surface: str = _choice("flat", ("flat", "cosine", "first_mode"))
    initial_amplitude: float = _num(0.0, ge=0.0, unit="m")
    # box: the liquid fills only 0 ≤ x ≤ column_length (a dam-break column on a dry bed);
    # None: all
    column_length: float | None = _num(None, gt=0.0, unit="m")


OBSTACLE_KINDS = ("box", "cylinder", "plate", "mesh")
#: the [[obstacle]] fields each kind is given by, beyond ``kind`` (the others left out)
OBSTACLE_FIELDS = {
    "box": ("centre", "size"),
    "cylinder": ("centre", "radius", "height"),
    "plate": ("centre", "size", "normal", "thickness"),
    "mesh": ("mesh_file",),
}


@dataclass(frozen=True, kw_only=True)
class Obstacle:
    """A rigid body in the liquid, fixed to the tank and moving with it (its boundary particles
    are walls like the tank's; the liquid inside it is removed), fsi.fluid.geometry:

    - "box": axis-aligned, ``centre`` and edge lengths ``size`` (x, y, z);
    - "cylinder" (3D): upright, ``centre`` (mid-height), ``radius``, ``height``;
    - "plate": a thin plate or baffle, the rectangle of ``size`` = (along e1, along e2) about
      ``centre`` with unit ``normal`` n and ``thickness`` across it; e1 = z × n is horizontal
      (x when n is vertical) and e2 = n × e1, so a vertical baffle has size = (its length
      across the tank, its height);
    - "mesh" (3D): the inside of the closed surface in ``mesh_file``.
    """

    kind: str = _choice(None, OBSTACLE_KINDS)
    centre: tuple = _meta("vec3", (0.0, 0.0, 0.0))  # m
    size: tuple = _meta("vec3", (0.0, 0.0, 0.0))  # m
    normal: tuple = _meta("vec3", (1.0, 0.0, 0.0))
    thickness: float | None = _num(None, gt=0.0, unit="m")
    radius: float | None = _num(None, gt=0.0, unit="m")
    height: float | None = _num(None, gt=0.0, unit="m")
    mesh_file: Path | None = _meta("path", None)


@dataclass(frozen=True, kw_only=True)
class FluidNumerics:
    spacing: float = _num(gt=0.0, unit="m")  # initial particle spacing dx
    h_ratio: float = _num(
        1.5, ge=1.0, le=3.0, hint="h = h_ratio·spacing must not be below the spacing"
    )
    kernel: str = _choice("cubic", ("cubic", "wendland"))
    viscosity: str = _choice("artificial", ("artificial", "laminar"))
    alpha: float = _num(0.01, ge=0.0, le=1.0)  # Monaghan artificial viscosity α
    # factor on the viscous term of fluid–boundary pairs: 1 = as between fluid particles (a
    # no-slip wall with the scheme's viscosity), 0 = free slip (fsi.fluid.equations)
    wall_viscosity: float = _num(1.0, ge=0.0, le=1.0)
    # Monaghan α of the fluid–boundary pairs alone, beside the laminar viscosity (DualSPHysics'
    # practice of a wall-only artificial viscosity): 0 = none (fsi.fluid.equations)
    wall_alpha: float = _num(0.0, ge=0.0, le=1.0)
    # the repulsive boundary force of Monaghan (1994), D [(r0/r)¹² − (r0/r)⁴] r/r² between a
    # fluid and a boundary particle closer than r0 (0.75·spacing in 2D, 0.92 in 3D), with
    # D = wall_repulsion·c0² (0 = off; 0.01 is D = g H at c0 = 10 sqrt(g H)): fsi.fluid.equations
    wall_repulsion: float = _num(0.0, ge=0.0, le=1.0)
    beta_visc: float = _num(0.0, ge=0.0, le=2.0)  # Monaghan artificial viscosity β
    sound_speed: Any = _meta("sound_speed", "auto")  # m/s, or "auto": c0 = 10·sqrt(g·H)
    reinit: str = _choice("mls", ("mls", "shepard", "none"))
    reinit_interval: int = _num(30, ge=1, integer=True)  # steps between re-initialisations
    density_diffusion: float = _num(0.0, ge=0.0, le=1.0)  # δ of δ-SPH (0 = off; 0.1 typical)
    boundary_layers: int = _num(2, ge=1, le=6, integer=True)
    # wall treatment: "dbc" dynamic boundary particles (Crespo et al. 2007), "mdbc" their
    # density from a ghost node mirrored into the fluid (English et al. 2022), fsi.fluid.mdbc
    wall: str = _choice("dbc", ("dbc", "mdbc"))
    # particle shifting δr = −A h |v| Δt ∇C (Lind et al. 2012, Skillen et al. 2013): A, 0 = off
    shifting: float = _num(0.0, ge=0.0, le=10.0)
    cfl: float = _num(0.3, gt=0.0, le=1.0)  # Δt = cfl·min(Δt_f, Δt_cv), paper eq. (12)
    # time integration (fsi.fluid.integrators): the paper's predictor–corrector (two
    # evaluations of the rates a step) or position Verlet (one evaluation a step; as accurate
    # with δ-SPH, noisier with MLS alone)
    integrator: str = _choice("predictor_corrector", ("predictor_corrector", "symplectic"))
    energy: bool = _meta("bool", False)  # integrate the energy equation (11)
    # the liquid against solids off its lattice (turned plates, columns, meshed bodies) relaxed
    # to an even packing before the run (fsi.fluid.packing)
    packing: bool = _meta("bool", True)
    # divergence guard (fsi/guard.py): fluid particles tolerated beyond the tank's walls, and
    # the floor of Δt as a fraction of the estimate at rest
    lost_particles: int = _num(0, ge=0, integer=True)
    dt_floor: float = _num(1.0e-3, gt=0.0, lt=1.0)
    threads: int = _num(0, ge=0, integer=True)  # Numba threads; 0 = the cores free of other work


@dataclass(frozen=True, kw_only=True)
class Fluid:
    density: float = _num(1000.0, gt=0.0, unit="kg/m3")  # reference density ρ0
    viscosity: float = _num(1.0e-6, ge=0.0, unit="m2/s")  # kinematic viscosity ν
    gravity: float = _num(9.81, ge=0.0, unit="m/s2")
    numerics: FluidNumerics | None = None


@dataclass(frozen=True, kw_only=True)
class RecordComponent:
    """One component of a recorded ground motion: a file and the axis it acts along."""

    file: str = _meta("record_path")  # a path, or "fsi:NAME" for a record shipped with fsi
    direction: str = _choice(None, ("x", "y", "z"))  # z is the vertical
    format: str = _choice("auto", ("auto", "at2", "v2", "csv"))  # auto: by the extension
    units: str | None = _meta("units", None)  # g | m/s2 | cm/s2; required for CSV
    column: int | str = _meta("column", 1)  # CSV: acceleration column (index from 0, or name)
    time_column: int | str = _meta("column", 0)  # CSV: the time column
    dt: float | None = _num(None, gt=0.0, unit="s")  # CSV without a time column: the step


@dataclass(frozen=True, kw_only=True)
class Excitation:
    """Base acceleration a_g(t) of the tank, applied in the tank frame (fsi.motion.ground).

    kind "harmonic": a0·sin(2πft + φ) along ``direction``; "record": the ``components`` read
    from files (AT2, V2 or CSV), filtered, baseline-corrected and scaled as stated, or the
    older one-column ``record`` CSV (t [s], a [m/s2]) along ``direction``; "spectrum": one
    Eurocode 8 spectrum-compatible accelerogram per axis of ``directions``, a_g = amplitude.
    """

    kind: str = _choice("none", ("none", "harmonic", "record", "spectrum"))
    amplitude: float = _num(0.0, ge=0.0, unit="m/s2")  # a0; for "spectrum" a_g (ground type A)
    frequency: float = _num(0.0, ge=0.0, unit="Hz")  # resolved from frequency_ratio·f1 if given
    direction: str = _choice("x", ("x", "y", "z"))
    record: Path | None = _meta("path", None)  # CSV: t [s], a [m/s2]
    record_scale: float = _num(1.0, unit="-")  # a plain factor on every recorded component
    phase: float = _num(0.0, unit="rad")
    components: tuple = _meta("components", ())
    baseline_order: int = _num(0, ge=0, le=6, integer=True)  # 0: none; n: t²…tⁿ of the disp.
    filter_low: float | None = _num(None, gt=0.0, unit="Hz")  # Butterworth corners (zero phase)
    filter_high: float | None = _num(None, gt=0.0, unit="Hz")
    filter_order: int = _num(4, ge=1, le=8, integer=True)
    scale_to: str = _choice("none", ("none", "pga", "sa"))
    target_pga: float | None = _num(None, gt=0.0, unit="m/s2")  # or target_pga_g
    target_sa: float | None = _num(None, gt=0.0, unit="m/s2")  # PSA(target_period); target_sa_g
    target_period: float | None = _num(None, gt=0.0, le=10.0, unit="s")
    damping: float = _num(5.0, ge=0.0, lt=100.0, unit="%")  # of the spectra (scaling, target)
    spectrum_type: int = _choice(1, (1, 2))  # EN 1998-1 §3.2.2.2: 1 (M_s > 5.5) or 2
    ground_type: str = _choice("A", ("A", "B", "C", "D", "E"))
    directions: tuple = _meta("strings", ("x",), options=("x", "y", "z"))
    seed: int = _num(0, ge=0, integer=True)
    envelope: str = _choice("trapezoidal", ("trapezoidal", "saragoni_hart"))
    rise_time: float = _num(2.0, gt=0.0, unit="s")
    strong_duration: float = _num(
        10.0, ge=10.0, unit="s", hint="EN 1998-1 §3.2.3.1.2(3): the stationary part >= 10 s"
    )
    decay_time: float = _num(5.0, gt=0.0, unit="s")
    time_step: float = _num(0.01, gt=0.0, le=0.02, unit="s")  # of the generated accelerogram
    fundamental_period: float | None = _num(None, gt=0.0, le=4.0, unit="s")  # T1: band 0.2–2 T1
    period_min: float = _num(0.05, gt=0.0, unit="s")  # the band without T1
    period_max: float = _num(4.0, gt=0.0, le=4.0, unit="s")

    def ground_motion(self):
        """The per-axis accelerograms of a "record" with components or a "spectrum"."""
        from fsi.motion import ground

        return ground.build(self)

    def acceleration_vector(self, t: float) -> tuple[float, float, float]:
        """(a_x, a_y, a_z)(t) of the ground [m/s2] (z up)."""
        if self.kind == "spectrum" or (self.kind == "record" and self.components):
            return self.ground_motion().at(t)
        out = [0.0, 0.0, 0.0]
        out["xyz".index(self.direction)] = self.acceleration(t)
        return out[0], out[1], out[2]

    def acceleration(self, t: float, axis: str | None = None) -> float:
        """a_g(t) along ``axis`` (default ``direction``): a0·sin(2πft + φ), or the record
        linearly interpolated (0 outside it)."""
        axis = axis or self.direction
        if self.kind == "spectrum" or (self.kind == "record" and self.components):
            return self.acceleration_vector(t)["xyz".index(axis)]
        if axis != self.direction:
            return 0.0
        if self.kind == "harmonic":
            return self.amplitude * math.sin(2.0 * math.pi * self.frequency * t + self.phase)
        if self.kind == "record":
            ts, acc = self.samples()
            return float(np.interp(t, ts, acc, left=0.0, right=0.0))
        return 0.0

    @property
    def axes(self) -> tuple[str, ...]:
        """The axes along which the ground moves."""
        if self.kind == "none":
            return ()
        if self.kind == "spectrum":
            return tuple(self.directions)
        if self.kind == "record" and self.components:
            return tuple(c.direction for c in self.components)
        return (self.direction,)

    def samples(self) -> tuple[np.ndarray, np.ndarray]:
        """The record as (t, a·record_scale) arrays, for kernels that interpolate it themselves."""
        ts, acc = read_record(str(self.record))
        return ts, acc * self.record_scale


#: the fields of [excitation] that each kind uses (any other, given, is refused)
EXCITATION_FIELDS = {
    "none": ("kind",),
    "harmonic": ("kind", "amplitude", "frequency", "direction", "phase"),
    "record": (
        "kind", "direction", "record", "record_scale", "components", "baseline_order",
        "filter_low", "filter_high", "filter_order", "scale_to", "target_pga", "target_sa",
        "target_period", "damping",
    ),
    "spectrum": (
        "kind", "amplitude", "directions", "spectrum_type", "ground_type", "damping", "seed",
        "envelope", "rise_time", "strong_duration", "decay_time", "time_step",
        "fundamental_period", "period_min", "period_max",
    ),
}  # fmt: skip


@functools.lru_cache(maxsize=8)
def read_record(path: str) -> tuple[np.ndarray, np.ndarray]:
    data = np.loadtxt(path, delimiter=",", comments="#", ndmin=2)
    if data.shape[1] < 2 or data.shape[0] < 2:
        raise SceneError(f"{path}: an accelerogram needs two columns (t, a) and two rows at least")
    ts, acc = data[:, 0].copy(), data[:, 1].copy()
    bad = np.flatnonzero(~(np.isfinite(ts) & np.isfinite(acc)))
    if bad.size:
        raise SceneError(
            f"{path}: row {bad[0] + 1} of the accelerogram is not a finite number "
            f"(t = {ts[bad[0]]}, a = {acc[bad[0]]}); {bad.size} such row(s)"
        )
    if np.any(np.diff(ts) <= 0):
        raise SceneError(f"{path}: the times of an accelerogram must increase strictly")
    return ts, acc


@dataclass(frozen=True, kw_only=True)
class Material:
    E: float = _num(gt=0.0, unit="Pa")
    nu: float = _num(0.3, ge=0.0, lt=0.5)
    density: float = _num(gt=0.0, unit="kg/m3")
    yield_stress: float | None = _num(None, gt=0.0, unit="Pa")  # σ_y; given: elasto-plastic
    hardening: float = _num(0.0, ge=0.0, unit="Pa")  # A, linear isotropic (paper eq. 22)
    # Hill coefficients of the generalised Huber–Mises yield function (paper eq. 19, see
    # fsi.structure.plasticity): yield stress σ_y/√α1 along e1, σ_y/√α2 along e2,
    # σ_y/√(3 α3) in in-plane shear; α12 couples σ11 σ22; α4, α5 transverse shear 13, 23
    alpha1: float = _num(1.0, gt=0.0)
    alpha2: float = _num(1.0, gt=0.0)
    alpha12: float = _num(1.0)
    alpha3: float = _num(1.0, gt=0.0)
    alpha4: float = _num(1.0, gt=0.0)
    alpha5: float = _num(1.0, gt=0.0)


WALL_SUPPORTS = {"bottom": "clamped", "left": "clamped", "right": "clamped", "top": "free"}
SHELL_EDGES = {e: "simply_supported" for e in ("x0", "x1", "y0", "y1")}
#: the edges each shell kind has (any support; a curved edge's hard one by a penalty)
SHELL_KIND_EDGES = {
    "rectangle": ("x0", "x1", "y0", "y1"),
    "folded": ("x0", "x1", "y0", "y1"),
    "cylinder": ("bottom", "top"),
    "cylindrical_panel": ("bottom", "top", "side0", "side1"),
    "hemisphere": ("equator",),
}
SHELL_EDGES_ALL = ("x0", "x1", "y0", "y1", "bottom", "top", "side0", "side1", "equator")


@dataclass(frozen=True, kw_only=True)
class Wall:
    """A deformable side of the tank (the others stay rigid).

    Its mid-surface lies t/2 outside the tank's inner face, so the wet face is the tank's inner
    face of the scene. Edges of a side wall: bottom, top, left, right (left/right at the lower /
    upper horizontal coordinate); of the bottom (side = "bottom"): left/right at x = 0 / length
    and, in 3D, bottom/top at y = 0 / width.

    On a cylinder tank (tank.shape = "cylinder") the side "wall" is its curved side wall: a
    cylinder shell of mid-surface radius R + t/2 from the base to the tank's top (quadratic
    gmsh cells, about ``elements`` of them, a multiple of 4 around; ``grading`` the top cell's
    height over the bottom one's), edges "bottom" and "top"; its boundary particles bind to the
    nearest point of the mid-surface (fsi.structure.binding). Its side "bottom" is the flat
    circular bottom: a disc of radius R whose mid-surface lies t/2 below the floor (a
    structured O-grid of quadratic cells, about ``elements`` of them; ``grading`` the radial
    size of the innermost ring cell over the rim's), held at its one edge "rim", whose support
    must be given (``supports = { rim = "clamped" }``). Both deformable, they are one folded
    shell sharing the nodes of the ring where they meet (the same thickness, material and cell;
    the ring held by the rim's support, which the wall's "bottom" edge repeats).
    """

    side: str = _choice(None, (*SIDES_3D, CURVED_SIDE))
    thickness: float = _num(gt=0.0, unit="m")
    material: Material = _meta("material")
    elements: int = _num(160, ge=1, integer=True)  # shell elements on this wall (approximate)
    cell: str = _choice("quadrilateral", ("quadrilateral", "triangle"))
    # a cylinder tank's wall: top / bottom cell height (refines the base's bending layer); its
    # bottom: the innermost / the rim's radial cell size (refines the rim)
    grading: float = _num(1.0, ge=1.0, le=100.0)
    mesh_file: Path | None = _meta("path", None)
    supports: dict = _meta("supports", WALL_SUPPORTS, edges=("bottom", "top", "left", "right", RIM))
    # supports at single nodes: [{ position = [x, y, z], u = [...], rotation = ... }, ...]
    point_supports: tuple = _meta("point_supports", ())

    @property
    def mid_offset(self) -> float:
        """t/2: how far the mid-surface lies outside the wet face (the tank's inner face)."""
        return 0.5 * self.thickness


#: the ends of a 2D [[wet_part]] (its mid-line from ``start`` to ``end``)
WET_PART_ENDS = ("start", "end")
#: the edges of a 3D [[wet_part]] (a vertical plate; left/right at the lower/upper horizontal
#: coordinate, as a tank wall's)
WET_PART_EDGES = ("bottom", "top", "left", "right")
WET_PART_FACES = ("both",)


@dataclass(frozen=True, kw_only=True)
class WetPart:
    """A deformable plate or gate standing in the liquid, wet on both faces (fsi.coupling.
    transfer): in a 2D scene a beam whose mid-line runs from ``start`` to ``end`` (x–z plane,
    y = 0), ends "start" and "end"; in a 3D scene a flat shell whose mid-surface is the
    rectangle with the opposite corners ``start`` and ``end``: without ``normal``, the corners
    share exactly one coordinate (their x: a plate normal to x, y: normal to y, z: a
    horizontal plate); with ``normal``, the plate is normal to it (an inclined plate or gate)
    and end − start lies in its plane (to 1e-3 of its length). Edges "bottom", "top",
    "left", "right" along the frame of fsi.fluid.wet_parts.plate_frame: left/right at the
    lower/upper end along e1 = ±z × n (horizontal; x on a horizontal plate), bottom/top at the
    lower/upper end along e2 (up the plate; y on a horizontal plate). Of ``thickness`` t; its
    boundary particles fill the thickness and follow the mid-surface. The ends or edges take
    the support kinds of a wall's edges (unnamed: free); at least one is supported.
    """

    name: str = _meta("str", "gate")
    start: tuple = _meta("vec3", (0.0, 0.0, 0.0))  # m
    end: tuple = _meta("vec3", (0.0, 0.0, 0.0))  # m
    thickness: float = _num(gt=0.0, unit="m")
    material: Material = _meta("material")
    # beam elements along the mid-line (2D); about that many quadrilaterals on the plate (3D)
    elements: int = _num(20, ge=1, integer=True)
    faces: str = _choice("both", WET_PART_FACES)
    supports: dict = _meta("supports", {}, edges=WET_PART_ENDS + WET_PART_EDGES)
    # 3D: the plate's normal n0, its "+" face (default: the axis its corners share, positive)
    normal: tuple | None = _meta("vec3", None)

    @property
    def mid_offset(self) -> float:
        """t/2: the distance of each wet face from the mid-line."""
        return 0.5 * self.thickness


@dataclass(frozen=True, kw_only=True)
class Load:
    """A load on a shell. Pressure acts along the shell normal (see fsi.structure.loads)."""

    kind: str = _choice(None, ("uniform", "hydrostatic", "point", "self_weight"))
    shell: str | None = _meta("str", None)  # name of the shell it acts on (the only one if None)
    pressure: float = _num(0.0, unit="Pa")  # uniform
    density: float = _num(1000.0, gt=0.0, unit="kg/m3")  # hydrostatic: p = ρ g max(level - s, 0)
    gravity: float = _num(9.81, ge=0.0, unit="m/s2")
    level: float = _num(0.0, unit="m")  # hydrostatic: free-surface coordinate along `axis`
    axis: str = _choice("y", ("x", "y", "z"))
    force: float = _num(0.0, unit="N")  # point load, along -normal for force > 0
    position: tuple = _meta("vec3", (0.0, 0.0, 0.0))
    time: str = _choice("constant", ("constant", "step"))


@dataclass(frozen=True, kw_only=True)
class Shell:
    """A plate or shell on its own (FEM only)."""

    name: str = _meta("str", "plate")
    kind: str = _choice(
        "rectangle", ("rectangle", "folded", "mesh", "cylinder", "cylindrical_panel", "hemisphere")
    )
    lx: float = _num(1.0, gt=0.0, unit="m")
    ly: float = _num(1.0, gt=0.0, unit="m")
    # curved kinds (axis z, base z = 0): nx cells around (cylinder: a multiple of 4) or along
    # a meridian (hemisphere), ny cells up the height
    radius: float = _num(1.0, gt=0.0, unit="m")
    height: float = _num(1.0, gt=0.0, unit="m")
    angle: float = _num(90.0, gt=0.0, le=360.0, unit="deg")  # cylindrical_panel opening
    # cylindrical_panel: φ from start_angle to start_angle + angle (default: centred on φ = 0);
    # axis = "x" turns it into a roof along x, φ from the crown (fsi.structure.meshing)
    start_angle: float | None = _num(None, ge=-360.0, le=360.0, unit="deg")
    axis: str = _choice("z", ("z", "x"))
    grading: float = _num(1.0, ge=1.0, le=100.0)  # top / bottom cell height (refines the base)
    bottom: bool = _meta("bool", False)  # cylinder: a flat bottom plate
    roof: bool = _meta("bool", False)  # cylinder: a flat roof plate
    mesh_file: Path | None = _meta("path", None)
    thickness: float = _num(gt=0.0, unit="m")
    material: Material = _meta("material")
    nx: int = _num(16, ge=1, le=2000, integer=True)
    ny: int = _num(16, ge=1, le=2000, integer=True)
    cell: str = _choice("quadrilateral", ("quadrilateral", "triangle"))
    edges: dict = _meta("supports", SHELL_EDGES, edges=SHELL_EDGES_ALL)
    # supports at single nodes: [{ position = [x, y, z], u = [...], rotation = ... }, ...]
    point_supports: tuple = _meta("point_supports", ())
    loads: tuple = _meta("loads", ())


def _coupled_newmark(scene, written: set) -> bool:
    """A scene with a deformable [[wall]] that sets neither Newmark parameter itself."""
    coupled = scene.walls or scene.wet_parts
    return bool(coupled) and not {"newmark_beta", "newmark_gamma"} & written


_DAMPED = (
    "a coupled wall's Newmark step must damp the shell's unresolved high modes (ω Δt ≫ 1), "
    "which the partitioned step feeds back into the fluid otherwise (fsi.coupling.scheme)"
)
_COUPLED_GAMMA = Implied(0.6, _coupled_newmark, _DAMPED)
_COUPLED_BETA = Implied(
    0.3025,
    _coupled_newmark,
    "β = (γ + ½)²/4 with the coupled γ = 0.6 keeps the Newmark step unconditionally stable",
)


@dataclass(frozen=True, kw_only=True)
class StructureNumerics:
    degree: int = _num(2, ge=1, le=3, integer=True)
    geometry: str = _choice("linear", ("linear", "nonlinear"))
    analysis: str = _choice("static", ("static", "modal", "dynamic"))
    modes: int = _num(4, ge=1, le=100, integer=True)
    time_step: float = _num(1.0e-3, gt=0.0, unit="s")
    # average acceleration (γ = ½, β = ¼: no numerical damping) unless the scene is coupled
    newmark_beta: float = _num(0.25, gt=0.0, le=0.5, implied=_COUPLED_BETA)
    newmark_gamma: float = _num(0.5, ge=0.5, le=1.0, implied=_COUPLED_GAMMA)
    rayleigh_alpha: float = _num(0.0, ge=0.0, unit="1/s")
    rayleigh_beta: float = _num(0.0, ge=0.0, unit="s")
    newton_rtol: float = _num(1.0e-8, gt=0.0, lt=1.0)
    newton_atol: float = _num(1.0e-10, gt=0.0)
    newton_max_it: int = _num(25, ge=1, integer=True)
    load_steps: int = _num(10, ge=1, le=100000, integer=True)  # static plastic: λ increments
    thickness_points: int = _num(15, ge=3, le=101, integer=True)  # plastic layers (Lobatto)
    shear_integration: str = _choice("reduced", ("reduced", "full", "mitc"))


@dataclass(frozen=True, kw_only=True)
class Coupling:
    """The partitioned fluid–structure scheme (fsi.coupling.scheme)."""

    # "staggered": one fluid pass per structure step (conventional serial staggering, CSS);
    # "implicit": fixed-point iterations per structure step with Aitken relaxation
    scheme: str = _choice("staggered", SCHEMES)
    tolerance: float = _num(1.0e-4, gt=0.0, lt=1.0)  # implicit: |r| / |Δd| of the interface
    max_iterations: int = _num(20, ge=1, le=200, integer=True)  # implicit: per structure step
    relaxation: float = _num(0.5, gt=0.0, le=1.0)  # implicit: first Aitken factor ω0
    # wall pressure from the fluid (fsi.coupling.transfer): "body_average" the kernel-weighted
    # average of eq. (27) with the body-force gradient, "shepard" the plain average, "mls" the
    # first-order corrected interpolation (it amplifies the particle noise at the wet face)
    pressure: str = _choice("body_average", tuple(PRESSURE_ORDER))
    # the load on the wall: "pressure" (the sampled wet-face pressure, f = −Q·P, eqs. 26–28) or
    # "particle_force" (the fluid's force on the wall particles, applied conservatively)
    load: str = _choice("pressure", LOADS)
    # "hydrostatic": the walls start in their static deflection under the liquid at rest;
    # "undeformed": from rest undeformed, the liquid's weight applied suddenly (free vibration
    # about the static state: the wet frequency)
    initial_state: str = _choice("hydrostatic", INITIAL_STATES)


@dataclass(frozen=True, kw_only=True)
class Probe:
    name: str = _meta("str")
    kind: str = _choice(None, ("elevation", "pressure", "displacement", "force", "moment"))
    position: tuple = _meta("vec3", (0.0, 0.0, 0.0))  # elevation: the gauge is the line at (x, y)
    component: str = _choice("z", ("x", "y", "z", "magnitude"))
    # the shell or wall side of a structural probe; of a force/moment probe on a rigid tank,
    # the tank side (none: the whole tank, i.e. base shear and overturning moment)
    shell: str | None = _meta("str", None)


@dataclass(frozen=True, kw_only=True)
class Output:
    directory: Path | None = _meta("path", None)
    interval: float = _num(0.05, gt=0.0, unit="s")  # snapshot interval
    probe_interval: float = _num(0.0, ge=0.0, unit="s")  # 0: every step
    # full state to OUT/checkpoint every so many minutes of wall time (0: only at a stop)
    checkpoint_interval: float = _num(10.0, ge=0.0, unit="min")


@dataclass(frozen=True, kw_only=True)
class Scene:
    scene: SceneInfo = field(default_factory=SceneInfo)
    tank: Tank | None = None
    fluid: Fluid | None = None
    excitation: Excitation = field(default_factory=Excitation)
    walls: tuple = ()
    obstacles: tuple = ()  # Obstacle
    wet_parts: tuple = ()  # WetPart
    shells: tuple = ()
    structure: StructureNumerics = field(default_factory=StructureNumerics)
    coupling: Coupling = field(default_factory=Coupling)
    probes: tuple = ()
    output: Output = field(default_factory=Output)
    source: Path | None = field(default=None, compare=False)
    derived: Derived = field(default_factory=Derived, compare=False)
    # [excitation] as written (amplitude_g, frequency_ratio kept), so that --set re-resolves it
    written_excitation: dict = field(default_factory=dict, compare=False)
    # the defaults implied by other fields (ImpliedValue: path, value, reason), see Implied
    implied: tuple = field(default=(), compare=False)

    @property
    def name(self) -> str:
        return self.scene.name

    @property
    def dimension(self) -> int:
        return self.scene.dimension

    @property
    def duration(self) -> float:
        return self.scene.duration

    @property
    def has_fluid(self) -> bool:
        return self.tank is not None and self.fluid is not None

    @property
    def has_structure(self) -> bool:
        return bool(self.walls or self.shells or self.wet_parts)

    @property
    def is_coupled(self) -> bool:
        return self.has_fluid and bool(self.walls or self.wet_parts)

    def with_overrides(self, overrides: dict[str, Any]) -> Scene:
        """A new, re-validated scene with dotted keys replaced (`fsi.scene.overrides.apply`)."""
        from .overrides import apply

        return apply(self, overrides)
