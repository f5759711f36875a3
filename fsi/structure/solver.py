"""``ShellSolver(scene)``: the structure of a scene (plates, shells, tank walls) for the runner
and the coupling; one :class:`~fsi.structure.parts.Part` per ``[[shell]]`` and per ``[[wall]]``
(:mod:`fsi.structure.parts`), ``fake_fluid=True`` loading the walls with the liquid at rest
instead of a coupling's pressure.

- ``run(out)``: the static or modal analysis (:mod:`fsi.structure.analyses`);
- ``dynamic`` (driven by the time loop of :mod:`fsi.driver`, one `advance` a step): Newmark
  from the static state of the ``time = "constant"`` loads, ``"step"`` loads applied at t = 0+,
  base acceleration ``excitation`` as -M r a_g(t). ``structure.numerics.geometry =
  "nonlinear"``: Newton–Newmark with the nonlinear internal force (:mod:`fsi.structure.
  dynamics`, energy-conserving step average at β = 1/4, γ = 1/2); ``"linear"`` keeps the one
  factorised matrix. The load vector of a step and the pressure's are allocated once per part
  and re-assembled in place;
- probes: :mod:`fsi.structure.probes`.

Coupling interface (`fsi.coupling.interface.Structure`): ``time``, ``time_step``, ``bind``,
``pressure_binding``, ``state_arrays``, ``surface_state``, ``set_pressure``,
``set_point_forces``, ``interface_force``, ``setup_dynamics`` (the static initial state under
the pressure set), ``advance``, ``save_state``/``restore_state``
(:mod:`fsi.structure.binding` for the bound points); ``wall_points``/``wall_state``/
``apply_pressure`` for simple partners.

PETSc options prefixes of the solves: :mod:`fsi.structure.linear_solvers`.
"""

from __future__ import annotations

import dolfinx.fem.petsc
import numpy as np
from dolfinx import fem
from petsc4py import PETSc

from . import analyses, parts, probes
from . import binding as bound
from . import loads as loads_mod
from .binding import Binding
from .meshing import AXES
from .parts import Part


