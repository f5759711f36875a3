"""Validation: every field checked against its declaration (:mod:`fsi.scene.schema`: kind,
range, choices, unit) as it is read, then the checks that involve several fields.

Every error is a :class:`SceneError` whose message names the file, the field, the bad value and
what is allowed; an unknown key gets a "did you mean" hint.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from fsi.structure import supports
from fsi.structure.supports import KINDS as SUPPORTS

from .schema import (
    CURVED_SIDE,
    OBSTACLE_FIELDS,
    RIM,
    SHELL_EDGES,
    SHELL_KIND_EDGES,
    SIDES_2D,
    SIDES_3D,
    TANK_SHAPE_FIELDS,
    WALL_SUPPORTS,
    WET_PART_EDGES,
    WET_PART_ENDS,
    Material,
    Obstacle,
    Probe,
    RecordComponent,
    Scene,
    SceneError,
    Shell,
    StructureNumerics,
    Tank,
    Wall,
)

_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")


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


# --------------------------------------------------------------------------------------------
# Reading


class Ctx:
    """Where a value came from, for the messages."""

    def __init__(self, source: Path | None):
        self.source = source
        self.base = source.parent if source else Path.cwd()

    def fail(self, path: str, value: Any, allowed: str) -> SceneError:
        where = f"{self.source}: " if self.source else ""
        return SceneError(f"{where}field '{path}' = {value!r}: {allowed}")


def _check_shell(ctx: Ctx, i: int, sh: Shell, structure: StructureNumerics) -> None:
    """Edges named for the shell's kind (every support applies to them, the hard simple
    support of a curved edge by the twist penalty of fsi.structure.shell); the panel's own
    fields on a panel only."""
    if sh.kind != "cylindrical_panel":
        for name, default in (("start_angle", None), ("axis", "z")):
            if getattr(sh, name) != default:
                raise ctx.fail(
                    f"shell[{i}].{name}", getattr(sh, name), "applies to a cylindrical_panel only"
                )
    allowed = SHELL_KIND_EDGES.get(sh.kind)
    if allowed is None:  # a mesh file: its physical groups are checked when it is read
        return
    for edge, cond in sh.edges.items():
        if edge in SHELL_EDGES and cond == SHELL_EDGES[edge] and edge not in allowed:
            continue  # the default of the flat kinds, not given by the user
        if edge not in allowed:
            raise ctx.fail(f"shell[{i}].edges.{edge}", cond, f"a {sh.kind} has the edges {allowed}")
    if sh.kind == "cylinder" and sh.nx % 4:
        raise ctx.fail(f"shell[{i}].nx", sh.nx, "a cylinder needs a multiple of 4 cells around")


def check_scene(ctx: Ctx, s: Scene) -> None:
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
    if s.wet_parts and not s.has_fluid:
        raise ctx.fail(
            "wet_part", [w.name for w in s.wet_parts], "a [[wet_part]] needs a [tank] and [fluid]"
        )
    if s.walls and not s.has_fluid:
        raise ctx.fail(
            "wall", [w.side for w in s.walls], "a deformable [[wall]] needs a [tank] and [fluid]"
        )
    num = s.fluid.numerics if s.fluid is not None else None
    need = math.ceil(2.0 * num.h_ratio - 1e-9) if num is not None else 0
    if num is not None and num.wall == "mdbc" and num.boundary_layers < need:
        raise ctx.fail(
            "fluid.numerics.boundary_layers", num.boundary_layers,
            f"wall = 'mdbc' needs the boundary layers to cover the kernel support 2h: at "
            f"least ceil(2·h_ratio) = {need} for h_ratio = {num.h_ratio}",
        )  # fmt: skip
    if num is not None and num.wall_alpha > 0.0 and num.viscosity != "laminar":
        raise ctx.fail(
            "fluid.numerics.wall_alpha", num.wall_alpha,
            "is the walls' α beside the laminar viscosity: with viscosity = 'artificial' the "
            "walls take alpha·wall_viscosity; set wall_alpha = 0 or viscosity = 'laminar'",
        )  # fmt: skip
    if s.fluid is not None and s.fluid.gravity <= 0 and s.fluid.numerics.sound_speed == "auto":
        raise ctx.fail(
            "fluid.gravity",
            s.fluid.gravity,
            "must be > 0 m/s2 with fluid.numerics.sound_speed = 'auto' (c0 = 10 sqrt(g H)); "
            "for a liquid without gravity give the sound speed in m/s",
        )
    if s.tank is not None:
        t, dim = s.tank, s.dimension
        _check_tank(ctx, s)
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
        if t.initial_surface != "flat" and t.initial_amplitude <= 0:
            raise ctx.fail(
                "tank.initial_amplitude",
                t.initial_amplitude,
                f"must be > 0 m for a {t.initial_surface} surface",
            )
        if t.column_length is not None and t.column_length > t.length:
            raise ctx.fail(
                "tank.column_length", t.column_length, f"must be <= the tank length {t.length} m"
            )
        dx = s.fluid.numerics.spacing
        if t.shape == "box":
            liquid_length = t.column_length or t.length
            smallest = min(liquid_length, t.fill_depth, *([t.width] if dim == 3 else []))
        elif t.shape == "cylinder":
            smallest = min(2.0 * t.radius, t.fill_depth)
        else:
            smallest = t.fill_depth
        if dx > smallest / 4:
            raise ctx.fail(
                "fluid.numerics.spacing",
                dx,
                f"must be at most a quarter of the smallest liquid dimension ({smallest} m): "
                f"<= {smallest / 4:g} m",
            )
        _check_curved_walls(ctx, s)
        _check_obstacles(ctx, s)
        _check_wet_parts(ctx, s)
        sides = (SIDES_3D if dim == 3 else SIDES_2D) if t.shape == "box" else CYLINDER_SIDES
        seen = set()
        for i, w in enumerate(s.walls):
            if w.side not in sides:
                raise ctx.fail(
                    f"wall[{i}].side", w.side,
                    f"a {dim}D tank has the sides {list(sides)}" if t.shape == "box" else
                    f"a {t.shape} tank has the deformable sides {list(sides)}",
                )  # fmt: skip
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


def _check_tank(ctx: Ctx, s: Scene) -> None:
    """The fields of the tank's shape given and no others; the shapes that are 3D only."""
    t, dim = s.tank, s.dimension
    given = TANK_SHAPE_FIELDS[t.shape]
    defaults = {f.name: f.default for f in dataclasses.fields(Tank)}
    for name in ("length", "width", "radius", "mesh_file", "height", "column_length"):
        value = getattr(t, name)
        if name not in given and value != defaults[name]:
            raise ctx.fail(
                f"tank.{name}", value, f"is not a field of a {t.shape!r} tank (it takes {given})"
            )
    required = {"box": ("length", "height"), "cylinder": ("radius", "height"), "mesh": ()}
    for name in required[t.shape]:
        if getattr(t, name) is None:
            raise ctx.fail(f"tank.{name}", None, f"is required for a {t.shape!r} tank")
    if t.shape == "box" and dim == 3 and t.width <= 0:
        raise ctx.fail("tank.width", t.width, "must be > 0 m in a 3D scene")
    if t.shape != "box" and dim == 2:
        raise ctx.fail(
            "tank.shape", t.shape,
            "a 2D scene is the x-z plane of a box: a cylinder or a mesh tank needs dimension = 3",
        )  # fmt: skip
    if t.initial_surface == "cosine" and t.shape != "box":
        raise ctx.fail(
            "tank.initial_surface", t.initial_surface,
            f"'cosine' is the first mode of a box; a {t.shape} tank takes 'first_mode' or 'flat'",
        )  # fmt: skip
    if t.initial_surface == "first_mode" and t.shape == "mesh":
        raise ctx.fail(
            "tank.initial_surface", t.initial_surface, "a mesh tank starts flat (no known mode)"
        )


