"""The parts of a scene's structure: one :class:`Part` per ``[[shell]]`` and per ``[[wall]]``,
each its own mesh (:mod:`fsi.structure.meshing`) and model (:class:`~fsi.structure.shell.
ShellModel`, :class:`~fsi.structure.beam.BeamModel` in 2D scenes).

Curved [[shell]] kinds ``cylinder``, ``cylindrical_panel``, ``hemisphere``: quadratic gmsh
meshes, axis z, base z = 0. 2D scenes: every part is a Timoshenko beam in the x–z plane: a wall
x-/x+ is vertical (ends "bottom", "top"), a rectangle shell lies along x (ends "x0", "x1").

Walls (``[[wall]]``): the mid-surface lies t/2 outside the tank's inner face (the wet face). A
coupled wall carries its self-weight and the pressure the coupling sets; alone
(``fake_fluid=True``: studies, tests) the hydrostatic pressure of the liquid at rest instead
(:func:`wall_loads`). A cylinder tank's wall (side "wall") is a cylinder shell of
mid-surface radius R + t/2 (:func:`cylinder_wall`), its bottom (side "bottom") a flat disc of
radius R, the mid-surface t/2 below the floor as a box's bottom (:func:`cylinder_bottom`), held
at its rim (edge "rim"); both deformable, the two are one folded shell sharing the nodes of
their junction ring (:func:`tank_shell_part`). A material with a ``yield_stress`` gives
the part the layered plastic section (:class:`~fsi.structure.plastic_shell.PlasticShell`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from dolfinx import fem
from petsc4py import PETSc

from . import loads as loads_mod
from . import meshing
from .beam import BeamModel
from .dynamics import Newmark
from .shell import ELEMENTS, ShellModel


@dataclass
class Part:
    """One shell or wall: its mesh, model, loads and probes."""

    name: str
    sm: meshing.ShellMesh
    model: ShellModel
    loads: list
    probes: list = field(default_factory=list)
    integrator: Newmark | None = None
    pressure: fem.Function | None = None
    result: dict = field(default_factory=dict)
    wet_offset: float = 0.0  # a wall's t/2 from its mid-surface to the wet face
    # caches filled on first use
    _probes: list | None = None  # (name, component, position, cells)
    _u_probe: tuple | None = None  # (collapsed displacement Function, dof map)
    _wall: tuple | None = None  # (points, dof maps per component, axis names)
    _f_loads: PETSc.Vec | None = None  # assembled scene loads
    _ground: dict | None = None  # axis -> M r of the base excitation along it
    _w0: fem.Function | None = None  # static initial state (kept alive for its vector)
    _pressure_form: fem.FormMetaClass | None = None
    _resultant_forms: list | None = None
    _point_forces: np.ndarray | None = None  # consistent nodal loads of `set_point_forces`
    _point_resultant: np.ndarray | None = None
    _f: PETSc.Vec | None = None  # the step's load vector f(t), reused every step
    _fp: PETSc.Vec | None = None  # the assembled pressure load, reused every step
    plastic: object | None = None  # PlasticShell when the material has a yield_stress
    follower: fem.Function | None = None  # a wet part's state for its follower pressure
    sides: tuple = ()  # the tank sides one part joins (a cylinder tank's wall and bottom)


def element_name(scene) -> str:
    """The shell element (``structure.shear_integration``), checked."""
    s = scene.structure
    if s.shear_integration not in ELEMENTS:
        raise NotImplementedError(
            f"structure.shear_integration = {s.shear_integration!r} is not implemented; "
            "use 'reduced' (selective reduced integration), 'mitc' or 'full'"
        )
    return s.shear_integration


def shell_part(shell, scene, element) -> Part:
    """A 3D scene's [[shell]]."""
    if shell.kind == "rectangle":
        sm = meshing.rectangle(shell.lx, shell.ly, shell.nx, shell.ny, shell.cell)
        supports = dict(shell.edges)
    elif shell.kind in ("cylinder", "cylindrical_panel", "hemisphere"):
        sm = curved_mesh(shell)
        supports = {k: v for k, v in shell.edges.items() if k in sm.edges}
    elif shell.kind == "folded":
        sm = meshing.folded(shell.lx, shell.ly, shell.nx, shell.ny, shell.cell)
        # x1 of the scene names the far edge of the second panel (z = lx)
        supports = {("z1" if k == "x1" else k): v for k, v in shell.edges.items()}
    else:
        sm = meshing.from_file(shell.mesh_file)
        supports = {k: v for k, v in shell.edges.items() if k in sm.edges}
    m = model(sm, shell, supports, scene, element)
    return Part(shell.name, sm, m, list(shell.loads))


