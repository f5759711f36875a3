"""The structural side of a part wet on both faces (a scene's ``[[wet_part]]``): a gate, a
baffle, a plate standing in the liquid.

2D scenes: a Timoshenko beam (:class:`~fsi.structure.beam.BeamModel`) whose mid-line runs from
the part's ``start`` to its ``end``, ends named "start" and "end" with their supports. Its
reference normal n0 = e_y × t0 (t0 the unit tangent start → end) marks the "+" face; the
coupling samples the pressure on both faces, at ±t/2 along the normal, each face over its own
side's liquid, and loads the beam with the jump p⁺ − p⁻ (`fsi.coupling.transfer`).

Follower pressure. A gate opens by tens of degrees (the Antoci gate's free end moves 45 mm on
79 mm), so the pressure must act along the normal of the turned section, not the reference
one: with the section rotation β (positive from n0 towards t0, `fsi.structure.beam`, B1)

    f = −∫ (p⁺ − p⁻) n_β·δU ds,   n_β = cos β n0 + sin β t0                          (F1)

(the linear transfer −∫ p n0·δU ds of eq. 28 for β → 0). The rotation is the part's state at
the start of each structure step (``Part.follower``, copied in by the solver before the load is
assembled): the load's direction lags by one step, the term of the load stiffness is left out.
Under load = "particle_force" (the shipped scenes) the pressure stays zero and the fluid's
forces on the part's particles act instead, in their own directions (`fsi.coupling.transfer`).

3D scenes: a Reissner–Mindlin shell (:class:`~fsi.structure.shell.ShellModel`) on the flat
rectangle with the opposite corners ``start`` and ``end``, its edges along the frame (e1, e2,
n0) of `fsi.fluid.wet_parts.plate_frame`: vertical (normal to x or y), horizontal, or inclined
(a ``normal`` given); its reference normal n0 is the "+" face, its edges "bottom", "top",
"left", "right" (:func:`plate_part`). Under load = "particle_force" the fluid's forces on the
particles that fill its thickness load it as consistent nodal loads, moment d n0 × F included
(`fsi.structure.binding`); under "pressure" the jump p⁺ − p⁻ at the dofs of its Q1 pressure
space, f = −∫ (p⁺ − p⁻) n0·δu dA (eq. 28 on each face), a dead load along the reference normal
as on the tank walls (`fsi.coupling.transfer`).
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem

from . import meshing
from .beam import BeamModel


def reference_frame(start, end) -> tuple[np.ndarray, np.ndarray, float]:
    """(t0, n0, length) of the mid-line start → end in the x–z plane: n0 = e_y × t0."""
    a, b = np.asarray(start, float), np.asarray(end, float)
    length = float(np.linalg.norm(b - a))
    t0 = (b - a) / length
    return t0, np.cross([0.0, 1.0, 0.0], t0), length


def supports(wp) -> dict:
    """The supports of the two ends ("free" where the scene names none)."""
    return {k: wp.supports.get(k, "free") for k in ("start", "end")}


def beam_part(wp, scene, element):
    """The Part of a 2D scene's [[wet_part]]: the beam along its mid-line, with the follower
    pressure (F1) in place of the linear one and its self-weight."""
    from .parts import Part, model, wall_loads

    _, n0, _ = reference_frame(wp.start, wp.end)
    sm = meshing.line(wp.start, wp.end, wp.elements, ("start", "end"), tuple(n0))
    m = model(sm, wp, supports(wp), scene, element, BeamModel)
    part = Part(wp.name, sm, m, wall_loads(scene, fake_fluid=False), wet_offset=wp.mid_offset)
    follower_pressure(part)
    return part


def plate_part(wp, scene, element):
    """The Part of a 3D scene's [[wet_part]]: the flat shell on its mid-surface, about
    ``elements`` quadrilaterals of aspect near one, with its self-weight."""
    from fsi.fluid.wet_parts import plate_frame

    from .parts import Part, model, wall_loads

    a, b = np.asarray(wp.start, float), np.asarray(wp.end, float)
    axes = plate_frame(a, b, wp.normal)
    if axes is None:
        raise ValueError("a 3D wet part's corners do not span a rectangle (fsi check says why)")
    e1, e2, n0 = axes
    d = b - a
    s1, s2 = d @ e1, d @ e2
    # the corner at the lower ends along e1 and e2, the panel's edges s = 0 "left", r = 0
    # "bottom", on the plane through the corners' midpoint (a rounded corner lies off it)
    origin = a + min(s1, 0.0) * e1 + min(s2, 0.0) * e2 + 0.5 * (d @ n0) * n0
    nw, nh = meshing.wall_counts(abs(s1), abs(s2), wp.elements)
    sm = meshing.panel(
        origin, abs(s1) * e1, abs(s2) * e2, nw, nh, "quadrilateral",
        edge_names=("left", "right", "bottom", "top"), normal=tuple(n0),
    )  # fmt: skip
    sup = {e: c for e, c in wp.supports.items() if e in sm.edges}
    m = model(sm, wp, sup, scene, element)
    return Part(wp.name, sm, m, wall_loads(scene, fake_fluid=False), wet_offset=wp.mid_offset)


def part(wp, scene, element):
    """The Part of a [[wet_part]]: a beam in a 2D scene, a flat shell in a 3D one."""
    return (beam_part if scene.dimension == 2 else plate_part)(wp, scene, element)


def follower_pressure(part) -> None:
    """Give the part its pressure Function and the load form (F1) on the rotation of
    ``part.follower`` (geometry = "nonlinear"; linear: the reference normal, eq. 28)."""
    from . import loads as loads_mod

    m = part.model
    part.pressure = fem.Function(fem.FunctionSpace(m.mesh, ("Lagrange", 1)), name="pressure")
    if not m.nonlinear:
        part._pressure_form = fem.form(loads_mod.pressure_form(m, part.pressure))
        return
    part.follower = fem.Function(m.V)
    beta = ufl.split(part.follower)[1]
    n_beta = ufl.cos(beta) * m.e3 + ufl.sin(beta) * m.t2
    du, _ = ufl.split(ufl.TestFunction(m.V))
    part._pressure_form = fem.form(-part.pressure * ufl.dot(n_beta, du) * m.dx_load)