def _check_obstacles(ctx: Ctx, s: Scene) -> None:
    """Each obstacle given by its kind's fields, 3D where it must be, thick enough that the
    kernel does not reach across it, and inside the tank, touching a wall at most."""
    from fsi.fluid.boundaries import layers_needed
    from fsi.fluid.geometry import MeshError, obstacle_shape, read_surface, tank_shape

    if not s.obstacles:
        return
    num, dim = s.fluid.numerics, s.dimension
    dx = num.spacing
    across = layers_needed("dbc", num.h_ratio) * dx  # fluid on both faces kept 2h apart
    container = tank_shape(s.tank, dim, dx)
    for i, ob in enumerate(s.obstacles):
        path = f"obstacle[{i}]"
        given, blank = OBSTACLE_FIELDS[ob.kind], Obstacle(kind=ob.kind)
        for name in ("centre", "size", "normal", "thickness", "radius", "height", "mesh_file"):
            if name not in given and getattr(ob, name) != getattr(blank, name):
                raise ctx.fail(
                    f"{path}.{name}", getattr(ob, name),
                    f"is not a field of a {ob.kind!r} obstacle (it takes {given})",
                )  # fmt: skip
        for name in given:
            if getattr(ob, name) is None:
                raise ctx.fail(f"{path}.{name}", None, f"is required for a {ob.kind!r} obstacle")
        if ob.kind in ("cylinder", "mesh") and dim == 2:
            raise ctx.fail(
                f"{path}.kind", ob.kind, "a 2D scene takes 'box' and 'plate' obstacles only"
            )
        sizes = {"box": ob.size if dim == 3 else (ob.size[0], ob.size[2])}
        sizes["plate"] = (ob.size[1],) if dim == 2 else ob.size[:2]
        for name, vals in sizes.items():
            if ob.kind == name and min(vals) <= 0.0:
                raise ctx.fail(f"{path}.size", list(ob.size), "every edge must be > 0 m")
        if ob.kind == "plate":
            n = ob.normal
            if math.hypot(*n) == 0.0 or (dim == 2 and abs(n[1]) > 0.0):
                raise ctx.fail(
                    f"{path}.normal", list(n),
                    "must be a non-zero vector (in 2D in the x-z plane: y = 0)",
                )  # fmt: skip
        thin = {"box": min(sizes["box"]), "plate": ob.thickness, "cylinder": 2.0 * (ob.radius or 0)}
        if ob.kind in thin and thin[ob.kind] < across * (1.0 - 1e-9):
            field_name = {"box": "size", "plate": "thickness", "cylinder": "radius"}[ob.kind]
            raise ctx.fail(
                f"{path}.{field_name}", getattr(ob, field_name),
                f"the obstacle must be at least {across:g} m (ceil(2·h_ratio) − 1 = "
                f"{across / dx:.0f} spacings) thick, so that the kernel support 2h does not "
                "reach across it from the liquid on one face to that on the other",
            )  # fmt: skip
        if ob.kind == "mesh":
            if not ob.mesh_file.is_file():
                raise ctx.fail(f"{path}.mesh_file", str(ob.mesh_file), "file not found")
            try:
                read_surface(str(ob.mesh_file))
            except MeshError as err:
                raise ctx.fail(
                    f"{path}.mesh_file", str(ob.mesh_file), f"the surface {err}"
                ) from None
        pts = obstacle_shape(ob, dim, dx).corners()
        if dim == 2:
            pts = pts.copy()
            pts[:, 1] = 0.0
        out = container.signed_distance(pts) > 1e-9 * max(1.0, float(np.abs(pts).max()))
        if out.all():
            raise ctx.fail(f"{path}.centre", list(ob.centre), "the obstacle lies outside the tank")
        if out.any():
            far = pts[out][0].tolist()
            raise ctx.fail(
                f"{path}.centre", list(ob.centre),
                f"the obstacle cuts a wall of the tank (its point {far} lies outside it); it "
                "may touch a wall, not cross it",
            )  # fmt: skip


