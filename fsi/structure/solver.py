"""``ShellSolver(scene)``: the structure alone (plates, shells, tank walls), for the runner.

One :class:`Part` per ``[[shell]]`` and per ``[[wall]]`` of the scene, each its own mesh and
:class:`~fsi.structure.shell.ShellModel`. ``run(out, progress)`` performs
``scene.structure.analysis``:

- ``static``: K w = f for the scene loads; writes OUT/shell/<part>.xdmf (+ .h5) with
  displacement and rotation (P1) and the stress resultants (membrane forces, bending moments,
  shear forces; DG0, local cell frame) and one probe row at t = 0;
- ``modal``: ``structure.modes`` frequencies (SLEPc) and mode shapes (OUT/shell/<part>_modes.xdmf,
  "time" = mode number);
- ``dynamic``: Newmark from the static state of the ``time = "constant"`` loads, ``"step"``
  loads applied at t = 0+, base acceleration ``excitation`` as -M r a_g(t); snapshots every
  ``output.interval``, displacement probes every ``output.probe_interval`` (0: every step).

``structure.numerics.geometry = "nonlinear"``: every part is the total-Lagrangian shell (or the
geometrically exact beam) of :mod:`fsi.structure.shell` / :mod:`fsi.structure.beam`; statics
by Newton with 10 load increments (:mod:`fsi.structure.newton`), dynamics by Newton–Newmark
with the nonlinear internal force (:mod:`fsi.structure.dynamics`, energy-conserving step average
at β = 1/4, γ = 1/2). ``"linear"`` keeps the one factorised matrix.
Curved [[shell]] kinds ``cylinder``, ``cylindrical_panel``, ``hemisphere``: quadratic gmsh
meshes (:mod:`fsi.structure.meshing`), axis z, base z = 0.

2D scenes: every part is a Timoshenko beam in the x–z plane (:mod:`fsi.structure.beam`): a
wall x-/x+ is vertical (ends "bottom", "top"), a rectangle shell lies along x (ends "x0", "x1").

Walls: with a tank and a fluid in the scene, a wall carries the hydrostatic pressure of the
liquid at rest (ρ g max(fill_depth - z, 0)), the fake partner of the coupling.

Coupling interface (design.md): ``wall_points``, ``wall_state``, ``apply_pressure``, ``advance``,
``save_state``, ``restore_state`` (on the first part, or the part named ``part``).
"""

from __future__ import annotations

import logging
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from dolfinx import fem, io
from mpi4py import MPI
from petsc4py import PETSc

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
    # caches filled on first use
    _probes: list | None = None  # (name, component, position, cells)
    _u_probe: tuple | None = None  # (collapsed displacement Function, dof map)
    _wall: tuple | None = None  # (points, dof maps per component, axis names)
    _f_loads: PETSc.Vec | None = None  # assembled scene loads
    _ground: PETSc.Vec | None = None  # M r of the base excitation
    _w0: fem.Function | None = None  # static initial state (kept alive for its vector)
    _pressure_form: fem.FormMetaClass | None = None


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


def _wall_part(wall, scene, element) -> Part:
    tank = scene.tank
    if tank is None:
        raise ValueError("a [[wall]] needs a [tank] for its size")
    if wall.mesh_file is not None:  # its pressure side is the inside of the tank, as generated
        sm = meshing.from_file(wall.mesh_file, normal=meshing.INWARD[wall.side])
    else:
        sm = meshing.tank_wall(
            wall.side, tank.length, tank.width, tank.height, wall.elements, wall.cell
        )
    m = _model(sm, wall, dict(wall.supports), scene, element)
    lds = []
    if scene.fluid is not None:
        lds.append(_Hydro(scene.fluid.density, scene.fluid.gravity, tank.fill_depth))
    return Part(wall.side, sm, m, lds)


