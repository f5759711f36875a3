"""Scenes: the one description of a run that every entry point (CLI, demos, tests) builds.

A scene is a tree of frozen dataclasses in SI units (m, s, kg, Pa). It is read from TOML by
:func:`load` (or built from a plain dict by :func:`from_dict`), validated once, and carries the
derived values that every part needs (:class:`Derived`). :func:`to_dict` gives back the resolved
scene, every default filled in, so that ``load(write(to_dict(s)))`` is ``s`` again.

TOML layout (each section optional unless the scene needs it)::

    [scene]               name, dimension (2|3), duration
    [tank]                length (x), width (y), height (z), fill_depth, initial_surface, ...
    [fluid]               density, viscosity (kinematic), gravity
    [fluid.numerics]      spacing, h_ratio, kernel, viscosity, alpha, sound_speed, reinit, ...
    [excitation]          kind = "harmonic" (amplitude | amplitude_g, frequency | frequency_ratio),
                          "record" (components = [{file, direction, ...}], filter, baseline,
                          scaling) or "spectrum" (Eurocode 8; fsi.motion)
    [[wall]]              a deformable tank side: side, thickness, material, elements, supports
    [[shell]]             a plate or shell alone: kind, lx, ly, thickness, material, edges
    [[load]]              a load on a shell (shell = its name when there are several)
    [structure.numerics]  degree, geometry, analysis, Newmark β γ, damping, Newton tolerances,
                          load_steps and thickness_points (plastic statics)
    [[probe]]             name, kind (elevation|pressure|displacement|force), position
    [output]              directory, interval, probe_interval, fields

Every error is a :class:`SceneError` whose message names the file, the field, the bad value and
what is allowed; an unknown key gets a "did you mean" hint.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fsi.fluid import scales as fluid_scales
from fsi.fluid.linear_theory import sloshing_frequency

SUPPORTS = ("clamped", "simply_supported", "soft_simply_supported", "free")
SIDES_3D = ("x-", "x+", "y-", "y+", "bottom")
SIDES_2D = ("x-", "x+", "bottom")


_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")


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
):
    meta = {"kind": "int" if integer else "float", "gt": gt, "ge": ge, "le": le, "lt": lt}
    meta.update(unit=unit, hint=hint)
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


@dataclass(frozen=True, kw_only=True)
class Tank:
    """Inner size of a rectangular tank: 0 ≤ x ≤ length, 0 ≤ y ≤ width, 0 ≤ z ≤ height."""

    length: float = _num(gt=0.0, unit="m")  # along x, the excitation direction
    width: float = _num(0.0, ge=0.0, unit="m")  # along y; ignored in 2D
    height: float = _num(gt=0.0, unit="m")
    fill_depth: float = _num(gt=0.0, unit="m")  # still-water depth H
    # "cosine": z = H + initial_amplitude·cos(πx/length), the first sloshing mode at rest
    initial_surface: str = _choice("flat", ("flat", "cosine"))
    initial_amplitude: float = _num(0.0, ge=0.0, unit="m")
    # the liquid fills only 0 ≤ x ≤ column_length (a dam-break column on a dry bed); None: all
    column_length: float | None = _num(None, gt=0.0, unit="m")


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
    energy: bool = _meta("bool", False)  # integrate the energy equation (11)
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
        ts, acc = _read_record(str(self.record))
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
def _read_record(path: str) -> tuple[np.ndarray, np.ndarray]:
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


def _check_material(ctx, m: Material, path: str) -> None:
    """Plastic fields only with a yield stress; a convex Hill surface; α4 = α5 = 1 (the
    transverse shear stays elastic in the shell model, so they could not act)."""
    plastic = ("hardening", "alpha1", "alpha2", "alpha12", "alpha3", "alpha4", "alpha5")
    defaults = {f.name: f.default for f in dataclasses.fields(Material)}
    if m.yield_stress is None:
        for name in plastic:
            if getattr(m, name) != defaults[name]:
                raise ctx.fail(
                    f"{path}.{name}", getattr(m, name), "needs a yield_stress (plastic material)"
                )
        return
    if m.alpha12**2 >= 4 * m.alpha1 * m.alpha2:
        raise ctx.fail(
            f"{path}.alpha12", m.alpha12, "must satisfy α12² < 4 α1 α2 (a convex yield surface)"
        )
    for name in ("alpha4", "alpha5"):
        if getattr(m, name) != 1.0:
            raise ctx.fail(
                f"{path}.{name}",
                getattr(m, name),
                "must be 1: the transverse shear stays elastic in the shell model",
            )


_WALL_SUPPORTS = {"bottom": "clamped", "left": "clamped", "right": "clamped", "top": "free"}
_SHELL_EDGES = {e: "simply_supported" for e in ("x0", "x1", "y0", "y1")}
#: the edges each shell kind has (a curved edge takes clamped, soft_simply_supported, free)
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
    """

    side: str = _choice(None, SIDES_3D)
    thickness: float = _num(gt=0.0, unit="m")
    material: Material = _meta("material")
    elements: int = _num(160, ge=1, integer=True)  # shell elements on this wall (approximate)
    cell: str = _choice("quadrilateral", ("quadrilateral", "triangle"))
    mesh_file: Path | None = _meta("path", None)
    supports: dict = _meta("supports", _WALL_SUPPORTS, edges=("bottom", "top", "left", "right"))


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
    grading: float = _num(1.0, ge=1.0, le=100.0)  # top / bottom cell height (refines the base)
    bottom: bool = _meta("bool", False)  # cylinder: a flat bottom plate
    roof: bool = _meta("bool", False)  # cylinder: a flat roof plate
    mesh_file: Path | None = _meta("path", None)
    thickness: float = _num(gt=0.0, unit="m")
    material: Material = _meta("material")
    nx: int = _num(16, ge=1, le=2000, integer=True)
    ny: int = _num(16, ge=1, le=2000, integer=True)
    cell: str = _choice("quadrilateral", ("quadrilateral", "triangle"))
    edges: dict = _meta("supports", _SHELL_EDGES, edges=SHELL_EDGES_ALL)
    loads: tuple = _meta("loads", ())