#: the deformable sides of a cylinder tank: its side wall and its bottom
CYLINDER_SIDES = (CURVED_SIDE, "bottom")


def _check_curved_walls(ctx: Ctx, s: Scene) -> None:
    """A deformable [[wall]] of a tank that is not a box: the side wall of a cylinder tank
    (side = "wall", a cylinder shell, fsi.structure.parts) or its bottom (side = "bottom", a
    disc held at its rim, whose support must be given), or both (one folded shell:
    `_check_joined`); their own fields (grading, the rim) on them only; the edges each has;
    what they do not honour refused."""
    t = s.tank
    for i, w in enumerate(s.walls):
        path = f"wall[{i}]"
        if t.shape == "box":
            if w.grading != 1.0:
                raise ctx.fail(
                    f"{path}.grading", w.grading, "applies to a cylinder tank's wall or bottom only"
                )
            if RIM in w.supports:
                raise ctx.fail(
                    f"{path}.supports.{RIM}", w.supports[RIM],
                    "the rim is the edge of a cylinder tank's bottom; a box's side has the "
                    "edges 'bottom', 'top', 'left' and 'right'",
                )  # fmt: skip
            continue
        if t.shape != "cylinder":
            raise ctx.fail(
                "wall", [w.side for w in s.walls],
                f"a deformable [[wall]] is a side of a box, or the side wall or the bottom of a "
                f"cylinder tank; tank.shape is {t.shape!r}",
            )  # fmt: skip
        if w.mesh_file is not None:
            raise ctx.fail(
                f"{path}.mesh_file", str(w.mesh_file),
                f"a cylinder tank's {w.side} is meshed from the tank (elements, cell, grading)",
            )  # fmt: skip
        if w.point_supports:
            raise ctx.fail(
                f"{path}.point_supports", list(w.point_supports),
                f"are not implemented on a cylinder tank's {w.side}",
            )  # fmt: skip
        if w.side == "bottom":
            _check_cylinder_bottom(ctx, path, w)
            continue
        if RIM in w.supports:
            raise ctx.fail(
                f"{path}.supports.{RIM}", w.supports[RIM],
                "a cylinder tank's wall has the edges 'bottom' and 'top' only (the rim is its "
                "bottom's edge)",
            )  # fmt: skip
        for edge in ("left", "right"):
            if w.supports[edge] != WALL_SUPPORTS[edge]:
                raise ctx.fail(
                    f"{path}.supports.{edge}", w.supports[edge],
                    "a cylinder tank's wall has the edges 'bottom' and 'top' only",
                )  # fmt: skip
    sides = [w.side for w in s.walls]
    if t.shape == "cylinder" and set(CYLINDER_SIDES) <= set(sides):
        _check_joined(ctx, s)


