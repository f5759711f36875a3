"""Elasto-plastic shell (and 2D beam) on the linear kinematics, in DOLFINx quadrature spaces.

The membrane and bending resultants of :class:`~fsi.structure.shell.ShellModel` (or
:class:`~fsi.structure.beam.BeamModel`) come from the layered plastic section
(:mod:`fsi.structure.layered`) at the quadrature points of the membrane/bending rule; the
transverse shear (reduced, MITC or full, as the element chooses) and the drilling term stay
elastic. With the generalised strains g = (e11, e22, 2e12, k11, k22, 2k12) of the shell
(g = (ε, κ) of the beam) and their resultants S = (N, M), the residual and its consistent
tangent are

    R(w; v) = ∫ S_q · g(v) dx_q + a_el(w, v) − λ f(v),
    J(dw, v) = ∫ g(dw) · D_q g(v) dx_q + a_el(dw, v),

S_q and D_q being Functions of a ``Quadrature`` element (the ffcx "default" scheme of the same
degree as the measure dx_q, so each dof is one integration point). :meth:`PlasticShell.update`
evaluates g(w) at every point (one ``fem.Expression`` over all cells), runs the compiled
section kernel from the committed history and fills S_q and D_q: the hook ``update(w)`` of
:class:`fsi.structure.newton.NewtonSolver`, with ``commit()`` and ``rollback()`` after a
converged or a cut increment. Static Newton with load stepping: :func:`solve_static`.

Large rotations (a model with ``geometry = "nonlinear"``, total Lagrangian): g(w) are the
Green–Lagrange membrane strain and the bending strain of
:class:`~fsi.structure.kinematics.NonlinearKinematics` (the shell) or Reissner's strains (B1)
of :class:`~fsi.structure.beam.BeamModel`, each layer strains by E(ζ) = e + ζ k in the
material (convected) frame, and its stress is the work-conjugate second Piola–Kirchhoff
stress of the same return mapping: small strains with large rotations, where the additive
split E = Eᵉ + Eᵖ with a constant elastic C is the standard extension of the small-strain law
(Simo & Hughes, *Computational Inelasticity*, 1998, §9.1, a hyperelastic St Venant–Kirchhoff
response plus plastic flow on E; Crisfield, vol. 2, 1997, §18.4). The virtual strain is the
derivative δg = ∂g/∂w [v] at the current w, the shear and drilling terms stay elastic
(their energy ½ Q·γ + ½ m_d ε_d of the nonlinear strains), and the consistent tangent gains
the geometric term:

    R(w; v) = ∫ S_q · δg(w; v) dx_q + DΠ_el(w)[v] − λ f(v),
    J(dw, v) = ∫ δg(w; dw) · D_q δg(w; v) + S_q · Δδg(w; dw, v) dx_q + D²Π_el(w)[dw, v].

At w = 0 δg is the linear g and Δδg vanishes: the linear plastic model is the tangent of this
one at rest, and both have the same collapse loads where the rotations stay small. The beam's
section takes the reduced rule of its axial strain (the P_p beam's curvature β' is integrated
exactly by it, and its axial term is free of membrane locking when bent into an arc, as in the
elastic beam); the shell's keeps the bending rule (a reduced rule gives Q2 bending spurious
modes).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import basix
import dolfinx.fem.petsc
import numpy as np
import ufl
from dolfinx import fem
from petsc4py import PETSc

from .beam import BeamModel
from .dynamics import Newmark, State
from .forms import compile_form
from .layered import DEFAULT_POINTS, LayeredSection
from .newton import NewtonDivergence, NewtonSolver
from .plasticity import HillPlasticity

log = logging.getLogger(__name__)

#: converged when ‖R‖ ≤ LOAD_ATOL × ‖f(λ = 1)‖ at the latest (see :func:`solve_static`)
LOAD_ATOL = 1e-8


class PlasticShell:
    """The plastic part of a shell or beam model (see the module docstring).

    ``model``: a ShellModel or BeamModel (its E, ν, t); ``yield_stress`` σ_y [Pa],
    ``hardening`` A [Pa], ``alpha`` (α1, α2, α12, α3); ``n_z`` thickness points of ``rule``;
    ``mode``: "plane_stress" (shells; the beam as a wide strip in cylindrical bending, ε22 = 0)
    or "uniaxial" (beam only: a narrow beam, σ22 = 0).
    """

    def __init__(
        self,
        model,
        yield_stress: float,
        hardening: float = 0.0,
        alpha=(1.0, 1.0, 1.0, 1.0),
        n_z: int = DEFAULT_POINTS,
        rule: str = "lobatto",
        mode: str = "plane_stress",
    ):
        self.model = m = model
        self.beam = isinstance(model, BeamModel)
        if mode == "uniaxial" and not self.beam:
            raise ValueError("mode 'uniaxial' (a narrow beam) is for the beam model only")
        E, nu, t = (float(c.value) for c in (m.mat.E, m.mat.nu, m.mat.t))
        self.material = HillPlasticity(E, nu, yield_stress, hardening, tuple(alpha))
        msh = m.mesh
        self.nonlinear = bool(getattr(m, "nonlinear", False))
        rules = m.element.degrees(m.degree, m.cell, getattr(m, "curved", False) or self.nonlinear)
        # one rule for N and M (the layers couple them); see the module docstring
        self.degree = q = rules["membrane" if (self.beam and self.nonlinear) else "bending"]
        cell = msh.ufl_cell()
        self.nc = nc = 2 if self.beam else 6
        Se = ufl.VectorElement("Quadrature", cell, q, dim=nc, quad_scheme="default")
        De = ufl.TensorElement("Quadrature", cell, q, shape=(nc, nc), quad_scheme="default")
        Ee = ufl.FiniteElement("Quadrature", cell, q, quad_scheme="default")
        self.VS, self.VD = fem.FunctionSpace(msh, Se), fem.FunctionSpace(msh, De)
        self.VE = fem.FunctionSpace(msh, Ee)
        self.S = fem.Function(self.VS, name="resultants")
        self.D = fem.Function(self.VD, name="section_tangent")
        self.dx = ufl.dx(
            domain=msh, metadata={"quadrature_degree": q, "quadrature_scheme": "default"}
        )
        self.cells = np.arange(msh.topology.index_map(msh.topology.dim).size_local, dtype=np.int32)
        # the points of the Quadrature element: the rule ffcx builds for scheme "default"
        pts, _ = basix.make_quadrature(
            basix.quadrature.string_to_type("default"), basix.cell.string_to_type(m.cell), q
        )
        self.n_qp = len(pts)
        self._dofs = self.VS.dofmap.list.array.reshape(len(self.cells), self.n_qp)
        self._edofs = self.VE.dofmap.list.array.reshape(len(self.cells), self.n_qp)
        self.w = None  # the Function the strain expression was compiled for
        self._expr = None
        self._pts = pts
        nq = len(self.cells) * self.n_qp
        self.section = LayeredSection(
            self.material, t, nq, n_z=n_z, rule=rule, mode=mode if self.beam else "plane_stress"
        )
        self._e, self._k = np.zeros((nq, 3)), np.zeros((nq, 3))
        self._density = fem.Function(self.VE)  # an energy density at the points
        self._density_form = fem.form(self._density * self.dx)  # its integral, compiled once
        self._rest = None  # (w, compiled ½ a_el(w, w)) of `elastic_energy`
        self._eps_p = None  # the P1 output Function of `equivalent_plastic_strain`
        m.plastic = self  # the model's output fields then include ε̄p

    # ---- generalised strains and forms --------------------------------------------------
    def gen_strain(self, w):
        """g(w): (e11, e22, 2 e12, k11, k22, 2 k12) of the shell, (ε, κ) of the beam."""
        s = self.model.strains(w)
        if self.beam:
            return ufl.as_vector([s[0], s[1]])
        e, k = s[0], s[1]
        return ufl.as_vector([e[0, 0], e[1, 1], 2 * e[0, 1], k[0, 0], k[1, 1], 2 * k[0, 1]])

    def virtual_strain(self, w, v):
        """δg(w; v): g(v) of the linear model; under large rotations the derivative of g(w) at
        the Function ``w`` in the direction ``v`` (a test or trial function)."""
        if not self.nonlinear:
            return self.gen_strain(v)
        return ufl.derivative(self.gen_strain(w), w, v)

    def rest_energy(self, w):
        """Π_el(w): the elastic transverse shear and drilling energy of the nonlinear strains
        of the Function ``w`` (the rules of the elastic model's energy), and the twist
        penalty of hard curved edges (:meth:`~fsi.structure.shell.ShellModel.twist_form`)."""
        m = self.model
        if self.beam:
            g = m.strains_nl(w)[2]
            return 0.5 * m.stresses(w)[2] * g * m.dx["shear"]
        _, _, g, d = m.strains_nl(w)
        rest = (
            0.5 * m.mat.drilling(d) * d * m.dx["bending"]
            + 0.5 * ufl.inner(m.mat.shear(g), g) * m.dx["shear"]
        )
        return m.with_twist(rest, w)

    def elastic_rest(self, w, v):
        """a_el(w, v): the elastic transverse shear (and drilling) energy of the element, and
        the twist penalty of hard curved edges."""
        m = self.model
        if self.beam:
            Q = m.stresses(w)[2]
            return Q * m.strains(v)[2] * m.dx["shear"]
        _, _, Q, md = m.stresses(w)
        _, _, g, d = m.strains(v)
        a = m.with_twist(md * d * m.dx["membrane"], w, v)
        if m.element.shear == "mitc":
            return a + m._mitc_shear(w, v)
        return a + ufl.inner(Q, g) * m.dx["shear"]

    def residual_form(self, w):
        """Internal virtual work ∫ S_q·g(v) dx_q + a_el(w, v) of the Function ``w``."""
        v = ufl.TestFunction(self.model.V)
        layers = ufl.inner(self.S, self.virtual_strain(w, v)) * self.dx
        if self.nonlinear:
            return layers + ufl.derivative(self.rest_energy(w), w, v)
        return layers + self.elastic_rest(w, v)

    def tangent_form(self, w=None):
        """The consistent tangent (module docstring) from D_q (and, under large rotations, S_q
        and the Function ``w`` of :meth:`residual_form`, which it then needs)."""
        du, v = ufl.TrialFunction(self.model.V), ufl.TestFunction(self.model.V)
        if not self.nonlinear:
            gd, gv = self.gen_strain(du), self.gen_strain(v)
            return ufl.inner(ufl.dot(self.D, gd), gv) * self.dx + self.elastic_rest(du, v)
        if w is None:
            raise ValueError("the large-rotation tangent is taken at a Function w")
        gd, gv = self.virtual_strain(w, du), self.virtual_strain(w, v)
        material = ufl.inner(ufl.dot(self.D, gd), gv) * self.dx
        geometric = ufl.derivative(ufl.inner(self.S, gv) * self.dx, w, du)
        rest = ufl.derivative(ufl.derivative(self.rest_energy(w), w, v), w, du)
        return material + geometric + rest

    # ---- hooks (NewtonSolver) ---------------------------------------------------------
    def update(self, w, tangent: bool = True) -> None:
        """Return mapping at every quadrature and thickness point for the current ``w``: the
        resultants S_q and, with ``tangent``, the section tangent D_q (else D_q keeps the values
        of the last tangent update: the iteration matrix a modified Newton holds)."""
        if self._expr is None or w is not self.w:
            self.w = w
            self._expr = fem.Expression(self.gen_strain(w), self._pts)
        g = self._expr.eval(self.cells).reshape(len(self.cells), self.n_qp, self.nc)
        g = g.reshape(-1, self.nc)  # rows in (cell, point) order
        if self.beam:
            self._e[:, 0], self._k[:, 0] = g[:, 0], g[:, 1]
        else:
            self._e[:], self._k[:] = g[:, :3], g[:, 3:]
        N, M, Dg = self.section.update(self._e, self._k, tangent)
        order = self._dofs.reshape(-1)
        S = self.S.x.array.reshape(-1, self.nc)
        D = self.D.x.array.reshape(-1, self.nc, self.nc)
        if self.beam:
            S[order, 0], S[order, 1] = N[:, 0], M[:, 0]
            if tangent:
                D[order] = Dg[:, [0, 3]][:, :, [0, 3]]
        else:
            S[order, :3], S[order, 3:] = N, M
            if tangent:
                D[order] = Dg

    def commit(self) -> None:
        self.section.commit()

    def rollback(self) -> None:
        self.section.rollback()

    def state(self) -> dict:
        return self.section.state()

    def restore(self, s: dict) -> None:
        self.section.restore(s)

    # ---- post-processing -------------------------------------------------------------
    def dissipated_energy(self) -> float:
        """Plastic work of the committed state over the whole mid-surface [J] (per unit width
        for the beam): ∫ ∫ σ_Y dε̄p dζ dA."""
        self._density.x.array[self._edofs.reshape(-1)] = self.section.dissipation_density()
        return float(fem.assemble_scalar(self._density_form))

    def elastic_energy(self, w) -> float:
        """Stored elastic energy of the state of the last :meth:`update` (``w``) [J]:
        ∫∫ ½ (ε − εp)ᵀ C (ε − εp) dζ dA of the layers plus ½ a_el(w, w) (shear, drilling)."""
        sec = self.section
        eps = self._e[:, None, :] + sec.z[None, :, None] * self._k[:, None, :]
        if self.beam and sec.mode == 1:  # narrow beam: the condensed lateral strains
            eps[:, :, 1:] = sec.lat
        ee = eps - sec.ep
        dens = 0.5 * np.einsum("qsi,ij,qsj,s->q", ee, self.material.C, ee, sec.w)
        self._density.x.array[self._edofs.reshape(-1)] = dens
        layers = fem.assemble_scalar(self._density_form)
        if self._rest is None or self._rest[0] is not w:
            rest = self.rest_energy(w) if self.nonlinear else 0.5 * self.elastic_rest(w, w)
            self._rest = (w, fem.form(rest))
        rest = fem.assemble_scalar(self._rest[1])
        return float(layers + rest)

    def plastic_fraction(self) -> float:
        """Share of the layers (all points, all thickness points) with ε̄p > 0."""
        return float(np.mean(self.section.eb_n > 0))

    def max_equivalent_plastic_strain(self) -> float:
        return float(self.section.eb_n.max())

    def equivalent_plastic_strain(self) -> fem.Function:
        """The yielded zone as an output field: the committed ε̄p, at each in-plane point the
        largest over the thickness points (yield starts at a surface), at each cell the largest
        over its points, at each vertex the largest over the cells around it (a P1 Function
        named ``equivalent_plastic_strain``). Zero exactly where no layer of the cells around a
        vertex has yielded; elastic-plastic cells are not averaged away."""
        msh = self.model.mesh
        if self._eps_p is None:
            V1 = fem.FunctionSpace(msh, ("Lagrange", 1))
            self._eps_p = fem.Function(V1, name="equivalent_plastic_strain")
        f = self._eps_p
        nc = len(self.cells)
        cell_max = self.section.eb_n.reshape(nc, -1).max(axis=1)
        dofs = f.function_space.dofmap.list.array.reshape(nc, -1)
        vals = np.zeros_like(f.x.array)
        np.maximum.at(vals, dofs, cell_max[:, None])
        f.x.array[:] = vals
        f.x.scatter_forward()
        return f


def solve_static(
    model,
    plastic: PlasticShell,
    load_form,
    lams,
    point_loads=(),
    increment=None,
    control_dof: int | None = None,
    callback=None,
    dead_load=None,
    w=None,
    **newton,
):
    """Static Newton with load stepping (:class:`~fsi.structure.newton.NewtonSolver`) of the
    plastic model under λ (``load_form`` + ``point_loads``). ``lams``: the load factors to
    reach, or with ``control_dof`` the values of that displacement dof to reach (displacement
    control, λ found). Returns (w, records, solver).

    Convergence: the solver's ``atol`` is raised to ``LOAD_ATOL`` × ‖f(λ = 1)‖ (the unit load
    vector, supports zeroed) when that is larger: ‖R‖ has a round-off floor of about
    1e-16 × the internal forces × the conditioning, which a small load increment's
    ``rtol`` × ‖R₀‖ or a fixed ``atol`` in newtons can lie below (seen: a floor of 3e-6 N
    under a 1e-8 × 3.3 N target). Under displacement control give the load scale yourself:
    λ then multiplies a unit load whose size says nothing of the reactions.

    Two-stage loading (a load held while another grows): ``w`` the converged state to start
    from (e.g. the result of a first call, whose history ``plastic`` has committed) and
    ``dead_load`` a linear form applied at its full value throughout, R = R_int − f_dead − λ f;
    λ then starts again at 0.

    PETSc: the Newton tangent's LU has the options prefix ``fsi_plastic_`` unless ``prefix``
    is given (:mod:`fsi.structure.linear_solvers`)."""
    newton.setdefault("prefix", "fsi_plastic_")
    w = model.function("w") if w is None else w
    lam = fem.Constant(model.mesh, PETSc.ScalarType(0.0))
    F = plastic.residual_form(w)
    if dead_load is not None:
        F = F - dead_load
    if load_form is not None:
        F = F - lam * load_form
    f_pt = None
    if point_loads:
        f_pt = w.vector.duplicate()
        f_pt.set(0.0)
        for dof, value in point_loads:
            f_pt.setValue(dof, value, addv=PETSc.InsertMode.ADD_VALUES)
        f_pt.assemble()
        dolfinx.fem.petsc.set_bc(f_pt, model.bcs, scale=0.0)
    if load_form is not None or f_pt is not None:
        unit = f_pt.copy() if f_pt is not None else w.vector.duplicate()
        if f_pt is None:
            unit.set(0.0)
        if load_form is not None:
            f_load = model.assemble_vector(load_form)
            unit.axpy(1.0, f_load)
            f_load.destroy()
        dolfinx.fem.petsc.set_bc(unit, model.bcs, scale=0.0)
        newton["atol"] = max(newton.get("atol", 1e-10), LOAD_ATOL * unit.norm())
        log.debug("plastic statics: |f(λ=1)| = %.3e, atol %.3e", unit.norm(), newton["atol"])
        unit.destroy()
    solver = NewtonSolver(
        F, w, model.bcs, lam, J=plastic.tangent_form(w), point_loads=f_pt, hooks=plastic, **newton
    )
    try:
        if control_dof is None:
            records = solver.solve(lams, increment=increment, callback=callback)
        else:
            records = solver.solve_displacement(control_dof, lams, increment, callback=callback)
    except NewtonDivergence as err:
        if control_dof is not None:
            raise
        raise NewtonDivergence(
            f"the plastic structure carries at most about λ = {float(lam.value):.4g} × its "
            "loads (Newton fails just above it: a collapse load, or too large a step). "
            f"{err}"
        ) from None
    return w, records, solver


@dataclass
class PlasticState(State):
    """A Newmark :class:`~fsi.structure.dynamics.State` with the plastic history."""

    history: dict = field(default_factory=dict)


class PlasticNewmark(Newmark):
    """Newmark (:class:`fsi.structure.dynamics.Newmark`, average acceleration by default) with
    the plastic internal force f_int(d) = R_int(d) of :class:`PlasticShell`: the return mapping
    (resultants only) runs at every residual of the base class's SNES step, and the iteration
    matrix J = K_t + (1/(β Δt²) + γ α/(β Δt)) M + γ β_R/(β Δt) K, K_t from the consistent
    section tangent at an iterate (the Rayleigh term keeps the elastic K), is held across
    iterations and steps and rebuilt when the convergence rate drops (modified Newton,
    :mod:`fsi.structure.dynamics`): while the walls stay elastic, or yield where they yielded
    before, the step reuses its LU factors. The history is committed after the step.

    Under large rotations (a model of ``geometry = "nonlinear"``) K_t has the geometric term of
    the module docstring and the held matrix's data are D_q, S_q and the iterate d. The step is
    the trapezoidal rule itself (not the conserving step average of the elastic nonlinear
    model, :mod:`fsi.structure.dynamics`, whose average of f_int along the step a return
    mapping with history does not have): its energy error is O(Δt²) per unit time and the
    plastic work dissipates.

    Energy balance (:meth:`energies`): kinetic ½ vᵀMv + stored elastic energy + plastic work
    (:meth:`PlasticShell.dissipated_energy`) against the work of the external forces
    (trapezoidal, base class); for γ = ½, β = ¼ the discrete balance holds up to the
    difference between the trapezoidal internal work and the exact stored + dissipated energy,
    O(Δt²).
    """

    keep_first_matrix = True
    nonlinear_force = True

    def __init__(self, model, plastic: PlasticShell, dt: float, *args, **kw):
        super().__init__(model, dt, *args, **kw)
        self.plastic = plastic
        self._w = model.function("d")
        self._F = compile_form(plastic.residual_form(self._w))
        self._Kt = compile_form(plastic.tangent_form(self._w))
        self._atol0 = self.atol

    def _at(self, d: PETSc.Vec) -> None:
        d.copy(self._w.vector)
        self._w.x.scatter_forward()

    def internal_force(self, d: PETSc.Vec, out: PETSc.Vec) -> None:
        """f_int(d) from the return mapping at d (the resultants; the section tangent kept)."""
        self._at(d)
        self.plastic.update(self._w, tangent=False)
        with out.localForm() as o:
            o.set(0.0)
        dolfinx.fem.petsc.assemble_vector(out, self._F)
        out.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)

    def update_tangent(self, d, d_old=None) -> None:
        """The iteration matrix (class docstring) at d: the return mapping with the consistent
        section tangent, then J."""
        self._at(d)
        self.plastic.update(self._w, tangent=True)
        self._iteration_matrix()

    def _iteration_matrix(self) -> None:
        b, g, dt = self.beta, self.gamma, self.dt
        same = PETSc.Mat.Structure.SAME_NONZERO_PATTERN
        self.J.zeroEntries()
        dolfinx.fem.petsc.assemble_matrix(self.J, self._Kt, bcs=self.model.bcs, diagonal=1.0)
        self.J.assemble()
        self.J.axpy(1.0 / (b * dt**2) + g * self.ra / (b * dt), self.M, same)
        if self.rb:
            self.J.axpy(g * self.rb / (b * dt), self.K, same)
        self.ksp.setOperators(self.J)

    def _tangent_data(self, x) -> dict:
        """The section tangent D_q the held matrix was assembled from (under large rotations
        also the resultants S_q and the iterate d of its geometric term)."""
        data = {"D": self.plastic.D.x.array.copy()}
        if self.plastic.nonlinear:
            data["S"] = self.plastic.S.x.array.copy()
            data["d"] = x.array.copy()
        return data

    def _rebuild_tangent(self, data: dict) -> None:
        self.plastic.D.x.array[:] = data["D"]
        if "S" in data:
            self.plastic.S.x.array[:] = data["S"]
            self._w.x.array[:] = data["d"]
            self._w.x.scatter_forward()
        self._iteration_matrix()

    def step(self, f_ext: PETSc.Vec) -> float:
        """One step; the Newton ``atol`` of the step is raised to ``LOAD_ATOL`` × the size of the
        forces (‖f_ext‖, ‖f_int(d_n)‖) when that is larger, as in :func:`solve_static` (the
        round-off floor of ‖R‖)."""
        fint = self._fint_v.norm() if self._fint_ok else 0.0
        self.atol = max(self._atol0, LOAD_ATOL * max(f_ext.norm(), fint))
        t = super().step(f_ext)
        self.plastic.commit()
        return t

    def state(self) -> PlasticState:
        """The Newmark state and the committed plastic history (copies)."""
        return PlasticState(**vars(super().state()), history=self.plastic.state())

    def restore(self, s: PlasticState) -> None:
        super().restore(s)
        self.plastic.restore(s.history)

    def energies(self) -> dict:
        self.M.mult(self.v, self._tmp2)
        kin = 0.5 * self.v.dot(self._tmp2)
        self.internal_force(self.d, self._tmp2)  # the return mapping at the current d
        elastic = self.plastic.elastic_energy(self._w)
        diss = self.plastic.dissipated_energy()
        return {
            "kinetic": kin,
            "strain": elastic,
            "dissipated": diss,
            "external_work": self.work_ext,
            "damping": self.work_damp,
            "balance": kin + elastic + diss + self.work_damp - self.work_ext,
        }