@dataclass(frozen=True, kw_only=True)
class StructureNumerics:
    degree: int = _num(2, ge=1, le=3, integer=True)
    geometry: str = _choice("linear", ("linear", "nonlinear"))
    analysis: str = _choice("static", ("static", "modal", "dynamic"))
    modes: int = _num(4, ge=1, le=100, integer=True)
    time_step: float = _num(1.0e-3, gt=0.0, unit="s")
    # average acceleration by default; with [[wall]]s (coupled) γ = 0.6, β = 0.3025
    newmark_beta: float = _num(0.25, gt=0.0, le=0.5)
    newmark_gamma: float = _num(0.5, ge=0.5, le=1.0)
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
    scheme: str = _choice("staggered", ("staggered", "implicit"))
    tolerance: float = _num(1.0e-4, gt=0.0, lt=1.0)  # implicit: |r| / |Δd| of the interface
    max_iterations: int = _num(20, ge=1, le=200, integer=True)  # implicit: per structure step
    relaxation: float = _num(0.5, gt=0.0, le=1.0)  # implicit: first Aitken factor ω0
    # wall pressure from the fluid (fsi.coupling.transfer): "body_average" the kernel-weighted
    # average of eq. (27) with the body-force gradient, "shepard" the plain average, "mls" the
    # first-order corrected interpolation (it amplifies the particle noise at the wet face)
    pressure: str = _choice("body_average", ("body_average", "shepard", "mls"))
    # the load on the wall: "pressure" (the sampled wet-face pressure, f = −Q·P, eqs. 26–28) or
    # "particle_force" (the fluid's force on the wall particles, applied conservatively)
    load: str = _choice("pressure", ("pressure", "particle_force"))
    # "hydrostatic": the walls start in their static deflection under the liquid at rest;
    # "undeformed": from rest undeformed, the liquid's weight applied suddenly (free vibration
    # about the static state: the wet frequency)
    initial_state: str = _choice("hydrostatic", ("hydrostatic", "undeformed"))


@dataclass(frozen=True, kw_only=True)
class Probe:
    name: str = _meta("str")
    kind: str = _choice(None, ("elevation", "pressure", "displacement", "force"))
    position: tuple = _meta("vec3", (0.0, 0.0, 0.0))  # elevation: the gauge is the line at (x, y)
    component: str = _choice("z", ("x", "y", "z", "magnitude"))
    shell: str | None = _meta("str", None)  # shell name or wall side of a displacement probe


@dataclass(frozen=True, kw_only=True)
class Output:
    directory: Path | None = _meta("path", None)
    interval: float = _num(0.05, gt=0.0, unit="s")  # snapshot interval
    probe_interval: float = _num(0.0, ge=0.0, unit="s")  # 0: every step
    # full state to OUT/checkpoint every so many minutes of wall time (0: only at a stop)
    checkpoint_interval: float = _num(10.0, ge=0.0, unit="min")
    fields: tuple = _meta(
        "strings",
        ("position", "velocity", "density", "pressure"),
        options=(
            "position",
            "velocity",
            "density",
            "pressure",
            "displacement",
            "rotation",
            "stress",
        ),
    )


@dataclass(frozen=True, kw_only=True)
class Derived:
    """Values derived once from the scene; printed by ``fsi check``."""

    h: float | None = None  # smoothing length [m]
    c0: float | None = None  # numerical sound speed [m/s]
    B: float | None = None  # Tait constant c0²ρ0/γ [Pa]
    dt_estimate: float | None = None  # 0.3·min(sqrt(h/g), h/c0) [s] at rest
    n_fluid: int | None = None  # fluid particles (lattice count)
    n_boundary: int | None = None  # boundary particles (estimate for the layered walls)
    mass: float | None = None  # particle mass ρ0·dx^dim [kg, or kg/m in 2D]
    f1: float | None = None  # first sloshing frequency of linear theory [Hz]


@dataclass(frozen=True, kw_only=True)
class Scene:
    scene: SceneInfo = field(default_factory=SceneInfo)
    tank: Tank | None = None
    fluid: Fluid | None = None
    excitation: Excitation = field(default_factory=Excitation)
    walls: tuple = ()
    shells: tuple = ()
    structure: StructureNumerics = field(default_factory=StructureNumerics)
    coupling: Coupling = field(default_factory=Coupling)
    probes: tuple = ()
    output: Output = field(default_factory=Output)
    source: Path | None = field(default=None, compare=False)
    derived: Derived = field(default_factory=Derived, compare=False)
    # [excitation] as written (amplitude_g, frequency_ratio kept), so that --set re-resolves it
    written_excitation: dict = field(default_factory=dict, compare=False)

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
        return bool(self.walls or self.shells)

    @property
    def is_coupled(self) -> bool:
        return self.has_fluid and bool(self.walls)

    def with_overrides(self, overrides: dict[str, Any]) -> Scene:
        """A new, re-validated scene with dotted keys replaced: {"fluid.numerics.spacing": 0.01}.

        List sections are addressed by index: ``"probe.0.position"``. The excitation keeps the
        form it was written in (``amplitude_g``, ``frequency_ratio`` are resolved again against
        the new scene); setting one form of a pair replaces the other.
        """
        data = to_dict(self)
        if self.written_excitation:
            data["excitation"] = dict(self.written_excitation)
        for key, value in overrides.items():
            _set_dotted(data, key, value, self.source)
        return from_dict(data, source=self.source)


_PAIRS = {
    "amplitude": "amplitude_g",
    "frequency": "frequency_ratio",
    "target_pga": "target_pga_g",
    "target_sa": "target_sa_g",
}
_PAIRS.update({v: k for k, v in _PAIRS.items()})