def curved_mesh(shell) -> meshing.ShellMesh:
    """The quadratic gmsh mesh of a curved [[shell]] kind (axis z, base at z = 0)."""
    if shell.kind == "cylinder":
        return meshing.cylinder(
            shell.radius, shell.height, shell.nx, shell.ny, shell.cell,
            shell.bottom, shell.roof, shell.grading,
        )  # fmt: skip
    if shell.kind == "cylindrical_panel":
        return meshing.cylindrical_panel(
            shell.radius, shell.height, np.radians(shell.angle), shell.nx, shell.ny,
            shell.cell, grading=shell.grading, axis=shell.axis,
            start=None if shell.start_angle is None else np.radians(shell.start_angle),
        )  # fmt: skip
    return meshing.hemisphere(shell.radius, shell.nx, shell.cell)


def wall_loads(scene, fake_fluid: bool) -> list:
    """A coupled wall carries its self-weight, and its pressure comes from the fluid alone (the
    coupling's `set_pressure`). With ``fake_fluid`` (the structure alone, for studies and
    tests) it carries instead the hydrostatic pressure of the liquid at rest,
    ρ g max(fill_depth − z, 0), and no self-weight."""
    fl = scene.fluid
    if fake_fluid:
        if fl is None:
            return []
        return [loads_mod.hydrostatic_load(fl.density, fl.gravity, scene.tank.fill_depth)]
    g = fl.gravity if fl is not None else 0.0
    return [loads_mod.self_weight_load(g)] if g > 0 else []


def wall_part(wall, scene, element, fake_fluid: bool) -> Part:
    """A 3D scene's [[wall]] of the tank."""
    tank = scene.tank
    if tank is None:
        raise ValueError("a [[wall]] needs a [tank] for its size")
    half = wall.mid_offset
    if tank.shape == "cylinder" and wall.side == "bottom":  # a disc t/2 below the floor
        sm = cylinder_bottom(tank.radius, wall.elements, wall.cell, wall.grading, -half)
        supports = {k: v for k, v in wall.supports.items() if k in sm.edges}
        m = model(sm, wall, supports, scene, element)
        return Part(wall.side, sm, m, wall_loads(scene, fake_fluid), wet_offset=half)
    if tank.shape == "cylinder":  # the side wall, mid-surface R + t/2, edges bottom and top
        sm = cylinder_wall(tank.radius + half, tank.height, wall.elements, wall.cell, wall.grading)
        supports = {k: v for k, v in wall.supports.items() if k in sm.edges}
        m = model(sm, wall, supports, scene, element)
        return Part(wall.side, sm, m, wall_loads(scene, fake_fluid), wet_offset=half)
    if wall.mesh_file is not None:  # its pressure side is the inside of the tank, as generated
        normal = (0.0, 0.0, 1.0) if wall.side == "bottom" else meshing.INWARD[wall.side]
        sm = meshing.from_file(wall.mesh_file, normal=normal)
    elif wall.side == "bottom":
        sm = meshing.tank_bottom(tank.length, tank.width, wall.elements, wall.cell, half)
    else:
        sm = meshing.tank_wall(
            wall.side, tank.length, tank.width, tank.height, wall.elements, wall.cell, offset=half
        )
    m = model(sm, wall, dict(wall.supports), scene, element)
    return Part(wall.side, sm, m, wall_loads(scene, fake_fluid), wet_offset=wall.mid_offset)