def _check_joined(ctx: Ctx, s: Scene) -> None:
    """A cylinder tank's side wall and bottom both deformable: one folded shell
    (fsi.structure.parts.tank_shell_part), so one section (the same thickness and material)
    and one support of the ring where they meet, the bottom's rim, which the wall's bottom edge
    must repeat (it is the same ring)."""
    k = {w.side: i for i, w in enumerate(s.walls)}
    iw, ib = k[CURVED_SIDE], k["bottom"]
    wall, bottom = s.walls[iw], s.walls[ib]
    for name in ("thickness", "material", "cell"):
        if getattr(wall, name) != getattr(bottom, name):
            raise ctx.fail(
                f"wall[{ib}].{name}", _plain(getattr(bottom, name)),
                f"a cylinder tank's side wall and bottom, both deformable, are one folded "
                f"shell of one section: must equal wall[{iw}].{name} = "
                f"{_plain(getattr(wall, name))!r}",
            )  # fmt: skip
    for i, p in enumerate(s.probes):
        if p.kind == "force" and p.shell == "bottom":
            raise ctx.fail(
                f"probe[{i}].shell", p.shell,
                "the folded shell of a cylinder tank's side wall and bottom has one interface "
                "force, the whole shell's: name shell = 'wall'",
            )  # fmt: skip
    _refuse_hard_support_at_fold(ctx, bottom.supports[RIM], f"wall[{ib}].supports.{RIM}")
    if wall.supports["bottom"] != bottom.supports[RIM]:
        raise ctx.fail(
            f"wall[{iw}].supports.bottom", wall.supports["bottom"],
            f"the side wall's bottom edge is the bottom's rim, one ring of the folded shell: "
            f"give it the rim's support wall[{ib}].supports.rim = {bottom.supports[RIM]!r}",
        )  # fmt: skip


def _plain(value):
    """A field's value as the scene file writes it (a material table as a dict)."""
    return dataclasses.asdict(value) if dataclasses.is_dataclass(value) else value


def _check_cylinder_bottom(ctx: Ctx, path: str, w: Wall) -> None:
    """The bottom of a cylinder tank: the one edge "rim", with a support given that holds the
    disc (a free rim leaves it floating)."""
    for edge in ("bottom", "top", "left", "right"):
        if w.supports[edge] != WALL_SUPPORTS[edge]:
            raise ctx.fail(
                f"{path}.supports.{edge}", w.supports[edge],
                f"a cylinder tank's bottom has the one edge '{RIM}'",
            )  # fmt: skip
    if RIM not in w.supports:
        raise ctx.fail(
            f"{path}.supports.{RIM}", None,
            "required: the support of the bottom's rim, 'clamped', 'simply_supported' or "
            "'soft_simply_supported' (e.g. supports = { rim = 'clamped' })",
        )  # fmt: skip
    cond = w.supports[RIM]
    spec = supports.parse(cond)
    if len(spec.u) < 3:
        raise ctx.fail(
            f"{path}.supports.{RIM}", cond,
            "must hold the rim's three displacement components ('clamped', "
            "'simply_supported' or 'soft_simply_supported'): the bottom is held at its rim only",
        )  # fmt: skip