def _set_dotted(data: dict, key: str, value: Any, source: Path | None) -> None:
    """data[a][b][0][c] = value for key "a.b.0.c", or a SceneError naming the key."""
    where = f"{source}: " if source else ""
    parts = key.split(".")
    if not all(parts):
        raise SceneError(f"{where}--set {key!r}: empty part in the key")
    node: Any = data
    for depth, part in enumerate(parts):
        here = ".".join(parts[:depth]) or "the scene"
        last = depth == len(parts) - 1
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise SceneError(
                    f"{where}--set {key!r}: {here!r} is a list of {len(node)} table(s): "
                    f"the index {part!r} must be 0 to {len(node) - 1}"
                )
            if last:
                node[int(part)] = value
            else:
                node = node[int(part)]
        elif isinstance(node, dict):
            if last:
                if parts[0] == "excitation" and depth == 1 and part in _PAIRS:
                    node.pop(_PAIRS[part], None)
                node[part] = value
            else:
                node = node.setdefault(part, {})
        else:
            raise SceneError(
                f"{where}--set {key!r}: {here!r} is a value ({node!r}), not a table or a list"
            )


# --------------------------------------------------------------------------------------------
# Derived values


def _derive(s: Scene) -> Derived:
    if not s.has_fluid:
        return Derived()
    tank, fluid, num = s.tank, s.fluid, s.fluid.numerics
    dim, dx = s.dimension, num.spacing
    h = fluid_scales.smoothing_length(dx, num.h_ratio)
    c0 = fluid_scales.sound_speed(num.sound_speed, fluid.gravity, tank.fill_depth)
    nx, nz = round((tank.column_length or tank.length) / dx), round(tank.fill_depth / dx)
    ny = round(tank.width / dx) if dim == 3 else 1
    nzt, lay = round(tank.height / dx), num.boundary_layers
    if dim == 3:
        n_boundary = (nx + 2 * lay) * (ny + 2 * lay) * (nzt + lay) - nx * ny * nzt
    else:
        n_boundary = (nx + 2 * lay) * (nzt + lay) - nx * nzt
    return Derived(
        h=h,
        c0=c0,
        B=fluid_scales.tait_b(c0, fluid.density),
        dt_estimate=fluid_scales.dt_at_rest(h, c0, fluid.gravity, num.cfl),
        n_fluid=nx * ny * nz,
        n_boundary=n_boundary,
        mass=fluid.density * dx**dim,
        f1=sloshing_frequency(tank.length, tank.fill_depth, fluid.gravity),
    )


# --------------------------------------------------------------------------------------------
# Reading


class _Ctx:
    """Where a value came from, for the messages."""

    def __init__(self, source: Path | None):
        self.source = source
        self.base = source.parent if source else Path.cwd()

    def fail(self, path: str, value: Any, allowed: str) -> SceneError:
        where = f"{self.source}: " if self.source else ""
        return SceneError(f"{where}field '{path}' = {value!r}: {allowed}")


def load(path: str | Path) -> Scene:
    """Read, validate and resolve a TOML scene file."""
    path = Path(path)
    if path.is_dir():
        raise SceneError(f"{path}: is a folder, not a scene file (give the .toml file in it)")
    if not path.is_file():
        raise SceneError(f"{path}: scene file not found")
    try:
        data = tomllib.loads(path.read_bytes().decode("utf-8"))
    except UnicodeDecodeError as err:
        raise SceneError(
            f"{path}: not a UTF-8 text file (byte {err.start}: {err.reason}); a scene is TOML "
            "text in UTF-8"
        ) from None
    except tomllib.TOMLDecodeError as err:
        raise SceneError(f"{path}: not valid TOML: {err}") from None
    except OSError as err:
        raise SceneError(f"{path}: cannot read it ({err.strerror})") from None
    return from_dict(data, source=path.resolve())


_TOP = {
    "scene": "scene",
    "tank": "tank",
    "fluid": "fluid",
    "excitation": "excitation",
    "wall": "walls",
    "shell": "shells",
    "load": None,
    "structure": "structure",
    "coupling": "coupling",
    "probe": "probes",
    "output": "output",
}


def from_dict(data: dict, source: Path | None = None) -> Scene:
    """Build and validate a scene from the TOML structure (a dict of sections)."""
    ctx = _Ctx(Path(source) if source else None)
    _check_keys(ctx, data, _TOP, "")
    info = _build(ctx, SceneInfo, data.get("scene", {}), "scene")
    tank = _build(ctx, Tank, data["tank"], "tank") if "tank" in data else None
    fluid = None
    if "fluid" in data:
        fdata = dict(_table(ctx, data["fluid"], "fluid"))
        numerics = fdata.pop("numerics", None)
        fluid = _build(ctx, Fluid, fdata, "fluid")
        if numerics is None:
            raise ctx.fail(
                "fluid.numerics", None, "a [fluid.numerics] table with spacing is required"
            )
        num = _build(ctx, FluidNumerics, numerics, "fluid.numerics")
        need = math.ceil(2.0 * num.h_ratio - 1e-9)
        if num.wall == "mdbc" and num.boundary_layers < need:
            raise ctx.fail(
                "fluid.numerics.boundary_layers", num.boundary_layers,
                f"wall = 'mdbc' needs the boundary layers to cover the kernel support 2h: at "
                f"least ceil(2·h_ratio) = {need} for h_ratio = {num.h_ratio}",
            )  # fmt: skip
        fluid = dataclasses.replace(fluid, numerics=num)
    walls = tuple(
        _build(ctx, Wall, w, f"wall[{i}]") for i, w in enumerate(_array(ctx, data, "wall"))
    )
    shells = [
        _build(ctx, Shell, s, f"shell[{i}]") for i, s in enumerate(_array(ctx, data, "shell"))
    ]
    shells = _attach_loads(ctx, shells, _array(ctx, data, "load"))
    sdata = _table(ctx, data.get("structure", {}), "structure")
    _check_keys(ctx, sdata, {"numerics": 1}, "structure")
    structure = _build(ctx, StructureNumerics, sdata.get("numerics", {}), "structure.numerics")
    if data.get("wall") and not {"newmark_gamma", "newmark_beta"} & set(sdata.get("numerics", {})):
        # a coupled wall needs numerical damping of its unresolved modes (fsi.coupling.scheme)
        structure = dataclasses.replace(structure, newmark_gamma=0.6, newmark_beta=0.3025)
    coupling = _build(ctx, Coupling, data.get("coupling", {}), "coupling")
    probes = tuple(
        _build(ctx, Probe, p, f"probe[{i}]") for i, p in enumerate(_array(ctx, data, "probe"))
    )
    output = _build(ctx, Output, data.get("output", {}), "output")
    scene = Scene(
        scene=info,
        tank=tank,
        fluid=fluid,
        walls=walls,
        shells=tuple(shells),
        structure=structure,
        coupling=coupling,
        probes=probes,
        output=output,
        source=ctx.source,
    )
    _check_scene(ctx, scene)
    derived = _derive(scene)
    written = data.get("excitation", {})
    excitation = _build_excitation(ctx, written, derived, scene)
    return dataclasses.replace(
        scene, excitation=excitation, derived=derived, written_excitation=dict(written)
    )


