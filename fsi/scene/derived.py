"""Values derived from a scene, computed once when it is read and kept on it (``Scene.derived``):
every part (the fluid solver, ``fsi check``, the cost estimate, the divergence guard) reads them
from there, so none recomputes them and they cannot disagree.

The formulas live in `fsi.fluid.scales` (h, c0, B, Δt at rest) and
`fsi.fluid.linear_theory` (f1); this module only applies them to a scene.

Defaults that depend on other fields (:class:`Implied`, declared next to their field in
:mod:`fsi.scene.schema`) are filled in here too, each with a note (:class:`ImpliedValue`) that
``fsi check`` and ``scene.resolved.toml`` print as derived.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from fsi.fluid import scales
from fsi.fluid.linear_theory import cylinder_sloshing_frequency, sloshing_frequency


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
    # first sloshing frequency of linear theory [Hz]: a box's eq. (1), an upright cylinder's
    # (1/2π) √(g ξ1/R tanh(ξ1 H/R)), none for a mesh tank
    f1: float | None = None


def derive(s) -> Derived:
    """The :class:`Derived` values of scene ``s`` (empty without a fluid)."""
    if not s.has_fluid:
        return Derived()
    tank, fluid, num = s.tank, s.fluid, s.fluid.numerics
    dim, dx = s.dimension, num.spacing
    h = scales.smoothing_length(dx, num.h_ratio)
    c0 = scales.sound_speed(num.sound_speed, fluid.gravity, tank.fill_depth)
    n_fluid, n_boundary, f1 = _counts(s, tank, dim, dx, num.boundary_layers, fluid.gravity)
    return Derived(
        h=h,
        c0=c0,
        B=scales.tait_b(c0, fluid.density),
        dt_estimate=scales.dt_at_rest(h, c0, fluid.gravity, num.cfl),
        n_fluid=n_fluid,
        n_boundary=n_boundary,
        mass=fluid.density * dx**dim,
        f1=f1,
    )


def _counts(s, tank, dim, dx, lay, g):
    """(fluid particles, boundary particles, f1) of the tank's shape: lattice counts for a box
    (exact), volumes over dx³ for a cylinder (its rings hold π R² H / dx³ to a particle per
    ring); for a mesh the liquid's volume from a coarse inside test and no f1."""
    H = tank.fill_depth
    if tank.shape == "cylinder":
        R = tank.radius
        n_fluid = round(math.pi * R * R * H / dx**3)
        ro = R + lay * dx
        walls = math.pi * (ro * ro - R * R) * tank.height + math.pi * ro * ro * lay * dx
        return n_fluid, round(walls / dx**3), cylinder_sloshing_frequency(R, H, g)
    if tank.shape == "mesh":
        from fsi.fluid.geometry import tank_shape

        shape = tank_shape(tank, dim, dx)
        lo, hi = shape.bounds()
        axes = [lo[k] + (np.arange(48) + 0.5) * (hi[k] - lo[k]) / 48 for k in range(3)]
        pts = np.column_stack([a.ravel() for a in np.meshgrid(*axes, indexing="ij")])
        cell = float(np.prod((hi - lo) / 48))
        inside = shape.inside(pts)
        wet = inside & (pts[:, 2] < lo[2] + H)
        area = shape.mesh.volume() ** (2.0 / 3.0)  # of the order of the surface's area
        return round(wet.sum() * cell / dx**3), round(6 * area * lay / dx**2), None
    nx, nz = round((tank.column_length or tank.length) / dx), round(H / dx)
    ny = round(tank.width / dx) if dim == 3 else 1
    nzt = round(tank.height / dx)
    if dim == 3:
        n_boundary = (nx + 2 * lay) * (ny + 2 * lay) * (nzt + lay) - nx * ny * nzt
    else:
        n_boundary = (nx + 2 * lay) * (nzt + lay) - nx * nzt
    return nx * ny * nz, n_boundary, sloshing_frequency(tank.length, H, g)


def derived_dict(s) -> dict:
    """The derived values that are defined, as a plain dict (the CSV header, the summary)."""
    return {k: v for k, v in dataclasses.asdict(s.derived).items() if v is not None}


# --------------------------------------------------------------------------------------------
# Defaults that depend on other fields


@dataclass(frozen=True)
class Implied:
    """The declaration of a dependent default: ``value`` where the field is not written and
    ``when(scene, written)`` holds (``written``: the keys given in the field's table)."""

    value: Any
    when: Callable[[Any, set], bool]
    reason: str


class ImpliedValue(NamedTuple):
    """One dependent default as filled in: the dotted path of the field, its value, why."""

    path: str
    value: Any
    reason: str

    def __str__(self) -> str:
        return f"derived: {self.path} = {self.value!r} because {self.reason}"


#: the single-table sections that may declare Implied fields: dotted path -> attribute chain
SECTIONS = {
    "scene": ("scene",),
    "tank": ("tank",),
    "fluid": ("fluid",),
    "fluid.numerics": ("fluid", "numerics"),
    "structure.numerics": ("structure",),
    "coupling": ("coupling",),
    "output": ("output",),
}


def _get(obj, chain):
    for attr in chain:
        obj = None if obj is None else getattr(obj, attr)
    return obj


def _put(obj, chain, value):
    if not chain:
        return value
    inner = _put(getattr(obj, chain[0]), chain[1:], value)
    return dataclasses.replace(obj, **{chain[0]: inner})


def fill_implied(scene, written: dict[str, set]):
    """The scene with its dependent defaults filled in and noted in ``scene.implied``;
    ``written`` maps a section's dotted path to the keys the scene gives in it."""
    notes = []
    for path, chain in SECTIONS.items():
        section = _get(scene, chain)
        if section is None:
            continue
        keys = written.get(path, set())
        changes = {}
        for f in dataclasses.fields(section):
            implied = f.metadata.get("implied")
            if implied is None or f.name in keys or not implied.when(scene, keys):
                continue
            changes[f.name] = implied.value
            notes.append(ImpliedValue(f"{path}.{f.name}", implied.value, implied.reason))
        if changes:
            scene = _put(scene, chain, dataclasses.replace(section, **changes))
    return dataclasses.replace(scene, implied=tuple(notes))