def _refuse_hard_support_at_fold(ctx: Ctx, cond, path: str) -> None:
    """The ring where a cylinder tank's side wall meets its bottom is a fold of one shell,
    not a boundary: its two sides have two in-plane normals, and the twist penalty of the
    hard simple support (fsi.structure.shell) is a boundary integral, so it is refused
    there (a condition already checked by `_support_condition`)."""
    if supports.parse(cond).hard:
        raise ctx.fail(
            path, cond,
            "the ring where the deformable side wall meets the deformable bottom is a fold of "
            "one shell, which takes no hard simple support: give 'clamped' or "
            "'soft_simply_supported'",
        )  # fmt: skip


#: the largest ρf c0 Δt_s / (ρs t) at which the staggered jump on a part sampled on its faces
#: was measured at rest (the plate of scenes/gate_3d.toml wet on both faces over 1 s, its net
#: load above 100 Hz: at Δ = 5 mm, at 0.25 ms, 0.135, it levels off at 0.001 N; at 0.5 ms, 0.27,
#: it grows tenfold over 0.3–1 s; at 1 ms, 0.54, twentyfold in 0.4 s; at Δ = 10 mm, where the
#: plate is thinner than 2h + Δ/2, at 0.25 ms between 0.0007 and 0.013 N, at 0.5 ms from
#: 0.0033 N to 5.6 N, at 1 ms to 13 N by 0.3 s; the 2D strip of its section at Δ = 10 mm 0.9 %
#: of one face's load rms at 0.25 ms, 10 % at 0.5 ms; fsi.coupling.transfer)
JUMP_GROUP = 0.14


def _check_jump(ctx: Ctx, s: Scene) -> None:
    """load = "pressure" on a [[wet_part]] (a 2D beam or a 3D plate): a structure step whose
    group ρf c0 Δt_s / (ρs t) is at most `JUMP_GROUP`; otherwise the staggered jump is not
    stable (fsi/coupling/transfer.py)."""
    from fsi.fluid import scales

    c0 = scales.sound_speed(s.fluid.numerics.sound_speed, s.fluid.gravity, s.tank.fill_depth)
    for i, w in enumerate(s.wet_parts):
        group = s.fluid.density * c0 * s.structure.time_step / (w.material.density * w.thickness)
        if group > JUMP_GROUP:
            raise ctx.fail(
                "structure.numerics.time_step", s.structure.time_step,
                f"the staggered pressure jump on a [[wet_part]] needs ρf c0 Δt_s / (ρs t) ≤ "
                f"{JUMP_GROUP:g} (wet_part[{i}]: {group:.3g}; Δt_s ≤ "
                f"{JUMP_GROUP * w.material.density * w.thickness / (s.fluid.density * c0):.3g}"
                " s): the liquid's answer to the plate's vibration reaches it a step late (the "
                "plate of scenes/gate_3d.toml wet on both faces is at rest at 0.136 and sways "
                "at 0.27 and 0.54 at spacings of 10 and 5 mm, its 2D strip at 0.27 at 10 mm; "
                "fsi/coupling/transfer.py); or use load = 'particle_force'",
            )  # fmt: skip