def _attach_loads(ctx: _Ctx, shells: list[Shell], loads: list[dict]) -> list[Shell]:
    built = [_build(ctx, Load, ld, f"load[{i}]") for i, ld in enumerate(loads)]
    names = [s.name for s in shells]
    if len(set(names)) != len(names):
        raise ctx.fail("shell.name", names, "each [[shell]] needs a distinct name")
    per_shell: dict[str, list[Load]] = {n: [] for n in names}
    for i, ld in enumerate(built):
        target = ld.shell
        if target is None:
            if len(shells) != 1:
                raise ctx.fail(
                    f"load[{i}].shell", None, f"name the shell it acts on, one of {names}"
                )
            target = names[0]
        if target not in per_shell:
            raise ctx.fail(f"load[{i}].shell", target, f"must be the name of a shell: {names}")
        per_shell[target].append(dataclasses.replace(ld, shell=target))
    return [dataclasses.replace(s, loads=tuple(per_shell[s.name])) for s in shells]


def _build_excitation(ctx: _Ctx, table: Any, derived: Derived, scene: Scene) -> Excitation:
    table = dict(_table(ctx, table, "excitation"))
    if "amplitude_g" in table:
        if "amplitude" in table:
            raise ctx.fail(
                "excitation.amplitude_g",
                table["amplitude_g"],
                "give amplitude or amplitude_g, not both",
            )
        g = scene.fluid.gravity if scene.fluid else 9.81
        a_g = _as_float(ctx, table.pop("amplitude_g"), "excitation.amplitude_g")
        if a_g < 0 or (a_g == 0 and table.get("kind") == "harmonic"):
            raise ctx.fail("excitation.amplitude_g", a_g, "must be > 0 (in units of g)")
        if g <= 0:
            raise ctx.fail(
                "excitation.amplitude_g", a_g, "needs fluid.gravity > 0: give amplitude in m/s2"
            )
        table["amplitude"] = a_g * g
    if "frequency_ratio" in table:
        ratio = _as_float(ctx, table.pop("frequency_ratio"), "excitation.frequency_ratio")
        if "frequency" in table:
            raise ctx.fail(
                "excitation.frequency_ratio", ratio, "give frequency or frequency_ratio, not both"
            )
        if ratio <= 0:
            raise ctx.fail(
                "excitation.frequency_ratio",
                ratio,
                "must be > 0 (ratio to the first sloshing mode)",
            )
        if derived.f1 is None:
            raise ctx.fail(
                "excitation.frequency_ratio", ratio, "needs a [tank] and [fluid] to define f1"
            )
        f = ratio * derived.f1
        if not (math.isfinite(f) and f > 0):
            t = scene.tank
            raise ctx.fail(
                "excitation.frequency_ratio",
                ratio,
                f"the first sloshing frequency f1 = {derived.f1:g} Hz of this tank (fluid.gravity"
                f" = {scene.fluid.gravity:g} m/s2, tank.length = {t.length:g} m, tank.fill_depth"
                f" = {t.fill_depth:g} m) gives no frequency: give excitation.frequency in Hz",
            )
        table["frequency"] = f
    _in_g(ctx, table, scene, "target_pga")
    _in_g(ctx, table, scene, "target_sa")
    kind = table.get("kind", "none")
    exc = _build(ctx, Excitation, table, "excitation")
    _unused_excitation_fields(ctx, table, exc)
    if exc.kind == "harmonic":
        if exc.frequency <= 0:
            raise ctx.fail(
                "excitation.frequency", exc.frequency, "must be > 0 Hz for a harmonic excitation"
            )
        if exc.amplitude <= 0:
            raise ctx.fail(
                "excitation.amplitude", exc.amplitude, "must be > 0 m/s2 for a harmonic excitation"
            )
    if exc.kind == "record" and not exc.components:
        if exc.record is None:
            raise ctx.fail(
                "excitation.components", None,
                "kind = 'record' needs components = [{file = ..., direction = ...}, ...] (or "
                "the one-column CSV record = 't, a' in m/s2)",
            )  # fmt: skip
        if not exc.record.is_file():
            raise ctx.fail("excitation.record", str(exc.record), "file not found")
        try:
            _read_record(str(exc.record))
        except (ValueError, SceneError) as err:
            raise ctx.fail(
                "excitation.record", str(exc.record), f"unreadable accelerogram: {err}"
            ) from None
    if exc.kind != "none" and not scene.has_fluid and scene.structure.analysis != "dynamic":
        raise ctx.fail(
            "excitation.kind", exc.kind,
            f"a {scene.structure.analysis} analysis takes no ground motion: give kind = 'none' "
            "or structure.numerics.analysis = 'dynamic'",
        )  # fmt: skip
    plane = ("x", "z") if scene.dimension == 2 else ("x", "y", "z")
    if kind == "record" and exc.components:
        if exc.record is not None:
            raise ctx.fail("excitation.record", str(exc.record), "give record or components")
        if "direction" in table:
            raise ctx.fail(
                "excitation.direction", table["direction"],
                "components carry their own direction: give it in each component",
            )  # fmt: skip
        for i, c in enumerate(exc.components):
            _check_component(ctx, i, c, plane)
        axes = [c.direction for c in exc.components]
        if len(set(axes)) != len(axes):
            raise ctx.fail("excitation.components", axes, "each direction can be given once")
    if exc.kind == "record":
        _check_processing(ctx, exc)
    if exc.kind == "spectrum":
        _check_spectrum(ctx, exc, plane)
    if exc.kind in ("harmonic", "record") and not exc.components and exc.direction not in plane:
        raise ctx.fail(
            "excitation.direction", exc.direction, f"a {scene.dimension}D scene has the axes "
            f"{list(plane)}" + (" (the x-z plane)" if scene.dimension == 2 else ""),
        )  # fmt: skip
    if exc.kind == "spectrum" or exc.components:
        from fsi.motion import ground

        try:
            ground.build(exc)
        except ground.MotionError as err:
            raise ctx.fail(err.field, err.value, str(err)) from None
    return exc