def _beam_shell_part(shell, scene, element) -> Part:
    """2D scene: a [[shell]] rectangle is a beam along x (0..lx, z = 0), ends x0 and x1."""
    if shell.kind != "rectangle":
        raise NotImplementedError("in a 2D scene a [[shell]] must be a rectangle (a beam)")
    sm = meshing.line((0, 0, 0), (shell.lx, 0, 0), shell.nx, ("x0", "x1"), normal=(0, 0, 1))
    supports = {k: v for k, v in shell.edges.items() if k in ("x0", "x1")}
    m = _model(sm, shell, supports, scene, element, BeamModel)
    return Part(shell.name, sm, m, list(shell.loads))


def _beam_wall_part(wall, scene, element) -> Part:
    """2D scene: a wall x- / x+ is a vertical Timoshenko beam (``wall.elements`` cells)."""
    tank = scene.tank
    x0 = 0.0 if wall.side == "x-" else tank.length
    nrm = (1.0, 0, 0) if wall.side == "x-" else (-1.0, 0, 0)
    sm = meshing.line((x0, 0, 0), (x0, 0, tank.height), wall.elements, ("bottom", "top"), nrm)
    supports = {k: v for k, v in wall.supports.items() if k in ("bottom", "top")}
    m = _model(sm, wall, supports, scene, element, BeamModel)
    lds = []
    if scene.fluid is not None:
        lds.append(_Hydro(scene.fluid.density, scene.fluid.gravity, tank.fill_depth))
    return Part(wall.side, sm, m, lds)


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

    def __init__(self, scene):
        self.scene = scene
        element = _element(scene)
        if scene.dimension == 2:
            self.parts = [_beam_shell_part(s, scene, element) for s in scene.shells]
            self.parts += [_beam_wall_part(w, scene, element) for w in scene.walls]
        else:
            self.parts = [_shell_part(s, scene, element) for s in scene.shells]
            self.parts += [_wall_part(w, scene, element) for w in scene.walls]
        if not self.parts:
            raise ValueError("the scene has no [[shell]] or [[wall]]")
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
        sel = [ld for ld in part.loads if getattr(ld, "time", "constant") in which]
        L, pts = loads_mod.load_terms(part.model, sel)
        if part.pressure is not None:
            L = L + loads_mod.pressure_form(part.model, part.pressure)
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
    def run(self, out, progress=None) -> dict:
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
            summary.update(self._dynamic(out, progress))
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
        w = m.solve_static(L, pts)
        part.result["w"] = w
        info = self._describe(part, w)
        info["solve_time_s"] = time.perf_counter() - t0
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
        return Newmark(
            part.model,
            s.time_step,
            s.newmark_beta,
            s.newmark_gamma,
            s.rayleigh_alpha,
            s.rayleigh_beta,
            s.newton_rtol,
            s.newton_atol,
            s.newton_max_it,
            conserving=conserving,
        )

    def setup_dynamics(self) -> None:
        """Integrators at the static state of the constant loads, step loads on at t = 0+."""
        exc = self.scene.excitation
        self._ground = exc is not None and exc.kind != "none"
        for part in self.parts:
            nm = part.integrator = self._integrator(part)
            m = part.model
            d0 = None
            if any(getattr(ld, "time", "constant") == "constant" for ld in part.loads):
                L, pts = loads_mod.load_terms(
                    m, [ld for ld in part.loads if getattr(ld, "time", "constant") == "constant"]
                )
                part._w0 = m.solve_static(L, pts)  # keep it: .vector wraps its memory
                d0 = part._w0.vector
            part._f_loads = self._load(part)
            part._ground = nm.ground_load(exc.direction) if self._ground else None
            nm.initialise(d0=d0, f0=self._force(part, 0.0))
        self.t = 0.0

    def _force(self, part: Part, t: float) -> PETSc.Vec:
        f = part._f_loads.copy()
        if part._ground is not None:
            f.axpy(-self.scene.excitation.acceleration(t), part._ground)
        return f

    def _dynamic(self, out, progress) -> dict:
        sc = self.scene
        self.setup_dynamics()
        dt, T = sc.structure.time_step, sc.duration
        n_steps = int(round(T / dt))
        snap_every = max(1, int(round(sc.output.interval / dt)))
        probe_every = (
            max(1, int(round(sc.output.probe_interval / dt))) if sc.output.probe_interval else 1
        )
        series = {p.name: ShellSeries(p.model, out.shell_dir, f"{p.name}.xdmf") for p in self.parts}
        for p in self.parts:
            series[p.name].write(0.0, p.integrator.function("d"))
        out.probe_row(0.0, self.probe_values())
        e0 = {p.name: p.integrator.energies() for p in self.parts}
        t0 = time.perf_counter()
        k = 0
        try:
            for k in range(1, n_steps + 1):
                self.advance(dt)
                if k % probe_every == 0:
                    out.probe_row(self.t, self.probe_values())
                if k % snap_every == 0:
                    for p in self.parts:
                        series[p.name].write(self.t, p.integrator.function("d"))
                if progress is not None:
                    progress(self.t, k)
        finally:  # an interrupted run keeps the snapshots written so far
            for s_ in series.values():
                s_.close()
        wall = time.perf_counter() - t0
        parts = {}
        for p in self.parts:
            e = p.integrator.energies()
            parts[p.name] = {
                "dofs": p.model.num_dofs(),
                "energy_initial": e0[p.name],
                "energy_final": e,
                "newton_iterations": p.integrator.newton_its,
            }
        return {
            "steps": k,
            "time_step_s": dt,
            "step_time_s": wall / max(k, 1),
            "parts": parts,
        }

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

    # ---- coupling interface --------------------------------------------------------------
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
        """Material points of the wet surface: the displacement nodes (M,3) of a part."""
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

    def apply_pressure(self, p, part: str | None = None) -> None:
        """Set the wall pressure: a DOLFINx Function on the part's mesh, or a callable
        x (3,N) -> p (N,) interpolated into P1. Added to the scene loads by :meth:`advance`."""
        prt = self._part(part)
        if prt.pressure is None:
            Vp = fem.FunctionSpace(prt.model.mesh, ("Lagrange", 1))
            prt.pressure = fem.Function(Vp, name="pressure")
            prt._pressure_form = fem.form(loads_mod.pressure_form(prt.model, prt.pressure))
        prt.pressure.interpolate(p)  # a Function on the same mesh, or a callable
        prt.pressure.x.scatter_forward()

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
            if p.pressure is not None:
                import dolfinx.fem.petsc

                fp = dolfinx.fem.petsc.assemble_vector(p._pressure_form)
                fp.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
                dolfinx.fem.petsc.set_bc(fp, p.model.bcs)
                f.axpy(1.0, fp)
                fp.destroy()
            p.integrator.step(f)
            f.destroy()
        self.t += dt
        return self.t

    def save_state(self):
        return {"t": self.t, "parts": {p.name: p.integrator.state() for p in self.parts}}

    def restore_state(self, s) -> None:
        self.t = s["t"]
        for p in self.parts:
            p.integrator.restore(s["parts"][p.name])