def _check_wet_parts(ctx: Ctx, s: Scene) -> None:
    """Each [[wet_part]] (fsi.coupling.transfer): a 2D beam or a 3D flat plate with a
    support, thick enough that the kernel does not reach across it,
    inside the tank and within the liquid's reach, with a distinct name; on the wall treatment
    and load it honours."""
    from fsi.fluid.geometry import tank_shape
    from fsi.fluid.wet_parts import PLANE_TOL, plate_frame, plate_shape

    if not s.wet_parts:
        return
    num, dim, t = s.fluid.numerics, s.dimension, s.tank
    dx = num.spacing
    if num.wall == "mdbc":
        raise ctx.fail(
            "fluid.numerics.wall", num.wall,
            "a [[wet_part]] turns by tens of degrees and mDBC's normals do not turn with it: "
            "use 'dbc'",
        )  # fmt: skip
    if s.coupling.load == "pressure":
        _check_jump(ctx, s)
    reserved = {*SIDES_3D, "wall", "obstacle"}
    names = [w.name for w in s.wet_parts]
    container = tank_shape(t, dim, dx)
    edges = WET_PART_ENDS if dim == 2 else WET_PART_EDGES
    # the liquid on the two faces, t + Δ apart, beyond each other's kernel support 2h, in whole
    # spacings (each face's pressure sample reads its own side only, fsi.coupling.transfer)
    across = (math.ceil(2.0 * num.h_ratio - 1e-9) - 1.0) * dx
    for i, w in enumerate(s.wet_parts):
        path = f"wet_part[{i}]"
        if w.name in reserved or names.count(w.name) > 1 or w.name in [sh.name for sh in s.shells]:
            raise ctx.fail(
                f"{path}.name", w.name, "must be distinct from the other parts and the tank sides"
            )
        wrong = [e for e in w.supports if e not in edges]
        if wrong:
            raise ctx.fail(
                f"{path}.supports.{wrong[0]}", w.supports[wrong[0]],
                f"a {dim}D wet part's supports name its {'ends' if dim == 2 else 'edges'}: "
                f"allowed {list(edges)}",
            )  # fmt: skip
        if dim == 2:
            if w.normal is not None:
                raise ctx.fail(
                    f"{path}.normal", list(w.normal),
                    "a 2D part's normal is e_y × (end − start); give no normal",
                )  # fmt: skip
            for end in ("start", "end"):
                if abs(getattr(w, end)[1]) > 0.0:
                    raise ctx.fail(f"{path}.{end}", list(getattr(w, end)), "must lie in y = 0 (2D)")
            sizes = {"length": math.dist(w.start, w.end)}
        else:
            if w.normal is not None and math.hypot(*w.normal) == 0.0:
                raise ctx.fail(f"{path}.normal", list(w.normal), "must be a non-zero vector")
            axes = plate_frame(w.start, w.end, w.normal)
            if w.normal is not None:
                off = float(
                    np.subtract(w.end, w.start) @ np.divide(w.normal, math.hypot(*w.normal))
                )
            if axes is None:
                raise ctx.fail(
                    f"{path}.end", list(w.end),
                    "the corners start and end of a 3D wet part's mid-surface must share "
                    "exactly one of their x, y, z (a plate normal to that axis) or, with a "
                    "normal given, differ by a vector in the plane normal to it (to "
                    f"{PLANE_TOL:g} of its length), along both of the plate's in-plane axes "
                    "(fsi.fluid.wet_parts.plate_frame)"
                    + (f"; (end − start)·n = {off:.3g} m" if w.normal is not None else ""),
                )  # fmt: skip
            d = np.subtract(w.end, w.start)
            sizes = {"width": abs(d @ axes[0]), "height": abs(d @ axes[1])}
        for what, size in sizes.items():
            if size < 2.0 * dx:
                raise ctx.fail(
                    f"{path}.end", list(w.end), f"the part's {what} must be at least two "
                    f"spacings ({2 * dx:g} m); it is {size:g} m",
                )  # fmt: skip
        if not any(w.supports.get(k, "free") != "free" for k in edges):
            raise ctx.fail(
                f"{path}.supports", {k: w.supports.get(k, "free") for k in edges},
                f"a wet part needs a support: clamp or simply support one of {list(edges)}",
            )  # fmt: skip
        if w.thickness < across * (1.0 - 1e-9):
            raise ctx.fail(
                f"{path}.thickness", w.thickness,
                f"must be at least {across:g} m at spacing {dx:g} m: the liquid on its two faces "
                "must lie beyond each other's kernel support 2h; refine the spacing",
            )  # fmt: skip
        pts = plate_shape(w, dim).corners()
        if dim == 2:
            pts[:, 1] = 0.0
        out = container.signed_distance(pts) > 1e-9 * max(1.0, float(np.abs(pts).max()))
        if out.any():
            raise ctx.fail(
                f"{path}.start", list(w.start),
                f"the part cuts a wall of the tank (its corner {pts[out][0].tolist()} lies "
                "outside it): it may touch a wall, not cross it",
            )  # fmt: skip
        if pts[:, 2].min() >= t.height:
            raise ctx.fail(
                f"{path}.start", list(w.start),
                f"the part lies above the tank's top ({t.height} m): no liquid reaches it",
            )  # fmt: skip