def _in_g(ctx: _Ctx, table: dict, scene: Scene, name: str) -> None:
    """``NAME_g`` in units of g → ``NAME`` in m/s2, with the g of ``amplitude_g`` (the scene's
    fluid.gravity, 9.81 m/s2 without a fluid)."""
    if f"{name}_g" not in table:
        return
    if name in table:
        raise ctx.fail(f"excitation.{name}_g", table[f"{name}_g"], f"give {name} or {name}_g")
    value = _as_float(ctx, table.pop(f"{name}_g"), f"excitation.{name}_g")
    if value <= 0:
        raise ctx.fail(f"excitation.{name}_g", value, "must be > 0 (in units of g)")
    table[name] = value * (scene.fluid.gravity if scene.fluid else 9.81)


def _unused_excitation_fields(ctx: _Ctx, table: dict, exc: Excitation) -> None:
    """A field given that the kind does not use is refused (a default value is let pass, so
    that a resolved scene of an older version still reads)."""
    used = EXCITATION_FIELDS[exc.kind]
    defaults = Excitation()
    for key in table:
        if key in used or getattr(exc, key) == getattr(defaults, key):
            continue
        users = [k for k, keys in EXCITATION_FIELDS.items() if key in keys]
        raise ctx.fail(
            f"excitation.{key}", table[key],
            f"is not used by kind = {exc.kind!r} (it belongs to kind {' or '.join(users)})",
        )  # fmt: skip


def _check_component(ctx: _Ctx, i: int, c: RecordComponent, plane: tuple) -> None:
    from fsi.motion import records

    where = f"excitation.components[{i}]"
    if c.direction not in plane:
        raise ctx.fail(
            f"{where}.direction", c.direction, f"this scene's axes are {list(plane)} (z is up)"
        )
    path = records.resolve(c.file)
    if not path.is_file():
        extra = f"; shipped with fsi: {records.packaged()}" if c.file.startswith("fsi:") else ""
        raise ctx.fail(f"{where}.file", c.file, "file not found" + extra)
    fmt = records.format_of(path, c.format)
    if fmt == "csv" and c.units is None:
        raise ctx.fail(f"{where}.units", None, f"a CSV file needs its units: {list(records.UNITS)}")
    if fmt != "csv":
        for key in ("column", "time_column", "dt"):
            if getattr(c, key) != getattr(RecordComponent(file="", direction="x"), key):
                raise ctx.fail(f"{where}.{key}", getattr(c, key), f"is for CSV files, not {fmt}")


def _check_processing(ctx: _Ctx, exc: Excitation) -> None:
    if exc.baseline_order == 1:
        raise ctx.fail(
            "excitation.baseline_order", 1,
            "must be 0 (none) or 2 to 6: the polynomial t^2 ... t^n fitted to the displacement",
        )  # fmt: skip
    lo, hi = exc.filter_low, exc.filter_high
    if lo is not None and hi is not None and lo >= hi:
        raise ctx.fail("excitation.filter_low", lo, f"must be below filter_high = {hi} Hz")
    if exc.scale_to == "pga" and exc.target_pga is None:
        raise ctx.fail("excitation.target_pga", None, "scale_to = 'pga' needs target_pga (m/s2) "
                       "or target_pga_g")  # fmt: skip
    if exc.scale_to == "sa" and (exc.target_sa is None or exc.target_period is None):
        raise ctx.fail(
            "excitation.target_sa", exc.target_sa,
            "scale_to = 'sa' needs target_sa (m/s2, or target_sa_g) and target_period (s)",
        )  # fmt: skip
    for key in ("target_pga", "target_sa", "target_period"):
        needs = {"target_pga": ("pga",), "target_sa": ("sa",), "target_period": ("sa",)}[key]
        if getattr(exc, key) is not None and exc.scale_to not in needs:
            raise ctx.fail(f"excitation.{key}", getattr(exc, key), f"needs scale_to = {needs[0]!r}")
    if (
        exc.record is not None
        and exc.scale_to != "none"
        or (exc.record is not None and (lo or hi or exc.baseline_order))
    ):
        raise ctx.fail(
            "excitation.record", str(exc.record),
            "the one-column record takes no processing: give it as components = [{file = ..., "
            "direction = ..., units = 'm/s2'}] to filter, correct or scale it",
        )  # fmt: skip


def _check_spectrum(ctx: _Ctx, exc: Excitation, plane: tuple) -> None:
    if exc.amplitude <= 0:
        raise ctx.fail(
            "excitation.amplitude", exc.amplitude,
            "the design ground acceleration a_g (EN 1998-1 §3.2.1) must be > 0 m/s2 (or give "
            "amplitude_g)",
        )  # fmt: skip
    bad = [d for d in exc.directions if d not in plane]
    if bad or not exc.directions or len(set(exc.directions)) != len(exc.directions):
        raise ctx.fail(
            "excitation.directions", list(exc.directions),
            f"distinct axes of this scene, {list(plane)} (z: the vertical spectrum)",
        )  # fmt: skip
    if exc.fundamental_period is not None and (exc.period_min, exc.period_max) != (0.05, 4.0):
        raise ctx.fail(
            "excitation.fundamental_period", exc.fundamental_period,
            "give fundamental_period (band 0.2–2 T1) or period_min/period_max, not both",
        )  # fmt: skip
    if exc.period_min >= exc.period_max:
        raise ctx.fail(
            "excitation.period_min", exc.period_min, f"must be below period_max = {exc.period_max}"
        )
    if exc.period_min < 4 * exc.time_step:
        raise ctx.fail(
            "excitation.period_min", exc.period_min,
            f"must be >= 4 time_step = {4 * exc.time_step:g} s to be resolved by the samples",
        )  # fmt: skip