class ShellSolver:
    """The structure of a scene (see the module docstring)."""

    def __init__(self, scene, *, fake_fluid: bool = False):
        self.scene = scene
        self.parts = parts.build_parts(scene, fake_fluid)
        self.t = 0.0

    def _part(self, name: str | None) -> Part:
        return parts.find(self.parts, name)

    def num_dofs(self) -> int:
        return sum(p.model.num_dofs() for p in self.parts)

    def probe_values(self) -> dict[str, float]:
        """Displacement probes: u at the probe position (interpolated in its cell)."""
        return probes.probe_values(self.parts)

    # ---- analyses ----------------------------------------------------------------------
    def run(self, out) -> dict:
        """``scene.structure.analysis`` "static" or "modal" (:func:`analyses.run`)."""
        return analyses.run(self.scene, self.parts, out)

    def _static(self, part: Part, out) -> dict:
        return analyses.static(part, self.scene, out)

    def _describe(self, part: Part, w) -> dict:
        return analyses.describe(part, w)

    def setup_dynamics(self, static: bool = True) -> None:
        """Integrators at the static state of the constant loads and of the pressure set by the
        coupling (`set_pressure`; the hydrostatic initial state), step loads on at t = 0+;
        ``static=False``: from rest undeformed, every load applied suddenly at t = 0."""
        exc = self.scene.excitation
        ground = exc is not None and exc.kind != "none"
        for part in self.parts:
            nm = part.integrator = analyses.integrator(part, self.scene.structure)
            w0 = analyses.initial_state(part, self.scene) if static else None
            sel = [
                ld for ld in part.loads if getattr(ld, "time", "constant") in ("constant", "step")
            ]
            L, pts = loads_mod.load_terms(part.model, sel)
            part._f_loads = part.model.assemble_vector(L, pts)
            part._ground = {a: nm.ground_load(a) for a in exc.axes} if ground else None
            nm.initialise(d0=None if w0 is None else w0.vector, f0=self._force(part, 0.0))
        self.t = 0.0

    def _force(self, part: Part, t: float) -> PETSc.Vec:
        """f(t): scene loads, the coupling pressure, the point forces and the ground inertia
        −M r a_g(t), assembled into the part's one load vector."""
        f = part._f
        if f is None:
            f = part._f = part._f_loads.duplicate()
        part._f_loads.copy(f)
        if part._ground is not None:
            a_g = dict(zip("xyz", self.scene.excitation.acceleration_vector(t), strict=True))
            for axis, load in part._ground.items():
                f.axpy(-a_g[axis], load)
        if part.pressure is not None:
            f.axpy(1.0, self._pressure_vector(part, bcs=True))
        if part._point_forces is not None:
            f.array[:] += part._point_forces
            dolfinx.fem.petsc.set_bc(f, part.model.bcs)
        return f

    def _pressure_vector(self, p: Part, bcs: bool) -> PETSc.Vec:
        """f_fs = −Q·P (eqs. 26, 28): the assembled −∫ p e3·δu dA of the current pressure, in
        the part's one pressure vector."""
        if p.follower is not None and p.integrator is not None:  # (fsi.structure.wet_parts)
            p.follower.x.array[:] = p.integrator.d.array
        fp = p._fp
        if fp is None:
            fp = p._fp = dolfinx.fem.petsc.create_vector(p._pressure_form)
        with fp.localForm() as lf:
            lf.set(0.0)
        dolfinx.fem.petsc.assemble_vector(fp, p._pressure_form)
        fp.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        if bcs:
            dolfinx.fem.petsc.set_bc(fp, p.model.bcs)
        return fp

    def advance(self, dt: float) -> float:
        """One Newmark step of every part (``dt`` must equal structure.time_step)."""
        if any(p.integrator is None for p in self.parts):
            self.setup_dynamics()
        for p in self.parts:
            if abs(dt - p.integrator.dt) > 1e-12 * dt:
                raise ValueError(
                    f"advance(dt={dt}) but the integrator was built for {p.integrator.dt}"
                )
            p.integrator.step(self._force(p, self.t + dt))
        self.t += dt
        return self.t

    # ---- coupling interface (fsi.coupling.interface.Structure) ----------------------------
    @property
    def time(self) -> float:
        return self.t

    @property
    def time_step(self) -> float:
        return self.scene.structure.time_step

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

    def bind(self, points, part: str | None = None, offset=None, patch=None) -> Binding:
        """Bind spatial points (M,3) to material points of a part, each standing for the
        square of side ``patch`` about its foot if given (:func:`fsi.structure.binding.bind`)."""
        return bound.bind(self._part(part), points, offset, patch)

    def pressure_binding(self, part: str | None = None) -> Binding:
        """The dof points of the part's pressure space, bound with the offset t/2 towards the
        liquid: where the wet face is, and so where the fluid pressure is sampled."""
        p = self._pressure_space(self._part(part))
        X = p.pressure.function_space.tabulate_dof_coordinates()
        return self.bind(X, p.name, offset=p.wet_offset)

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

    def surface_state(self, binding, state=None) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities (M,3) of the bound points (:func:`fsi.structure.binding.
        surface_state`); ``state`` = (d, v) arrays of the part (default: now; v None: the
        positions only)."""
        p = self._part(binding.part)
        if state is None:
            state = self.state_arrays()[p.name]
        return bound.surface_state(p, binding, state)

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
        """Forces (M,3) [N] acting at bound points, as consistent nodal loads
        (:func:`fsi.structure.binding.point_loads`): the power they put into the structure is
        Σ F·v of the points, exactly what the fluid's particles receive back (fsi.coupling,
        load = "particle_force")."""
        p = self._part(binding.part)
        p._point_forces, p._point_resultant = bound.point_loads(p, binding, forces)

    def interface_force(self, part: str | None = None) -> dict:
        """Resultant [N] (3,) of the interface load: ``nodal`` the sum of the nodal forces −Q·P
        over every node (the supports' rows included), ``integral`` ∫ −p e3 dA; equal to
        round-off since the shape functions sum to one."""
        p = self._part(part)
        if p.pressure is None and p._point_forces is None:
            return {"nodal": np.zeros(3), "integral": np.zeros(3)}
        arr = np.zeros(p.model.V.dofmap.index_map.size_local * p.model.V.dofmap.index_map_bs)
        if p.pressure is not None:
            arr += self._pressure_vector(p, bcs=False).array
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
        parts_ = {p.name: p.integrator.state() for p in self.parts}
        return {"t": self.t, "parts": parts_, "pressure": pressures, "point_forces": points}

    def restore_state(self, state) -> None:
        if any(p.integrator is None for p in self.parts):
            self.setup_dynamics()
        self.t = state["t"]
        for p in self.parts:
            p.integrator.restore(state["parts"][p.name])
            if p.name in state.get("pressure", {}):
                self.set_pressure(state["pressure"][p.name], p.name)
            if p.name in state.get("point_forces", {}):
                f, r = state["point_forces"][p.name]
                p._point_forces, p._point_resultant = f.copy(), r.copy()


__all__ = ["AXES", "Binding", "Part", "ShellSolver"]