def _check_probe(ctx: Ctx, s: Scene, i: int, p: Probe) -> None:
    x, y, z = p.position
    if p.kind in ("elevation", "pressure"):
        if s.tank is None:
            raise ctx.fail(f"probe[{i}].kind", p.kind, "a fluid probe needs a [tank]")
        from fsi.fluid.geometry import tank_shape

        t = s.tank
        # an elevation gauge is the vertical line at (x, y): tested just above the bottom
        zt = min(max(z, 0.0), t.height) if p.kind == "pressure" else 1e-9
        point = np.array([[x, y if s.dimension == 3 else 0.0, zt]])
        sd = float(tank_shape(t, s.dimension, s.fluid.numerics.spacing).signed_distance(point)[0])
        inside = sd <= 1e-9 * max(1.0, abs(x), abs(y))
        if p.kind == "pressure":
            inside = inside and 0 <= z <= t.height
        if not inside:
            where = {
                "box": f"[0, {t.length}] x [0, {t.width}] x [0, {t.height}] m",
                "cylinder": f"x² + y² <= {t.radius}², 0 <= z <= {t.height} m",
                "mesh": f"inside the mesh {t.mesh_file}",
            }[t.shape]
            raise ctx.fail(f"probe[{i}].position", list(p.position), f"outside the tank {where}")
        return
    if p.kind == "moment" or (p.kind == "force" and s.tank is not None and not s.walls):
        # the liquid's load on the tank (FluidSolver.tank_load): a side or the whole tank
        if s.tank is None or s.fluid is None:
            raise ctx.fail(f"probe[{i}].kind", p.kind, "a tank-load probe needs a [tank] of liquid")
        sides = (SIDES_3D if s.dimension == 3 else SIDES_2D) if s.tank.shape == "box" else ()
        sides += ("wall", "bottom") if s.tank.shape != "box" else ()
        sides += ("obstacle",) if s.obstacles else ()
        if p.shell is not None and p.shell not in sides:
            raise ctx.fail(
                f"probe[{i}].shell", p.shell,
                f"the side of the tank whose load it reads, one of {list(sides)}, or none: the "
                "whole tank (base shear, overturning moment)",
            )  # fmt: skip
        return
    targets = [sh.name for sh in s.shells] + [w.side for w in s.walls]
    targets += [wp.name for wp in s.wet_parts]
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


def as_table(ctx: Ctx, value: Any, path: str) -> dict:
    if not isinstance(value, dict):
        raise ctx.fail(path, value, "must be a table")
    return value


def as_array(ctx: Ctx, data: dict, key: str) -> list[dict]:
    value = data.get(key, [])
    if isinstance(value, dict):
        value = [value]
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise ctx.fail(key, value, f"must be an array of tables ([[{key}]])")
    return value


def check_keys(ctx: Ctx, table: dict, allowed, path: str) -> None:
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


def build(ctx: Ctx, cls, table: Any, path: str):
    table = as_table(ctx, table, path)
    fields = {
        f.name: f for f in dataclasses.fields(cls) if f.init and f.name not in ("loads", "numerics")
    }
    check_keys(ctx, table, fields, path)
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