def _check_shell(ctx: _Ctx, i: int, sh: Shell, structure: StructureNumerics) -> None:
    """Edges named for the shell's kind; curved edges take no hard simple support."""
    allowed = SHELL_KIND_EDGES.get(sh.kind)
    if allowed is None:  # a mesh file: its physical groups are checked when it is read
        return
    curved = sh.kind in ("cylinder", "cylindrical_panel", "hemisphere")
    for edge, cond in sh.edges.items():
        if edge in _SHELL_EDGES and cond == _SHELL_EDGES[edge] and edge not in allowed:
            continue  # the default of the flat kinds, not given by the user
        if edge not in allowed:
            raise ctx.fail(f"shell[{i}].edges.{edge}", cond, f"a {sh.kind} has the edges {allowed}")
        if curved and cond == "simply_supported":
            raise ctx.fail(
                f"shell[{i}].edges.{edge}",
                cond,
                "a curved edge takes 'clamped', 'soft_simply_supported' or 'free'",
            )
    if sh.kind == "cylinder" and sh.nx % 4:
        raise ctx.fail(f"shell[{i}].nx", sh.nx, "a cylinder needs a multiple of 4 cells around")


def _check_scene(ctx: _Ctx, s: Scene) -> None:
    """Checks that involve several fields."""
    for i, sh in enumerate(s.shells):
        _check_shell(ctx, i, sh, s.structure)
    if s.structure.geometry == "nonlinear" and s.structure.shear_integration == "mitc":
        raise ctx.fail(
            "structure.numerics.shear_integration",
            "mitc",
            "geometry = 'nonlinear' needs 'reduced' or 'full' (no large-rotation MITC)",
        )
    if s.fluid is not None and s.tank is None:
        raise ctx.fail("tank", None, "a [tank] is required when [fluid] is given")
    if s.tank is not None and s.fluid is None:
        raise ctx.fail(
            "fluid", None, "a [fluid] with [fluid.numerics] is required when [tank] is given"
        )
    if not s.has_fluid and not s.shells:
        raise ctx.fail(
            "scene", s.name, "nothing to compute: give a [tank] with [fluid], or a [[shell]]"
        )
    if s.walls and not s.has_fluid:
        raise ctx.fail(
            "wall", [w.side for w in s.walls], "a deformable [[wall]] needs a [tank] and [fluid]"
        )
    if s.fluid is not None and s.fluid.gravity <= 0 and s.fluid.numerics.sound_speed == "auto":
        raise ctx.fail(
            "fluid.gravity",
            s.fluid.gravity,
            "must be > 0 m/s2 with fluid.numerics.sound_speed = 'auto' (c0 = 10 sqrt(g H)); "
            "for a liquid without gravity give the sound speed in m/s",
        )
    if s.tank is not None:
        t, dim = s.tank, s.dimension
        if dim == 3 and t.width <= 0:
            raise ctx.fail("tank.width", t.width, "must be > 0 m in a 3D scene")
        if t.fill_depth >= t.height:
            raise ctx.fail(
                "tank.fill_depth", t.fill_depth, f"must be below the tank height {t.height} m"
            )
        if t.fill_depth + t.initial_amplitude >= t.height:
            raise ctx.fail(
                "tank.initial_amplitude",
                t.initial_amplitude,
                "the wave crest must stay below the tank top",
            )
        if t.initial_surface == "cosine" and t.initial_amplitude <= 0:
            raise ctx.fail(
                "tank.initial_amplitude", t.initial_amplitude, "must be > 0 m for a cosine surface"
            )
        if t.column_length is not None and t.column_length > t.length:
            raise ctx.fail(
                "tank.column_length", t.column_length, f"must be <= the tank length {t.length} m"
            )
        dx = s.fluid.numerics.spacing
        liquid_length = t.column_length or t.length
        smallest = min(liquid_length, t.fill_depth, *([t.width] if dim == 3 else []))
        if dx > smallest / 4:
            raise ctx.fail(
                "fluid.numerics.spacing",
                dx,
                f"must be at most a quarter of the smallest liquid dimension ({smallest} m): "
                f"<= {smallest / 4:g} m",
            )
        sides = SIDES_3D if dim == 3 else SIDES_2D
        seen = set()
        for i, w in enumerate(s.walls):
            if w.side not in sides:
                raise ctx.fail(
                    f"wall[{i}].side", w.side, f"a {dim}D tank has the sides {list(sides)}"
                )
            if w.side in seen:
                raise ctx.fail(f"wall[{i}].side", w.side, "each side can be deformable once")
            seen.add(w.side)
    plastic = [o for o in (*s.shells, *s.walls) if o.material.yield_stress is not None]
    if plastic and s.structure.analysis == "modal":
        raise ctx.fail(
            "structure.numerics.analysis",
            s.structure.analysis,
            "natural modes are elastic: a plastic material (yield_stress) needs 'static' or "
            "'dynamic'",
        )
    for path, obj in [(f"shell[{i}]", sh) for i, sh in enumerate(s.shells)] + [
        (f"wall[{i}]", w) for i, w in enumerate(s.walls)
    ]:
        if getattr(obj, "kind", None) == "mesh" and obj.mesh_file is None:
            raise ctx.fail(
                f"{path}.mesh_file", None, "a gmsh .msh file is required for kind 'mesh'"
            )
        if obj.mesh_file is not None and not obj.mesh_file.is_file():
            raise ctx.fail(f"{path}.mesh_file", str(obj.mesh_file), "file not found")
    for i, p in enumerate(s.probes):
        _check_probe(ctx, s, i, p)
    names = [p.name for p in s.probes]
    if len(set(names)) != len(names):
        raise ctx.fail("probe.name", names, "probe names must be distinct")