def cylinder_wall(radius, height, elements, cell, grading=1.0) -> meshing.ShellMesh:
    """A cylinder tank's side wall (:func:`meshing.cylinder`, normal towards the axis) of about
    ``elements`` cells of aspect near one: n_circ ≈ √(elements·2πR/H), a multiple of 4 (at
    least 8), n_axial = elements / n_circ."""
    n_circ = max(8, 4 * int(round(np.sqrt(elements * 2 * np.pi * radius / height) / 4)))
    n_axial = max(1, int(round(elements / n_circ)))
    return meshing.cylinder(radius, height, n_circ, n_axial, cell, grading=grading)


def joined(scene) -> bool:
    """Whether the scene's cylinder tank deforms its side wall and its bottom, one shell."""
    t = scene.tank
    sides = {w.side for w in scene.walls}
    return t is not None and t.shape == "cylinder" and {"wall", "bottom"} <= sides


def tank_shell_part(wall, bottom, scene, element, fake_fluid: bool) -> Part:
    """A cylinder tank's side wall and bottom joined at their ring, one folded shell
    (:func:`meshing.tank_shell`): the disc of mid-surface radius R + t/2 at t/2 below the
    floor, its rim cells and rings from the bottom's ``elements`` and ``grading``, the wall's
    cells up from the wall's ``elements`` and ``grading``; the ring held by the bottom's rim
    support, the top by the wall's. The part is named "wall" and answers to "bottom" too."""
    tank, half = scene.tank, wall.mid_offset
    n_circ, n_radial = meshing.disc_counts(bottom.elements)
    n_axial = max(1, int(round(wall.elements / n_circ)))
    sm = meshing.tank_shell(
        tank.radius + half, tank.height, n_circ, n_radial, n_axial, wall.cell,
        bottom.grading, wall.grading, -half,
    )  # fmt: skip
    supports = {"ring": bottom.supports["rim"], "top": wall.supports["top"]}
    m = model(sm, wall, supports, scene, element)
    return Part(
        "wall", sm, m, wall_loads(scene, fake_fluid), wet_offset=half, sides=("wall", "bottom")
    )


def cylinder_bottom(radius, elements, cell, grading=1.0, z=0.0) -> meshing.ShellMesh:
    """A cylinder tank's bottom: the flat disc r <= ``radius`` at height ``z`` (:func:`meshing.
    disc`, normal +z, edge "rim") of about ``elements`` cells (:func:`meshing.disc_counts`)."""
    n_circ, n_radial = meshing.disc_counts(elements)
    return meshing.disc(radius, n_circ, n_radial, cell, grading, z)


def beam_shell_part(shell, scene, element) -> Part:
    """2D scene: a [[shell]] rectangle is a beam along x (0..lx, z = 0), ends x0 and x1."""
    if shell.kind != "rectangle":
        raise NotImplementedError("in a 2D scene a [[shell]] must be a rectangle (a beam)")
    sm = meshing.line((0, 0, 0), (shell.lx, 0, 0), shell.nx, ("x0", "x1"), normal=(0, 0, 1))
    supports = {k: v for k, v in shell.edges.items() if k in ("x0", "x1")}
    m = model(sm, shell, supports, scene, element, BeamModel)
    return Part(shell.name, sm, m, list(shell.loads))


