"""``ShellSolver(scene)``: the structure alone (plates, shells, tank walls), for the runner.

One :class:`Part` per ``[[shell]]`` and per ``[[wall]]`` of the scene, each its own mesh and
:class:`~fsi.structure.shell.ShellModel`. ``run(out)`` performs
``scene.structure.analysis``:

- ``static``: K w = f for the scene loads; writes OUT/shell/<part>.xdmf (+ .h5) with
  displacement and rotation (P1) and the stress resultants (membrane forces, bending moments,
  shear forces; DG0, local cell frame) and one probe row at t = 0;
- ``modal``: ``structure.modes`` frequencies (SLEPc) and mode shapes (OUT/shell/<part>_modes.xdmf,
  "time" = mode number);
- ``dynamic`` (driven by the time loop of :mod:`fsi.driver`, one `advance` a step): Newmark
  from the static state of the ``time = "constant"`` loads, ``"step"`` loads applied at t = 0+,
  base acceleration ``excitation`` as -M r a_g(t).

``structure.numerics.geometry = "nonlinear"``: every part is the total-Lagrangian shell (or the
geometrically exact beam) of :mod:`fsi.structure.shell` / :mod:`fsi.structure.beam`; statics
by Newton with 10 load increments (:mod:`fsi.structure.newton`), dynamics by Newton–Newmark
with the nonlinear internal force (:mod:`fsi.structure.dynamics`, energy-conserving step average
at β = 1/4, γ = 1/2). ``"linear"`` keeps the one factorised matrix.
Curved [[shell]] kinds ``cylinder``, ``cylindrical_panel``, ``hemisphere``: quadratic gmsh
meshes (:mod:`fsi.structure.meshing`), axis z, base z = 0.

2D scenes: every part is a Timoshenko beam in the x–z plane (:mod:`fsi.structure.beam`): a
wall x-/x+ is vertical (ends "bottom", "top"), a rectangle shell lies along x (ends "x0", "x1").

Walls (``[[wall]]``): the mid-surface lies t/2 outside the tank's inner face (the wet face). In a
coupled run a wall carries its self-weight and the pressure the coupling sets; alone
(``fake_fluid=True``: studies, tests) the hydrostatic pressure of the liquid at rest instead.

Coupling interface (`fsi.coupling.interface.Structure`): ``time``, ``time_step``, ``bind``,
``pressure_binding``, ``state_arrays``, ``surface_state``, ``set_pressure``,
``interface_force``, ``setup_dynamics`` (the static initial state under the pressure set),
``advance``, ``save_state``/``restore_state``; ``wall_points``/``wall_state``/``apply_pressure``
for simple partners.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from pathlib import Path

import dolfinx.fem.petsc
import numpy as np
from dolfinx import fem
from petsc4py import PETSc

from fsi.io.shell import ShellSeries

from . import loads as loads_mod
from . import meshing
from .beam import BeamModel
from .dynamics import Newmark
from .meshing import AXES
from .modal import natural_modes
from .shell import ELEMENTS, ShellModel

log = logging.getLogger(__name__)


@dataclass
class _Hydro:
    """A hydrostatic load (duck-typed like ``fsi.scene.Load``)."""

    density: float
    gravity: float
    level: float
    axis: str = "z"
    kind: str = "hydrostatic"
    time: str = "constant"


@dataclass
class _SelfWeight:
    """Self-weight (duck-typed like a ``fsi.scene.Load`` of kind "self_weight")."""

    gravity: float
    kind: str = "self_weight"
    time: str = "constant"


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
    thickness: float = 0.0
    # caches filled on first use
    _probes: list | None = None  # (name, component, position, cells)
    _u_probe: tuple | None = None  # (collapsed displacement Function, dof map)
    _wall: tuple | None = None  # (points, dof maps per component, axis names)
    _f_loads: PETSc.Vec | None = None  # assembled scene loads
    _ground: PETSc.Vec | None = None  # M r of the base excitation
    _w0: fem.Function | None = None  # static initial state (kept alive for its vector)
    _pressure_form: fem.FormMetaClass | None = None
    _resultant_forms: list | None = None
    _rot: tuple | None = None  # (collapsed rotation Function, dof map)
    _point_forces: np.ndarray | None = None  # consistent nodal loads of `set_point_forces`
    _point_resultant: np.ndarray | None = None
    plastic: object | None = None  # PlasticShell when the material has a yield_stress


def _element(scene) -> str:
    s = scene.structure
    if s.shear_integration not in ELEMENTS:
        raise NotImplementedError(
            f"structure.shear_integration = {s.shear_integration!r} is not implemented; "
            "use 'reduced' (selective reduced integration), 'mitc' or 'full'"
        )
    return s.shear_integration


def _shell_part(shell, scene, element) -> Part:
    if shell.kind == "rectangle":
        sm = meshing.rectangle(shell.lx, shell.ly, shell.nx, shell.ny, shell.cell)
        supports = dict(shell.edges)
    elif shell.kind in ("cylinder", "cylindrical_panel", "hemisphere"):
        sm = _curved_mesh(shell)
        supports = {k: v for k, v in shell.edges.items() if k in sm.edges}
    elif shell.kind == "folded":
        sm = meshing.folded(shell.lx, shell.ly, shell.nx, shell.ny, shell.cell)
        # x1 of the scene names the far edge of the second panel (z = lx)
        supports = {("z1" if k == "x1" else k): v for k, v in shell.edges.items()}
    else:
        sm = meshing.from_file(shell.mesh_file)
        supports = {k: v for k, v in shell.edges.items() if k in sm.edges}
    m = _model(sm, shell, supports, scene, element)
    return Part(shell.name, sm, m, list(shell.loads))


def _curved_mesh(shell) -> meshing.ShellMesh:
    """The quadratic gmsh mesh of a curved [[shell]] kind (axis z, base at z = 0)."""
    if shell.kind == "cylinder":
        return meshing.cylinder(
            shell.radius, shell.height, shell.nx, shell.ny, shell.cell,
            shell.bottom, shell.roof, shell.grading,
        )  # fmt: skip
    if shell.kind == "cylindrical_panel":
        return meshing.cylindrical_panel(
            shell.radius, shell.height, np.radians(shell.angle), shell.nx, shell.ny,
            shell.cell, grading=shell.grading,
        )  # fmt: skip
    return meshing.hemisphere(shell.radius, shell.nx, shell.cell)


def _wall_loads(scene, fake_fluid: bool) -> list:
    """A coupled wall carries its self-weight, and its pressure comes from the fluid alone (the
    coupling's `set_pressure`). With ``fake_fluid`` (the structure alone, for studies and
    tests) it carries instead the hydrostatic pressure of the liquid at rest,
    ρ g max(fill_depth − z, 0), and no self-weight."""
    fl = scene.fluid
    if fake_fluid:
        return [_Hydro(fl.density, fl.gravity, scene.tank.fill_depth)] if fl is not None else []
    g = fl.gravity if fl is not None else 0.0
    return [_SelfWeight(g)] if g > 0 else []


def _wall_part(wall, scene, element, fake_fluid: bool) -> Part:
    tank = scene.tank
    if tank is None:
        raise ValueError("a [[wall]] needs a [tank] for its size")
    half = 0.5 * wall.thickness
    if wall.mesh_file is not None:  # its pressure side is the inside of the tank, as generated
        normal = (0.0, 0.0, 1.0) if wall.side == "bottom" else meshing.INWARD[wall.side]
        sm = meshing.from_file(wall.mesh_file, normal=normal)
    elif wall.side == "bottom":
        sm = meshing.tank_bottom(tank.length, tank.width, wall.elements, wall.cell, half)
    else:
        sm = meshing.tank_wall(
            wall.side, tank.length, tank.width, tank.height, wall.elements, wall.cell, offset=half
        )
    m = _model(sm, wall, dict(wall.supports), scene, element)
    return Part(wall.side, sm, m, _wall_loads(scene, fake_fluid), thickness=wall.thickness)


def _beam_shell_part(shell, scene, element) -> Part:
    """2D scene: a [[shell]] rectangle is a beam along x (0..lx, z = 0), ends x0 and x1."""
    if shell.kind != "rectangle":
        raise NotImplementedError("in a 2D scene a [[shell]] must be a rectangle (a beam)")
    sm = meshing.line((0, 0, 0), (shell.lx, 0, 0), shell.nx, ("x0", "x1"), normal=(0, 0, 1))
    supports = {k: v for k, v in shell.edges.items() if k in ("x0", "x1")}
    m = _model(sm, shell, supports, scene, element, BeamModel)
    return Part(shell.name, sm, m, list(shell.loads))


def _beam_wall_part(wall, scene, element, fake_fluid: bool) -> Part:
    """2D scene: a wall x- / x+ is a vertical Timoshenko beam (``wall.elements`` cells), ends
    "bottom", "top"; the bottom (side = "bottom") a horizontal one, ends "left", "right"; the
    mid-line t/2 outside the tank's inner face."""
    tank = scene.tank
    half = 0.5 * wall.thickness
    if wall.side == "bottom":
        p0, p1, names, nrm = (0, 0, -half), (tank.length, 0, -half), ("left", "right"), (0, 0, 1.0)
    else:
        x0 = -half if wall.side == "x-" else tank.length + half
        nrm = (1.0, 0, 0) if wall.side == "x-" else (-1.0, 0, 0)
        p0, p1, names = (x0, 0, 0), (x0, 0, tank.height), ("bottom", "top")
    sm = meshing.line(p0, p1, wall.elements, names, nrm)
    supports = {k: v for k, v in wall.supports.items() if k in names}
    m = _model(sm, wall, supports, scene, element, BeamModel)
    return Part(wall.side, sm, m, _wall_loads(scene, fake_fluid), thickness=wall.thickness)