def _check_probe(ctx: _Ctx, s: Scene, i: int, p: Probe) -> None:
    x, y, z = p.position
    if p.kind in ("elevation", "pressure"):
        if s.tank is None:
            raise ctx.fail(f"probe[{i}].kind", p.kind, "a fluid probe needs a [tank]")
        t = s.tank
        inside = 0 <= x <= t.length and (s.dimension == 2 or 0 <= y <= t.width)
        if p.kind == "pressure":
            inside = inside and 0 <= z <= t.height
        if not inside:
            box = f"[0, {t.length}] x [0, {t.width}] x [0, {t.height}] m"
            raise ctx.fail(f"probe[{i}].position", list(p.position), f"outside the tank {box}")
        return
    targets = [sh.name for sh in s.shells] + [w.side for w in s.walls]
    if not targets:
        raise ctx.fail(
            f"probe[{i}].kind", p.kind, "a structural probe needs a [[shell]] or a [[wall]]"
        )
    target = p.shell if p.shell is not None else (targets[0] if len(targets) == 1 else None)
    if target not in targets:
        raise ctx.fail(f"probe[{i}].shell", p.shell, f"must name one of {targets}")
    shell = next((sh for sh in s.shells if sh.name == target), None)
    if shell is not None and shell.kind == "rectangle":
        if not (0 <= x <= shell.lx and 0 <= y <= shell.ly):
            raise ctx.fail(
                f"probe[{i}].position",
                list(p.position),
                f"outside the plate [0, {shell.lx}] x [0, {shell.ly}] m",
            )


# --------------------------------------------------------------------------------------------
# Generic, metadata-driven building of one section


def _table(ctx: _Ctx, value: Any, path: str) -> dict:
    if not isinstance(value, dict):
        raise ctx.fail(path, value, "must be a table")
    return value


def _array(ctx: _Ctx, data: dict, key: str) -> list[dict]:
    value = data.get(key, [])
    if isinstance(value, dict):
        value = [value]
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise ctx.fail(key, value, f"must be an array of tables ([[{key}]])")
    return value


def _check_keys(ctx: _Ctx, table: dict, allowed, path: str) -> None:
    for key in table:
        if key not in allowed:
            hint = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.6)
            where = f"{path}.{key}" if path else key
            msg = (
                f"unknown key; did you mean '{hint[0]}'?"
                if hint
                else f"unknown key; allowed: {sorted(allowed)}"
            )
            raise ctx.fail(where, table[key], msg)


def _build(ctx: _Ctx, cls, table: Any, path: str):
    table = _table(ctx, table, path)
    fields = {
        f.name: f for f in dataclasses.fields(cls) if f.init and f.name not in ("loads", "numerics")
    }
    _check_keys(ctx, table, fields, path)
    kwargs = {}
    for name, f in fields.items():
        fpath = f"{path}.{name}"
        if name in table:
            kwargs[name] = _convert(ctx, f.metadata, table[name], fpath)
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise ctx.fail(fpath, None, "is required" + _range_text(f.metadata))
        elif f.metadata.get("kind") == "choice" and f.default is None:
            raise ctx.fail(fpath, None, f"is required: one of {list(f.metadata['options'])}")
        elif f.metadata.get("kind") == "str" and f.default is dataclasses.MISSING:
            raise ctx.fail(fpath, None, "is required")
    return cls(**kwargs)