class ShellSeries:
    """An XDMF + HDF5 time series written in a temporary folder of ``shell_dir`` and renamed
    into place by :meth:`close` (both files keep their names, so the .xdmf still finds its .h5;
    a crashed run leaves only the hidden temporary folder, never a half-written .xdmf)."""

    def __init__(self, model, shell_dir, filename: str):
        self.model = model
        self.target = Path(shell_dir) / filename
        self.tmpdir = Path(tempfile.mkdtemp(prefix=".tmp-", dir=shell_dir))
        self.file = io.XDMFFile(MPI.COMM_WORLD, str(self.tmpdir / filename), "w")
        self.file.write_mesh(model.mesh)

    def write(self, t: float, w) -> None:
        for g in self.model.output_functions(w):
            self.file.write_function(g, t)

    def close(self) -> None:
        if self.file is None:
            return
        self.file.close()
        self.file = None
        try:
            for src in self.tmpdir.iterdir():
                src.replace(self.target.parent / src.name)
        finally:
            shutil.rmtree(self.tmpdir, ignore_errors=True)


def hydrostatic_load(density: float, gravity: float, level: float, axis: str = "z") -> _Hydro:
    """A hydrostatic load object usable wherever a scene ``Load`` is (studies, tests)."""
    return _Hydro(density, gravity, level, axis)


__all__ = ["AXES", "Part", "ShellSeries", "ShellSolver", "hydrostatic_load"]