def beam_wall_part(wall, scene, element, fake_fluid: bool) -> Part:
    """2D scene: a wall x- / x+ is a vertical Timoshenko beam (``wall.elements`` cells), ends
    "bottom", "top"; the bottom (side = "bottom") a horizontal one, ends "left", "right"; the
    mid-line t/2 outside the tank's inner face."""
    tank = scene.tank
    half = wall.mid_offset
    if wall.side == "bottom":
        p0, p1, names, nrm = (0, 0, -half), (tank.length, 0, -half), ("left", "right"), (0, 0, 1.0)
    else:
        x0 = -half if wall.side == "x-" else tank.length + half
        nrm = (1.0, 0, 0) if wall.side == "x-" else (-1.0, 0, 0)
        p0, p1, names = (x0, 0, 0), (x0, 0, tank.height), ("bottom", "top")
    sm = meshing.line(p0, p1, wall.elements, names, nrm)
    supports = {k: v for k, v in wall.supports.items() if k in names}
    m = model(sm, wall, supports, scene, element, BeamModel)
    return Part(wall.side, sm, m, wall_loads(scene, fake_fluid), wet_offset=wall.mid_offset)


def model(sm, obj, supports, scene, element, cls=None) -> ShellModel:
    """The model of a [[shell]] or [[wall]] ``obj`` on the mesh ``sm``."""
    mat = obj.material
    s = scene.structure
    points = getattr(obj, "point_supports", ())  # a [[wet_part]] is held at its ends only
    if cls is BeamModel and points:
        raise NotImplementedError(
            "point_supports are not implemented on the 2D beam: hold its ends (edges/supports)"
        )
    m = (cls or ShellModel)(
        sm,
        mat.E,
        mat.nu,
        mat.density,
        obj.thickness,
        degree=scene.structure.degree,
        element=element,
        supports=supports,
        geometry=s.geometry,
        point_supports=points,
    )
    m.newton_options = {"rtol": s.newton_rtol, "atol": s.newton_atol, "max_it": s.newton_max_it}
    return m


def build_parts(scene, fake_fluid: bool = False) -> list[Part]:
    """Every part of the scene, the plastic sections attached and the displacement probes
    given to the part they name (the first part when they name none)."""
    element = element_name(scene)
    if scene.dimension == 2:
        parts = [beam_shell_part(s, scene, element) for s in scene.shells]
        parts += [beam_wall_part(w, scene, element, fake_fluid) for w in scene.walls]
    else:
        parts = [shell_part(s, scene, element) for s in scene.shells]
        walls = list(scene.walls)
        if joined(scene):  # one folded shell for the two
            by_side = {w.side: w for w in walls}
            wall, bottom = by_side["wall"], by_side["bottom"]
            parts.append(tank_shell_part(wall, bottom, scene, element, fake_fluid))
            walls = [w for w in walls if w.side not in ("wall", "bottom")]
        parts += [wall_part(w, scene, element, fake_fluid) for w in walls]
    if scene.wet_parts:  # parts wet on both faces (fsi.structure.wet_parts)
        from .wet_parts import part as wet_part

        parts += [wet_part(wp, scene, element) for wp in scene.wet_parts]
    if not parts:
        raise ValueError("the scene has no [[shell]] or [[wall]]")
    walls = [w for w in scene.walls if not (joined(scene) and w.side == "bottom")]
    for part, obj in zip(parts, [*scene.shells, *walls, *scene.wet_parts], strict=True):
        mat = obj.material
        if mat.yield_stress is not None:  # the layered plastic section
            from .plastic_shell import PlasticShell

            alpha = (mat.alpha1, mat.alpha2, mat.alpha12, mat.alpha3)
            part.plastic = PlasticShell(
                part.model,
                mat.yield_stress,
                mat.hardening,
                alpha,
                n_z=scene.structure.thickness_points,
            )
    for p in scene.probes:
        if p.kind == "displacement":
            find(parts, p.shell).probes.append(p)
    return parts


def find(parts: list[Part], name: str | None) -> Part:
    """The part named ``name`` (None: the first)."""
    if name is None:
        return parts[0]
    for p in parts:
        if p.name == name or name in p.sides:
            return p
    raise ValueError(f"no shell or wall named {name!r}: {[p.name for p in parts]}")