def _bounds(meta) -> str:
    """'> 0 and <= 3 m': the allowed range of a numeric field, for the messages."""
    ops = (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<="))
    parts = [f"{op} {meta[key]}" for key, op in ops if meta.get(key) is not None]
    unit = f" {meta['unit']}" if meta.get("unit") else ""
    return " and ".join(parts) + unit if parts else unit.strip()


def _range_text(meta) -> str:
    bounds = _bounds(meta)
    return f" ({bounds})" if bounds else ""


def _as_float(ctx: _Ctx, value: Any, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ctx.fail(path, value, "must be a number")
    if not math.isfinite(value):
        raise ctx.fail(path, value, "must be finite")
    return float(value)


# ---- conversion of one field, by the ``kind`` of its declaration (_meta) ------------------------
def _number(ctx: _Ctx, meta, value: Any, path: str):
    if value is None:
        return None
    if meta["kind"] == "int" and (isinstance(value, bool) or not isinstance(value, int)):
        raise ctx.fail(path, value, "must be an integer" + _range_text(meta))
    number = _as_float(ctx, value, path)
    for key, ok in (
        ("gt", lambda b: number > b),
        ("ge", lambda b: number >= b),
        ("lt", lambda b: number < b),
        ("le", lambda b: number <= b),
    ):
        if meta.get(key) is not None and not ok(meta[key]):
            hint = f" ({meta['hint']})" if meta.get("hint") else ""
            raise ctx.fail(path, value, f"must be {_bounds(meta)}{hint}")
    return int(value) if meta["kind"] == "int" else number


def _one_of(ctx: _Ctx, value: Any, options, path: str):
    if value not in options:
        hint = difflib.get_close_matches(str(value), [str(o) for o in options], n=1)
        extra = f"; did you mean {hint[0]!r}?" if hint else ""
        raise ctx.fail(path, value, f"must be one of {list(options)}{extra}")
    return value


def _string(ctx: _Ctx, meta, value: Any, path: str):
    if not isinstance(value, str) or not value:
        raise ctx.fail(path, value, "must be a non-empty string")
    return value


def _name(ctx: _Ctx, meta, value: Any, path: str):
    if not isinstance(value, str) or not _NAME.fullmatch(value):
        raise ctx.fail(
            path,
            value,
            "must be a plain word of letters, digits, '_', '-' and '.', starting with a "
            "letter or digit, at most 64 characters (it names the folder runs/NAME)",
        )
    return value


def _boolean(ctx: _Ctx, meta, value: Any, path: str):
    if not isinstance(value, bool):
        raise ctx.fail(path, value, "must be true or false")
    return value


def _file_path(ctx: _Ctx, meta, value: Any, path: str):
    if not isinstance(value, str) or not value:
        raise ctx.fail(path, value, "must be a file path (string)")
    p = Path(value)
    return p if p.is_absolute() else (ctx.base / p).resolve()


def _vec3(ctx: _Ctx, meta, value: Any, path: str):
    if not isinstance(value, list) or len(value) not in (2, 3):
        raise ctx.fail(path, value, "must be a list [x, y, z] (or [x, y]) in m")
    vec = [_as_float(ctx, v, f"{path}[{j}]") for j, v in enumerate(value)]
    return tuple(vec + [0.0] * (3 - len(vec)))


def _sound_speed_value(ctx: _Ctx, meta, value: Any, path: str):
    if value == "auto":
        return value
    number = _as_float(ctx, value, path) if not isinstance(value, str) else None
    if number is None or number <= 0:
        raise ctx.fail(path, value, "must be 'auto' (c0 = 10 sqrt(g H)) or a number > 0 m/s")
    return number


def _material(ctx: _Ctx, meta, value: Any, path: str):
    mat = _build(ctx, Material, value, path)
    _check_material(ctx, mat, path)
    return mat


def _supports(ctx: _Ctx, meta, value: Any, path: str):
    table = _table(ctx, value, path)
    edges = meta["edges"]
    _check_keys(ctx, table, edges, path)
    for edge, cond in table.items():
        _one_of(ctx, cond, SUPPORTS, f"{path}.{edge}")
    default = _WALL_SUPPORTS if "left" in edges else _SHELL_EDGES
    return {**default, **table}


def _strings(ctx: _Ctx, meta, value: Any, path: str):
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ctx.fail(path, value, "must be a list of strings")
    bad = [v for v in value if v not in meta["options"]]
    if bad:
        raise ctx.fail(path, bad, f"allowed: {list(meta['options'])}")
    return tuple(value)


def _record_path(ctx: _Ctx, meta, value: Any, path: str):
    """A record file: "fsi:NAME" (shipped with fsi) as written, else an absolute path."""
    from fsi.motion import records

    if not isinstance(value, str) or not value:
        raise ctx.fail(path, value, "must be a file path (string) or 'fsi:NAME'")
    if value.startswith(records.PACKAGED):
        return value
    p = Path(value)
    return str(p if p.is_absolute() else (ctx.base / p).resolve())


def _column(ctx: _Ctx, meta, value: Any, path: str):
    if isinstance(value, bool) or not isinstance(value, int | str) or value == "":
        raise ctx.fail(path, value, "must be a column index (from 0) or a header name")
    if isinstance(value, int) and value < 0:
        raise ctx.fail(path, value, "must be >= 0 (the first column is 0)")
    return value


def _units(ctx: _Ctx, meta, value: Any, path: str):
    from fsi.motion import records

    return _one_of(ctx, value, tuple(records.UNITS), path)


def _components(ctx: _Ctx, meta, value: Any, path: str):
    if isinstance(value, dict):
        value = [value]
    if not isinstance(value, list | tuple) or not value:
        raise ctx.fail(path, value, "must be a list of tables {file = ..., direction = ...}")
    return tuple(_build(ctx, RecordComponent, c, f"{path}[{i}]") for i, c in enumerate(value))


#: kind of a field's declaration -> its conversion (value checked, normalised, or a ctx.fail)
_CONVERSIONS = {
    "float": _number,
    "int": _number,
    "choice": lambda ctx, meta, value, path: _one_of(ctx, value, meta["options"], path),
    "str": _string,
    "name": _name,
    "bool": _boolean,
    "path": _file_path,
    "vec3": _vec3,
    "sound_speed": _sound_speed_value,
    "material": _material,
    "supports": _supports,
    "strings": _strings,
    "record_path": _record_path,
    "column": _column,
    "units": _units,
    "components": _components,
}


def _convert(ctx: _Ctx, meta, value: Any, path: str):
    return _CONVERSIONS[meta["kind"]](ctx, meta, value, path)


# --------------------------------------------------------------------------------------------
# Back to a plain structure (what scene.resolved.toml holds)


def _plain(obj: Any) -> Any:
    if dataclasses.is_dataclass(obj):
        out = {}
        for f in dataclasses.fields(obj):
            if f.compare is False or f.name == "loads":
                continue
            value = _plain(getattr(obj, f.name))
            if value is not None:
                out[f.name] = value
        return out
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, tuple | list):
        return [_plain(v) for v in obj]
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items()}
    return obj


def _excitation_plain(exc: Excitation) -> dict:
    """[excitation] with the fields of its kind only (a record of components: theirs)."""
    used = set(EXCITATION_FIELDS[exc.kind])
    if exc.components:
        used -= {"direction", "record"}
    elif exc.kind == "record":  # the one-file record takes no processing
        used -= {"components", "baseline_order", "filter_low", "filter_high", "filter_order",
                 "scale_to", "target_pga", "target_sa", "target_period"}  # fmt: skip
    return {k: v for k, v in _plain(exc).items() if k in used}


def to_dict(s: Scene) -> dict:
    """The resolved scene as TOML-ready data: every default filled in, frequency in Hz."""
    data: dict[str, Any] = {"scene": _plain(s.scene)}
    if s.tank is not None:
        data["tank"] = _plain(s.tank)
    if s.fluid is not None:
        data["fluid"] = _plain(s.fluid)
    data["excitation"] = _excitation_plain(s.excitation)
    if s.walls:
        data["wall"] = _plain(s.walls)
    if s.shells:
        data["shell"] = _plain(s.shells)
        loads = [_plain(ld) for sh in s.shells for ld in sh.loads]
        if loads:
            data["load"] = loads
    data["structure"] = {"numerics": _plain(s.structure)}
    if s.is_coupled:
        data["coupling"] = _plain(s.coupling)
    if s.probes:
        data["probe"] = _plain(s.probes)
    data["output"] = _plain(s.output)
    return data


def derived_dict(s: Scene) -> dict:
    return {k: v for k, v in dataclasses.asdict(s.derived).items() if v is not None}