def as_float(ctx: Ctx, value: Any, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ctx.fail(path, value, "must be a number")
    if not math.isfinite(value):
        raise ctx.fail(path, value, "must be finite")
    return float(value)


# ---- conversion of one field, by the ``kind`` of its declaration (_meta) ------------------------
def _number(ctx: Ctx, meta, value: Any, path: str):
    if value is None:
        return None
    if meta["kind"] == "int" and (isinstance(value, bool) or not isinstance(value, int)):
        raise ctx.fail(path, value, "must be an integer" + _range_text(meta))
    number = as_float(ctx, value, path)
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


def _one_of(ctx: Ctx, value: Any, options, path: str):
    if value not in options:
        hint = difflib.get_close_matches(str(value), [str(o) for o in options], n=1)
        extra = f"; did you mean {hint[0]!r}?" if hint else ""
        raise ctx.fail(path, value, f"must be one of {list(options)}{extra}")
    return value


def _string(ctx: Ctx, meta, value: Any, path: str):
    if not isinstance(value, str) or not value:
        raise ctx.fail(path, value, "must be a non-empty string")
    return value


def _name(ctx: Ctx, meta, value: Any, path: str):
    if not isinstance(value, str) or not _NAME.fullmatch(value):
        raise ctx.fail(
            path,
            value,
            "must be a plain word of letters, digits, '_', '-' and '.', starting with a "
            "letter or digit, at most 64 characters (it names the folder runs/NAME)",
        )
    return value


def _boolean(ctx: Ctx, meta, value: Any, path: str):
    if not isinstance(value, bool):
        raise ctx.fail(path, value, "must be true or false")
    return value


def _file_path(ctx: Ctx, meta, value: Any, path: str):
    if not isinstance(value, str) or not value:
        raise ctx.fail(path, value, "must be a file path (string)")
    p = Path(value)
    return p if p.is_absolute() else (ctx.base / p).resolve()


def _vec3(ctx: Ctx, meta, value: Any, path: str):
    if not isinstance(value, list) or len(value) not in (2, 3):
        raise ctx.fail(path, value, "must be a list [x, y, z] (or [x, y]) in m")
    vec = [as_float(ctx, v, f"{path}[{j}]") for j, v in enumerate(value)]
    return tuple(vec + [0.0] * (3 - len(vec)))


def _sound_speed_value(ctx: Ctx, meta, value: Any, path: str):
    if value == "auto":
        return value
    number = as_float(ctx, value, path) if not isinstance(value, str) else None
    if number is None or number <= 0:
        raise ctx.fail(path, value, "must be 'auto' (c0 = 10 sqrt(g H)) or a number > 0 m/s")
    return number


def _material(ctx: Ctx, meta, value: Any, path: str):
    mat = build(ctx, Material, value, path)
    _check_material(ctx, mat, path)
    return mat


def _support_condition(ctx: Ctx, cond: Any, path: str, point: bool = False):
    """A named support kind or a table of held components (fsi.structure.supports), checked;
    returned as plain TOML data (lists, not tuples) so that it writes back as read."""
    from fsi.structure.supports import SupportError, parse

    if isinstance(cond, str):
        _one_of(ctx, cond, SUPPORTS, path)
    try:
        parse(cond, point=point)
    except SupportError as err:
        raise ctx.fail(f"{path}.{err.key}" if err.key else path, err.value, err.allowed) from None
    if isinstance(cond, dict):
        return {k: list(v) if isinstance(v, list | tuple) else v for k, v in cond.items()}
    return cond


def _supports(ctx: Ctx, meta, value: Any, path: str):
    table = as_table(ctx, value, path)
    edges = meta["edges"]
    check_keys(ctx, table, edges, path)
    table = {e: _support_condition(ctx, c, f"{path}.{e}") for e, c in table.items()}
    default = WALL_SUPPORTS if "left" in edges else SHELL_EDGES
    default = {} if "start" in edges else default  # a [[wet_part]]: unnamed ends are free
    return {**default, **table}


def _point_supports(ctx: Ctx, meta, value: Any, path: str):
    """[{ position = [x, y, z], u = [...], rotation = ... }, ...]: a support at single nodes."""
    if isinstance(value, dict):
        value = [value]
    if not isinstance(value, list | tuple):
        raise ctx.fail(path, value, "must be a list of tables { position = [x, y, z], u = ... }")
    out = []
    for i, t in enumerate(value):
        p = f"{path}[{i}]"
        t = as_table(ctx, t, p)
        if "position" not in t:
            raise ctx.fail(f"{p}.position", None, "is required (the node, [x, y, z] in m)")
        cond = _support_condition(ctx, {k: v for k, v in t.items() if k != "position"}, p, True)
        out.append({"position": list(_vec3(ctx, meta, t["position"], f"{p}.position")), **cond})
    return tuple(out)


def _strings(ctx: Ctx, meta, value: Any, path: str):
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ctx.fail(path, value, "must be a list of strings")
    bad = [v for v in value if v not in meta["options"]]
    if bad:
        raise ctx.fail(path, bad, f"allowed: {list(meta['options'])}")
    return tuple(value)


def _record_path(ctx: Ctx, meta, value: Any, path: str):
    """A record file: "fsi:NAME" (shipped with fsi) as written, else an absolute path."""
    from fsi.motion import records

    if not isinstance(value, str) or not value:
        raise ctx.fail(path, value, "must be a file path (string) or 'fsi:NAME'")
    if value.startswith(records.PACKAGED):
        return value
    p = Path(value)
    return str(p if p.is_absolute() else (ctx.base / p).resolve())


def _column(ctx: Ctx, meta, value: Any, path: str):
    if isinstance(value, bool) or not isinstance(value, int | str) or value == "":
        raise ctx.fail(path, value, "must be a column index (from 0) or a header name")
    if isinstance(value, int) and value < 0:
        raise ctx.fail(path, value, "must be >= 0 (the first column is 0)")
    return value


def _units(ctx: Ctx, meta, value: Any, path: str):
    from fsi.motion import records

    return _one_of(ctx, value, tuple(records.UNITS), path)


def _components(ctx: Ctx, meta, value: Any, path: str):
    if isinstance(value, dict):
        value = [value]
    if not isinstance(value, list | tuple) or not value:
        raise ctx.fail(path, value, "must be a list of tables {file = ..., direction = ...}")
    return tuple(build(ctx, RecordComponent, c, f"{path}[{i}]") for i, c in enumerate(value))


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
    "point_supports": _point_supports,
    "strings": _strings,
    "record_path": _record_path,
    "column": _column,
    "units": _units,
    "components": _components,
}


def _convert(ctx: Ctx, meta, value: Any, path: str):
    return _CONVERSIONS[meta["kind"]](ctx, meta, value, path)