def _model(sm, obj, supports, scene, element, cls=None) -> ShellModel:
    mat = obj.material
    s = scene.structure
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
    )
    m.newton_options = {"rtol": s.newton_rtol, "atol": s.newton_atol, "max_it": s.newton_max_it}
    return m


class ShellSolver:
    """The structure of a scene (see the module docstring)."""

    def __init__(self, scene, *, fake_fluid: bool = False):
        self.scene = scene
        element = _element(scene)
        if scene.dimension == 2:
            self.parts = [_beam_shell_part(s, scene, element) for s in scene.shells]
            self.parts += [_beam_wall_part(w, scene, element, fake_fluid) for w in scene.walls]
        else:
            self.parts = [_shell_part(s, scene, element) for s in scene.shells]
            self.parts += [_wall_part(w, scene, element, fake_fluid) for w in scene.walls]
        if not self.parts:
            raise ValueError("the scene has no [[shell]] or [[wall]]")
        objs = [*scene.shells, *scene.walls]
        for part, obj in zip(self.parts, objs, strict=True):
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
            if p.kind != "displacement":
                continue
            part = self._part(p.shell)
            part.probes.append(p)
        self.t = 0.0

    # ---- helpers -----------------------------------------------------------------------
    def _part(self, name: str | None) -> Part:
        if name is None:
            return self.parts[0]
        for p in self.parts:
            if p.name == name:
                return p
        raise ValueError(f"no shell or wall named {name!r}: {[p.name for p in self.parts]}")

    def num_dofs(self) -> int:
        return sum(p.model.num_dofs() for p in self.parts)

    def _load(self, part: Part, which=("constant", "step")):
        """The scene loads of a part (the coupling pressure apart: `_pressure_vector`)."""
        sel = [ld for ld in part.loads if getattr(ld, "time", "constant") in which]
        L, pts = loads_mod.load_terms(part.model, sel)
        return part.model.assemble_vector(L, pts)

    def _probe_setup(self, part: Part) -> list:
        """Per probe: (name, component, cells containing the point) on a cached collapsed
        displacement Function; a point off the mesh falls back to the nearest node."""
        m = part.model
        Vu, dmap = m.V.sub(0).collapse()
        part._u_probe = (fem.Function(Vu), np.asarray(dmap))
        out = []
        for p in part.probes:
            cells = m._cells_at(np.array([p.position], dtype=float))[0]
            if p.component != "magnitude" and p.component not in m.components:
                raise ValueError(f"probe {p.name!r}: component {p.component!r} not in this model")
            if len(cells) == 0:
                log.warning("probe %s at %s is off the shell: nearest node", p.name, p.position)
            out.append((p.name, p.component, np.asarray(p.position, float), cells[:1]))
        part._probes = out
        return out

    def probe_values(self) -> dict[str, float]:
        """Displacement probes: u at the probe position (interpolated in its cell)."""
        vals = {}
        for part in self.parts:
            probes = part._probes
            if probes is None:
                probes = self._probe_setup(part)
            if not probes:
                continue
            u, dmap = part._u_probe
            u.x.array[:] = self._displacement_array(part)[dmap]
            cmap = part.model.components
            for name, comp, x, cells in probes:
                if len(cells):
                    v = np.atleast_1d(u.eval(x[None, :], cells))
                else:
                    X = u.function_space.tabulate_dof_coordinates()
                    i = int(np.argmin(np.linalg.norm(X - x, axis=1)))
                    v = u.x.array.reshape(len(X), -1)[i]
                vals[name] = (
                    float(np.linalg.norm(v)) if comp == "magnitude" else float(v[cmap[comp]])
                )
        return vals

    def _displacement_array(self, part: Part) -> np.ndarray:
        if part.integrator is not None:
            return part.integrator.d.array
        w = part.result.get("w")
        return w.x.array if w is not None else np.zeros(part.model.V.dofmap.index_map.size_local)

    # ---- analyses ----------------------------------------------------------------------
    def run(self, out) -> dict:
        analysis = self.scene.structure.analysis
        t0 = time.perf_counter()
        summary = {"dofs": self.num_dofs(), "parts": {}}
        if analysis == "static":
            for part in self.parts:
                summary["parts"][part.name] = self._static(part, out)
            out.probe_row(0.0, self.probe_values())
        elif analysis == "modal":
            for part in self.parts:
                summary["parts"][part.name] = self._modal(part, out)
        elif analysis == "dynamic":
            raise ValueError("a dynamic analysis runs in the time loop of fsi.driver")
        else:
            raise ValueError(f"unknown analysis {analysis!r}")
        first = summary["parts"][self.parts[0].name] if summary["parts"] else {}
        for k in ("max_deflection", "centre_deflection", "frequencies_hz"):
            if k in first:
                summary[k] = first[k]
        summary["structure_time_s"] = time.perf_counter() - t0
        return summary

    def _static(self, part: Part, out) -> dict:
        m = part.model
        t0 = time.perf_counter()
        L, pts = loads_mod.load_terms(m, part.loads)
        if part.plastic is not None:
            return self._static_plastic(part, out, L, pts, t0)
        w = m.solve_static(L, pts)
        part.result["w"] = w
        info = self._describe(part, w)
        info["solve_time_s"] = time.perf_counter() - t0
        self._write(part, out, [(0.0, w)], f"{part.name}.xdmf")
        return info

    def _static_plastic(self, part: Part, out, L, pts, t0) -> dict:
        """The scene loads × λ, λ = 1/load_steps … 1, by Newton with cut-back
        (:func:`fsi.structure.plastic_shell.solve_static`)."""
        from .plastic_shell import solve_static

        s = self.scene.structure
        lams = np.linspace(0.0, 1.0, s.load_steps + 1)[1:]
        w, recs, solver = solve_static(
            part.model,
            part.plastic,
            L,
            lams,
            point_loads=pts,
            rtol=s.newton_rtol,
            atol=s.newton_atol,
            max_it=s.newton_max_it,
            prefix=f"plastic_{part.name}_",
        )
        solver.destroy()
        w.name = "static"
        part.result["w"] = w
        info = self._describe(part, w)
        info["solve_time_s"] = time.perf_counter() - t0
        info["newton_iterations"] = [r.iterations for r in recs]
        info["max_equivalent_plastic_strain"] = part.plastic.max_equivalent_plastic_strain()
        info["yielded_layers"] = part.plastic.plastic_fraction()
        info["dissipated_energy_J"] = part.plastic.dissipated_energy()
        self._write(part, out, [(0.0, w)], f"{part.name}.xdmf")
        return info

    def _describe(self, part: Part, w) -> dict:
        m = part.model
        u = w.x.array.reshape(-1)
        Vu, dmap = m.V.sub(0).collapse()
        U = u[np.asarray(dmap)].reshape(-1, Vu.dofmap.index_map_bs)
        X = Vu.tabulate_dof_coordinates()
        mag = np.linalg.norm(U, axis=1)
        i = int(np.argmax(mag))
        info = {
            "dofs": m.num_dofs(),
            "cells": int(m.mesh.topology.index_map(m.mesh.topology.dim).size_local),
            "cell": m.cell,
            "degree": m.degree,
            "element": m.element.name,
            "max_deflection": float(mag[i]),
            "max_deflection_at": X[i].tolist(),
        }
        centre = X.mean(axis=0)
        j = int(np.argmin(np.linalg.norm(X - centre, axis=1)))
        info["centre_deflection"] = U[j].tolist()
        info["centre"] = X[j].tolist()
        if "top" in part.sm.edges:  # walls: the free top edge
            zt = X[:, 2].max()
            top = np.abs(X[:, 2] - zt) < 1e-9 * max(1.0, zt)
            info["top_max_displacement"] = float(mag[top].max())
        return info

    def _modal(self, part: Part, out) -> dict:
        n = self.scene.structure.modes
        freqs, modes = natural_modes(part.model, n)
        self._write(
            part, out, [(float(k + 1), f) for k, f in enumerate(modes)], f"{part.name}_modes.xdmf"
        )
        return {"dofs": part.model.num_dofs(), "frequencies_hz": freqs.tolist()}

    def _integrator(self, part: Part) -> Newmark:
        """Newmark on the part; a nonlinear part with β = 1/4, γ = 1/2 takes the
        energy-conserving step average (:mod:`fsi.structure.dynamics`: the plain trapezoidal
        rule gains energy and blows up in large-amplitude nonlinear vibration)."""
        s = self.scene.structure
        conserving = part.model.nonlinear and (s.newmark_beta, s.newmark_gamma) == (0.25, 0.5)
        args = (s.time_step, s.newmark_beta, s.newmark_gamma, s.rayleigh_alpha, s.rayleigh_beta)
        args += (s.newton_rtol, s.newton_atol, s.newton_max_it)
        if part.plastic is not None:  # the return mapping inside Newmark's Newton loop
            from .plastic_shell import PlasticNewmark

            return PlasticNewmark(part.model, part.plastic, *args)
        return Newmark(part.model, *args, conserving=conserving)

    def setup_dynamics(self, static: bool = True) -> None:
        """Integrators at the static state of the constant loads and of the pressure set by the
        coupling (`set_pressure`; the hydrostatic initial state), step loads on at t = 0+;
        ``static=False``: from rest undeformed, every load applied suddenly at t = 0."""
        exc = self.scene.excitation
        self._ground = exc is not None and exc.kind != "none"
        for part in self.parts:
            nm = part.integrator = self._integrator(part)
            m = part.model
            const = [ld for ld in part.loads if getattr(ld, "time", "constant") == "constant"]
            d0 = None
            if static and (const or part.pressure is not None or part._point_forces is not None):
                L, pts = loads_mod.load_terms(m, const)
                if part.pressure is not None:
                    L = L + loads_mod.pressure_form(m, part.pressure)
                if part._point_forces is not None:
                    nz = np.flatnonzero(part._point_forces)
                    pts = list(pts) + list(
                        zip(nz.tolist(), part._point_forces[nz].tolist(), strict=True)
                    )
                if part.plastic is not None:  # the plastic static state, history committed
                    from .plastic_shell import solve_static

                    lams = np.linspace(0.0, 1.0, self.scene.structure.load_steps + 1)[1:]
                    part._w0, _, solver = solve_static(m, part.plastic, L, lams, pts)
                    solver.destroy()
                else:
                    part._w0 = m.solve_static(L, pts)  # keep it: .vector wraps its memory
                d0 = part._w0.vector
            part._f_loads = self._load(part)
            part._ground = nm.ground_load(exc.direction) if self._ground else None
            nm.initialise(d0=d0, f0=self._force(part, 0.0))
        self.t = 0.0

    def _force(self, part: Part, t: float) -> PETSc.Vec:
        """f(t): scene loads, the coupling pressure and the ground inertia −M r a_g(t)."""
        f = part._f_loads.copy()
        if part._ground is not None:
            f.axpy(-self.scene.excitation.acceleration(t), part._ground)
        if part.pressure is not None:
            fp = self._pressure_vector(part, bcs=True)
            f.axpy(1.0, fp)
            fp.destroy()
        if part._point_forces is not None:
            f.array[:] += part._point_forces
            dolfinx.fem.petsc.set_bc(f, part.model.bcs)
        return f

    # ---- output ------------------------------------------------------------------------
    def _write(self, part: Part, out, frames, filename: str) -> Path:
        """All ``frames`` (t, w) of a part to OUT/shell/<filename> (+ .h5)."""
        series = ShellSeries(part.model, out.shell_dir, filename)
        try:
            for t, w in frames:
                series.write(t, w)
        finally:
            series.close()
        return series.target

    # ---- coupling interface (fsi.coupling.interface.Structure) ----------------------------
    @property
    def time(self) -> float:
        return self.t

    @property
    def time_step(self) -> float:
        return self.scene.structure.time_step

    def part_names(self) -> list[str]:
        return [p.name for p in self.parts]

    def _wall_cache(self, p: Part):
        if p._wall is None:
            m = p.model
            Vc, _ = m.V.sub(0).sub(0).collapse()
            dofs = [
                np.asarray(m.V.sub(0).sub(c).collapse()[1]) for c in sorted(m.components.values())
            ]
            X = Vc.tabulate_dof_coordinates()
            p._wall = (X, dofs, sorted(m.components, key=m.components.get))
        return p._wall

    def wall_points(self, part: str | None = None) -> np.ndarray:
        """Material points of the mid-surface: the displacement nodes (M,3) of a part."""
        return self._wall_cache(self._part(part))[0].copy()

    def wall_state(self, part: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Current positions X + u and velocities (M,3) of the points of :meth:`wall_points`."""
        p = self._part(part)
        X, dofs, axes = self._wall_cache(p)
        if p.integrator is None:
            self.setup_dynamics()
        nm = p.integrator
        u, v = np.zeros_like(X), np.zeros_like(X)
        for d, ax in zip(dofs, axes, strict=True):
            u[:, AXES[ax]] = nm.d.array[d]
            v[:, AXES[ax]] = nm.v.array[d]
        return X + u, v

    def bind(self, points, part: str | None = None, offset=None) -> Binding:
        """Bind spatial points (M,3) to material points of a flat part: each is projected along
        the reference normal n0 onto the mid-surface (clipped to the part, so points beyond an
        edge follow the edge) and keeps its signed distance d along n0 (``offset``: given
        instead, a number or (M,) array). The fibre through the material point carries it."""
        p = self._part(part)
        m = p.model
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        x = m.mesh.geometry.x
        n0 = np.asarray(m.normal_at(x[0]), dtype=float)
        if m.cell != "interval":
            nc = m.mesh.topology.index_map(m.mesh.topology.dim).size_local
            normals = np.array([m.normal_at(c) for c in x[:: max(1, len(x) // 50)]])
            if nc and np.abs(normals @ n0).min() < 1.0 - 1e-9:
                raise NotImplementedError(
                    f"part {p.name!r}: binding particles to a curved shell is not implemented"
                )
        d = (pts - x[0]) @ n0
        xi = pts - d[:, None] * n0
        xi = np.clip(xi, x.min(axis=0), x.max(axis=0))
        cells = m._cells_at(xi)
        if any(len(c) == 0 for c in cells):
            raise ValueError(f"part {p.name!r}: a bound point found no cell")
        off = d if offset is None else np.broadcast_to(np.asarray(offset, float), d.shape).copy()
        return Binding(
            p.name,
            xi + off[:, None] * n0 + (pts - d[:, None] * n0 - xi),
            xi,
            np.array([c[0] for c in cells], dtype=np.int32),
            off,
            np.tile(n0, (len(xi), 1)),
            np.tile(np.asarray(m.sm.e1_ref(x[:1])[0], float), (len(xi), 1)),
        )

    def pressure_binding(self, part: str | None = None) -> Binding:
        """The dof points of the part's pressure space, bound with the offset t/2 towards the
        liquid: where the wet face is, and so where the fluid pressure is sampled."""
        p = self._pressure_space(self._part(part))
        X = p.pressure.function_space.tabulate_dof_coordinates()
        return self.bind(X, p.name, offset=0.5 * p.thickness)

    def state_arrays(self, predict: float = 0.0) -> dict:
        """(d, v) mixed-space arrays of every part: now, or predicted ``predict`` ahead by the
        Taylor series d + Δt v + Δt²/2 a, v + Δt a (the staggered scheme's wall predictor)."""
        if any(p.integrator is None for p in self.parts):
            self.setup_dynamics()
        out = {}
        for p in self.parts:
            nm, dt = p.integrator, predict
            d = nm.d.array + dt * nm.v.array + 0.5 * dt * dt * nm.a.array
            out[p.name] = (d, nm.v.array + dt * nm.a.array)
        return out

    def surface_state(self, binding: Binding, state=None) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities (M,3) of the bound points: x0 + u(ξ) + d θ(ξ) × n0 for a
        shell (the fibre displacement u + ζ θ × e3, `kinematics`), x0 + U + d β t0 for a beam
        (U + ζ β t, `beam`); ``state`` = (d, v) arrays of the part (default: now)."""
        p = self._part(binding.part)
        if state is None:
            state = self.state_arrays()[p.name]
        u_d, r_d = self._eval_fields(p, state[0], binding)
        u_v, r_v = self._eval_fields(p, state[1], binding)
        d, n0, t0 = binding.offset[:, None], binding.normal, binding.tangent
        if p.model.cell == "interval":  # beam in the x-z plane: U = (u_x, u_z), β scalar

            def lift(u, r):
                full = np.zeros((len(u), 3))
                full[:, 0], full[:, 2] = u[:, 0], u[:, 1]
                return full + d * r[:, :1] * t0

            return binding.x0 + lift(u_d, r_d), lift(u_v, r_v)
        return binding.x0 + u_d + d * np.cross(r_d, n0), u_v + d * np.cross(r_v, n0)

    def _eval_fields(self, p: Part, array: np.ndarray, b: Binding):
        """(u, rotation) at the bound points from a mixed-space array: one sparse product with
        the binding's interpolation matrix (`_interpolation`)."""
        if b.matrix is None:
            b.matrix = self._interpolation(p, b)
        vals = (b.matrix @ array).reshape(-1, len(b.xi)).T  # (M, n_u + n_rot)
        nu = len(p.model.components)
        return vals[:, :nu], vals[:, nu:]

    def _interpolation(self, p: Part, b: Binding):
        """The sparse matrix I ((n_u + n_rot)·M × N) with I @ w = every displacement and
        rotation component at the M bound points, for a mixed-space array w of N dofs.

        Built once per binding by evaluating each basis function of each collapsed scalar
        subspace at the points of the cells in its support (DOLFINx 0.5 has no point
        interpolation matrix), so a coupling step costs one sparse product, not 2(n_u + n_rot)
        `Function.eval` calls."""
        import scipy.sparse as sp

        m = p.model
        npts = len(b.xi)
        by_cell: dict[int, list[int]] = {}
        for i, c in enumerate(b.cells):
            by_cell.setdefault(int(c), []).append(i)
        by_cell = {c: np.asarray(ix) for c, ix in by_cell.items()}
        subs = [(0, c) for c in range(len(m.components))]
        rot = m.V.sub(1)
        nrot = rot.num_sub_spaces
        subs += [(1, c) for c in range(nrot)] if nrot else [(1, None)]
        rows, cols, vals = [], [], []
        for k, (a, c) in enumerate(subs):
            Vs, smap = (m.V.sub(a) if c is None else m.V.sub(a).sub(c)).collapse()
            smap = np.asarray(smap)
            f = fem.Function(Vs)
            support: dict[int, list[int]] = {}
            for cell in by_cell:
                for j in Vs.dofmap.cell_dofs(cell):
                    support.setdefault(int(j), []).append(cell)
            for j, cells in support.items():
                ix = np.concatenate([by_cell[c_] for c_ in cells])
                f.x.array[j] = 1.0
                v = np.asarray(f.eval(b.xi[ix], b.cells[ix])).reshape(-1)
                f.x.array[j] = 0.0
                keep = v != 0.0
                rows.append(k * npts + ix[keep])
                cols.append(np.full(int(keep.sum()), smap[j]))
                vals.append(v[keep])
        n = m.V.dofmap.index_map.size_local * m.V.dofmap.index_map_bs
        return sp.csr_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
            shape=(len(subs) * npts, n),
        )

    def _pressure_space(self, p: Part) -> Part:
        """Create the part's pressure Function once: Lagrange P1/Q1 on the part's mesh. The SPH
        pressure is resolved over 2h = 3 dx, about a cell of the paper's walls, so a higher
        degree only multiplies the sampling points (each sampled at every fluid sub-step)."""
        if p.pressure is None:
            Vp = fem.FunctionSpace(p.model.mesh, ("Lagrange", 1))
            p.pressure = fem.Function(Vp, name="pressure")
            p._pressure_form = fem.form(loads_mod.pressure_form(p.model, p.pressure))
        return p

    def set_pressure(self, values, part: str | None = None) -> None:
        """The wet-face pressure [Pa] at the dofs of the pressure space (`pressure_binding`)."""
        p = self._pressure_space(self._part(part))
        p.pressure.x.array[:] = values
        p.pressure.x.scatter_forward()

    def apply_pressure(self, p, part: str | None = None) -> None:
        """Set the wall pressure from a DOLFINx Function on the part's mesh or a callable
        x (3,N) -> p (N,), interpolated into the pressure space."""
        prt = self._pressure_space(self._part(part))
        prt.pressure.interpolate(p)
        prt.pressure.x.scatter_forward()

    def set_point_forces(self, forces, binding: Binding) -> None:
        """Forces (M,3) [N] acting at bound points, as consistent nodal loads: the transpose of
        the binding's interpolation. The points move as x = x0 + u(ξ) + d θ(ξ) × n0, so the
        virtual work F·δx gives f_u = Iᵀ F and f_θ = Iᵀ (d n0 × F) (beam: f_β = Iᵀ (d t0·F)),
        and the power the forces put into the structure is Σ F·v of the points, exactly: what
        the fluid's particles receive back (fsi.coupling, load = "particle_force")."""
        p = self._part(binding.part)
        if binding.matrix is None:
            binding.matrix = self._interpolation(p, binding)
        F = np.asarray(forces, dtype=float)
        d = binding.offset
        if p.model.cell == "interval":
            g = [F[:, 0], F[:, 2], d * np.sum(binding.tangent * F, axis=1)]
        else:
            mom = d[:, None] * np.cross(binding.normal, F)
            g = [F[:, 0], F[:, 1], F[:, 2], mom[:, 0], mom[:, 1], mom[:, 2]]
        p._point_forces = binding.matrix.T @ np.concatenate(g)
        p._point_resultant = F.sum(axis=0)

    def _pressure_vector(self, p: Part, bcs: bool) -> PETSc.Vec:
        """f_fs = −Q·P (eqs. 26, 28): the assembled −∫ p e3·δu dA of the current pressure."""

        fp = dolfinx.fem.petsc.assemble_vector(p._pressure_form)
        fp.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        if bcs:
            dolfinx.fem.petsc.set_bc(fp, p.model.bcs)
        return fp

    def interface_force(self, part: str | None = None) -> dict:
        """Resultant [N] (3,) of the interface load: ``nodal`` the sum of the nodal forces −Q·P
        over every node (the supports' rows included), ``integral`` ∫ −p e3 dA; equal to
        round-off since the shape functions sum to one."""
        p = self._part(part)
        if p.pressure is None and p._point_forces is None:
            return {"nodal": np.zeros(3), "integral": np.zeros(3)}
        arr = np.zeros(p.model.V.dofmap.index_map.size_local * p.model.V.dofmap.index_map_bs)
        if p.pressure is not None:
            fp = self._pressure_vector(p, bcs=False)
            arr += fp.array
            fp.destroy()
        if p._point_forces is not None:
            arr += p._point_forces
        X, dofs, axes = self._wall_cache(p)
        nodal = np.zeros(3)
        for dd, ax in zip(dofs, axes, strict=True):
            nodal[AXES[ax]] = arr[dd].sum()
        integral = np.zeros(3) if p._point_forces is None else p._point_resultant.copy()
        if p.pressure is not None:
            if p._resultant_forms is None:
                e3 = p.model.e3
                comps = [e3[i] for i in range(e3.ufl_shape[0])]
                p._resultant_forms = [fem.form(-p.pressure * c * p.model.dx_load) for c in comps]
            vals = [fem.assemble_scalar(f) for f in p._resultant_forms]
            for ax in axes:
                integral[AXES[ax]] += vals[p.model.components[ax]]
        return {"nodal": nodal, "integral": integral}

    def advance(self, dt: float) -> float:
        """One Newmark step of every part (``dt`` must equal structure.time_step)."""
        if any(p.integrator is None for p in self.parts):
            self.setup_dynamics()
        for p in self.parts:
            if abs(dt - p.integrator.dt) > 1e-12 * dt:
                raise ValueError(
                    f"advance(dt={dt}) but the integrator was built for {p.integrator.dt}"
                )
            f = self._force(p, self.t + dt)
            p.integrator.step(f)
            f.destroy()
        self.t += dt
        return self.t

    def save_state(self):
        """Everything that evolves (set up first if needed): exact round trip."""
        if any(p.integrator is None for p in self.parts):
            self.setup_dynamics()
        pressures = {
            p.name: p.pressure.x.array.copy() for p in self.parts if p.pressure is not None
        }
        points = {
            p.name: (p._point_forces.copy(), p._point_resultant.copy())
            for p in self.parts
            if p._point_forces is not None
        }
        parts = {p.name: p.integrator.state() for p in self.parts}
        return {"t": self.t, "parts": parts, "pressure": pressures, "point_forces": points}

    def restore_state(self, s) -> None:
        if any(p.integrator is None for p in self.parts):
            self.setup_dynamics()
        self.t = s["t"]
        for p in self.parts:
            p.integrator.restore(s["parts"][p.name])
            if p.name in s.get("pressure", {}):
                self.set_pressure(s["pressure"][p.name], p.name)
            if p.name in s.get("point_forces", {}):
                f, r = s["point_forces"][p.name]
                p._point_forces, p._point_resultant = f.copy(), r.copy()


@dataclass
class Binding:
    """Spatial points bound to material points of a part: their reference positions ``x0``
    (M,3), the material points ξ (M,3) on the mid-surface in cells ``cells``, the signed
    distance ``offset`` (M,) along the reference normal ``normal`` (M,3, towards the liquid)
    and the reference tangent ``tangent`` (M,3; the beam's axis). A point beyond an edge keeps
    its tangential distance from ξ and moves with the fibre at ξ."""

    part: str
    x0: np.ndarray
    xi: np.ndarray
    cells: np.ndarray
    offset: np.ndarray
    normal: np.ndarray
    tangent: np.ndarray
    matrix: object = None  # the sparse interpolation matrix, built on first use


def hydrostatic_load(density: float, gravity: float, level: float, axis: str = "z") -> _Hydro:
    """A hydrostatic load object usable wherever a scene ``Load`` is (studies, tests)."""
    return _Hydro(density, gravity, level, axis)


__all__ = ["AXES", "Binding", "Part", "ShellSolver", "hydrostatic_load"]
