"""Structural dynamics, paper eq. (15):  M d̈ + C ḋ + f_int(d) = f(t) - M r a_g(t).

- M: consistent mass with rotary inertia (ρ t for u, ρ t³/12 for θ), ``ShellModel.mass_form``;
- C = α M + β K (Rayleigh);
- ground (base) acceleration a_g(t) along ``direction`` in the tank frame: load -M r a_g with
  r = 1 on the displacement dofs of that direction;
- Newmark-β (default average acceleration β = 1/4, γ = 1/2, unconditionally stable, no
  numerical damping, energy-conserving for linear undamped systems).

The step is written as a Newton loop on the residual

    R(d) = M a(d) + C v(d) + f_int(d) - f_ext(t_{n+1}),
    a(d) = (d - d*)/(β Δt²),  v(d) = v* + γ Δt a(d),
    d* = d_n + Δt v_n + Δt² (½ - β) a_n,  v* = v_n + Δt (1 - γ) a_n,
    J = K_t + M/(β Δt²) + γ/(β Δt) C,

For the linear model one Newton correction is exact and J is factorised once (LU) and reused
for every step. For a model with ``nonlinear = True`` (``geometry = "nonlinear"``), f_int(d) =
DΠ(d) and K_t(d) = D²Π(d) (:meth:`fsi.structure.shell.ShellModel.internal_force_form`,
``tangent_form``) are re-assembled at every iteration and J re-factorised (full Newton):
quadratic convergence, typically 2-4 iterations a step at moderate rotations. The mass stays the
linear consistent mass (rotary inertia ρt³/12 θ̈: exact for small rotation rates, the
large-rotation inertia of the director is neglected, as for thin shells), and the Rayleigh
damping uses the stiffness at rest, C = α M + β K(0). The trapezoidal rule conserves the energy
of a linear undamped system exactly; for a nonlinear one it is not exactly conservative (Simo &
Tarnow 1992): measured here, a P2 Reissner cantilever in large-amplitude free vibration gains
energy exponentially and blows up after ~4 periods at Δt = T/100 (tip 30 % of L) or ~16 periods
(tip 8 %), the energy pumped into its stiff, unresolved axial modes.

``conserving=True`` (β = 1/4, γ = 1/2 kinematics) replaces the end-point internal force of the
trapezoidal rule by its average along the step (the "average vector field" discrete gradient,
McLachlan, Quispel & Robidoux 1999; the idea of Simo & Tarnow's energy–momentum method),

    M (a_n + a_{n+1})/2 + C (v_n + v_{n+1})/2 + ∫₀¹ f_int(d_n + s Δd) ds = (f_n + f_{n+1})/2,

so that Δdᵀ ∫ f_int = Π(d_{n+1}) − Π(d_n) and ½vᵀMv + Π changes by the work of the loads and
damping only: exact energy balance up to the 3-point Gauss rule in s (exact for Π of degree ≤ 6
along the step) and the Newton tolerance. Its tangent is M/(2βΔt²) + γC/(2βΔt) +
Σ_g w_g s_g K_t(d_n + s_g Δd). For a linear model it is the trapezoidal rule itself.

PETSc: the step's LU solver has the options prefix ``fsi_newmark_`` (``-fsi_newmark_ksp_type``,
``-fsi_newmark_pc_type`` ...), the start's mass solve ``fsi_newmark_mass_``
(:mod:`fsi.structure.linear_solvers`); a failed solve raises
:class:`~fsi.structure.linear_solvers.LinearSolveError` with the KSP's converged reason. The
matrices, vectors, solvers and compiled forms are made once per integrator and reused.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from dolfinx import fem
from petsc4py import PETSc

from .linear_solvers import checked_solve

#: PETSc options prefix of the step's solver (``-fsi_newmark_ksp_type`` ...); the start's mass
#: solve has ``fsi_newmark_mass_``
PREFIX = "fsi_newmark_"


@dataclass
class State:
    """Displacement, velocity, acceleration (numpy copies of PETSc vectors) and time."""

    t: float
    d: np.ndarray
    v: np.ndarray
    a: np.ndarray
    energy: dict


class Newmark:
    """Newmark-β integrator of a :class:`fsi.structure.shell.ShellModel` (linear or not)."""

    def __init__(
        self,
        model,
        dt: float,
        beta: float = 0.25,
        gamma: float = 0.5,
        rayleigh_alpha: float = 0.0,
        rayleigh_beta: float = 0.0,
        rtol: float = 1e-8,
        atol: float = 1e-10,
        max_it: int = 25,
        conserving: bool = False,
    ):
        self.model = model
        if conserving and (beta != 0.25 or gamma != 0.5):
            raise ValueError("conserving=True uses the trapezoidal kinematics β = 1/4, γ = 1/2")
        self.dt, self.beta, self.gamma = dt, beta, gamma
        self.ra, self.rb = rayleigh_alpha, rayleigh_beta
        self.rtol, self.atol, self.max_it = rtol, atol, max_it
        self.linear = not getattr(model, "nonlinear", False)
        self.conserving = conserving and not self.linear
        self.K = model.assemble_matrix("stiffness", diagonal=1.0)
        self.M = model.assemble_matrix("mass", diagonal=1.0)
        c0 = 1.0 / (beta * dt**2)
        c1 = gamma / (beta * dt)
        # J = K + c0 M + c1 (α M + β K)
        self.J = self.K.copy()
        self.J.scale(1.0 + c1 * self.rb)
        self.J.axpy(c0 + c1 * self.ra, self.M)
        self.ksp = model.solver(self.J, PREFIX)
        self.ksp.setUp()
        self._mass_ksp = None  # M a0 = ..., made on the first `initialise`
        self.c0, self.c1 = c0, c1
        if not self.linear:
            self._wd = fem.Function(model.V, name="d")  # the iterate the forms are evaluated at
            self._fint = fem.form(model.internal_force_form(self._wd))
            self._kt = fem.form(model.tangent_form(self._wd))
            self._pi = fem.form(model.energy(self._wd))
        self._Ktmp = None
        self.d, self.v, self.a = (self.K.createVecLeft() for _ in range(3))
        self._tmp = self.K.createVecLeft()
        self._tmp2 = self.K.createVecLeft()
        self._tmp3 = self.K.createVecLeft()
        self.f_prev = self.K.createVecLeft()
        names = ("d_old", "v_old", "a_old", "d_star", "v_star", "du", "dd", "fm", "ds", "fs")
        self._work = {k: self.K.createVecLeft() for k in names}
        self.t = 0.0
        self.steps = 0
        self.work_ext = 0.0
        self.work_damp = 0.0
        self.newton_its = 0
        self.last_iterations = 0
        self._bc_dofs = (
            np.concatenate([bc.dof_indices()[0] for bc in model.bcs]).astype(np.int32)
            if model.bcs
            else np.zeros(0, np.int32)
        )
        self._bc_zeros = np.zeros(len(self._bc_dofs))

    # ---- operators -------------------------------------------------------------------
    def _at(self, d: PETSc.Vec) -> None:
        self._wd.x.array[:] = d.array_r
        self._wd.x.scatter_forward()

    def internal_force(self, d: PETSc.Vec, out: PETSc.Vec) -> None:
        """f_int(d): K d (linear) or the assembled DΠ(d) (nonlinear)."""
        if self.linear:
            self.K.mult(d, out)
            return
        import dolfinx.fem.petsc

        self._at(d)
        with out.localForm() as lf:
            lf.set(0.0)
        dolfinx.fem.petsc.assemble_vector(out, self._fint)
        out.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)

    #: 3-point Gauss rule on [0, 1] for the step average of the conserving scheme
    _S, _W = (0.5 - np.sqrt(0.15), 0.5, 0.5 + np.sqrt(0.15)), (5 / 18, 8 / 18, 5 / 18)

    def update_tangent(self, d: PETSc.Vec, d_old: PETSc.Vec | None = None) -> None:
        """J = K_t(d) + c0 M + c1 C (nonlinear model; refactorised on the next solve); with
        ``d_old`` (conserving scheme) J = Σ w s K_t(d_old + s Δd) + (c0 M + c1 C)/2."""
        import dolfinx.fem.petsc

        same = PETSc.Mat.Structure.SAME_NONZERO_PATTERN
        self.J.zeroEntries()
        if d_old is None:
            self._at(d)
            dolfinx.fem.petsc.assemble_matrix(self.J, self._kt, bcs=self.model.bcs, diagonal=1.0)
            self.J.assemble()
            h = 1.0
        else:
            if self._Ktmp is None:
                self._Ktmp = self.J.duplicate()
            for s_, w_ in zip(self._S, self._W, strict=True):
                self._point(d_old, d, s_)
                self._Ktmp.zeroEntries()
                dolfinx.fem.petsc.assemble_matrix(
                    self._Ktmp, self._kt, bcs=self.model.bcs, diagonal=1.0
                )
                self._Ktmp.assemble()
                self.J.axpy(w_ * s_, self._Ktmp, structure=same)
            h = 0.5
        self.J.axpy(h * (self.c0 + self.c1 * self.ra), self.M, structure=same)
        if self.rb:
            self.J.axpy(h * self.c1 * self.rb, self.K, structure=same)
        self.ksp.setOperators(self.J)

    def _point(self, d_old: PETSc.Vec, d: PETSc.Vec, s_: float) -> None:
        """Set the form iterate to d_old + s (d - d_old)."""
        ds = self._work["ds"]
        ds.waxpy(-1.0, d_old, d)
        ds.aypx(s_, d_old)
        self._at(ds)

    def average_internal_force(self, d_old: PETSc.Vec, d: PETSc.Vec, out: PETSc.Vec) -> None:
        """∫₀¹ f_int(d_old + s (d - d_old)) ds by the 3-point Gauss rule."""
        import dolfinx.fem.petsc

        fs = self._work["fs"]
        out.set(0.0)
        for s_, w_ in zip(self._S, self._W, strict=True):
            self._point(d_old, d, s_)
            with fs.localForm() as lf:
                lf.set(0.0)
            dolfinx.fem.petsc.assemble_vector(fs, self._fint)
            fs.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
            out.axpy(w_, fs)

    def damping_force(self, v: PETSc.Vec, out: PETSc.Vec) -> None:
        """C v = α M v + β K v."""
        self.M.mult(v, out)
        out.scale(self.ra)
        if self.rb:  # own work vector: callers pass self._tmp2 as ``out``
            self.K.mult(v, self._tmp3)
            out.axpy(self.rb, self._tmp3)

    def influence_vector(self, direction: str) -> PETSc.Vec:
        """r: unit rigid translation along ``direction`` (every node, supports included)."""
        f = self.model.translation(direction)  # keep f alive: f.vector wraps its memory
        return f.vector.copy()

    def ground_load(self, direction: str) -> PETSc.Vec:
        """M r with the unconstrained mass (the supports move with the ground), zero on the
        constrained rows: multiply by -a_g(t) to get the tank-frame inertia load."""
        r = self.influence_vector(direction)
        M_free = self.model.assemble_matrix("mass", bcs=[])
        out = r.duplicate()
        M_free.mult(r, out)
        out.setValues(self._bc_dofs, np.zeros(len(self._bc_dofs)))
        out.assemble()
        M_free.destroy()
        r.destroy()
        return out

    # ---- state -----------------------------------------------------------------------
    def initialise(self, d0=None, v0=None, f0: PETSc.Vec | None = None, t0: float = 0.0) -> None:
        """Set d, v (PETSc vecs or None = 0) and the consistent a0 = M⁻¹(f0 - C v0 - f_int(d0))."""
        for src, dst in ((d0, self.d), (v0, self.v)):
            if src is None:
                dst.set(0.0)
            else:
                src.copy(dst)
        rhs = self._tmp
        rhs.set(0.0)
        if f0 is not None:
            f0.copy(rhs)
            f0.copy(self.f_prev)
        else:
            self.f_prev.set(0.0)
        self.internal_force(self.d, self._tmp2)
        rhs.axpy(-1.0, self._tmp2)
        self.damping_force(self.v, self._tmp2)
        rhs.axpy(-1.0, self._tmp2)
        rhs.setValues(self._bc_dofs, self._bc_zeros)
        rhs.assemble()
        if self._mass_ksp is None:
            self._mass_ksp = self.model.solver(self.M, PREFIX + "mass_")
        checked_solve(self._mass_ksp, rhs, self.a, f"Newmark start at t = {t0:.6g}")
        self.t = t0
        self.work_ext = self.work_damp = 0.0

    def step(self, f_ext: PETSc.Vec) -> float:
        """Advance by dt under the external load vector f_ext(t_{n+1}); returns the new time."""
        dt, b, g = self.dt, self.beta, self.gamma
        w = self._work
        d_old, v_old, d_star, v_star, du = w["d_old"], w["v_old"], w["d_star"], w["v_star"], w["du"]
        self.d.copy(d_old)
        self.v.copy(v_old)
        a_old = w["a_old"]
        self.a.copy(a_old)
        # predictors
        self.d.copy(d_star)
        d_star.axpy(dt, self.v)
        d_star.axpy(dt**2 * (0.5 - b), self.a)
        self.v.copy(v_star)
        v_star.axpy(dt * (1 - g), self.a)
        d = self.d  # Newton iterate, starts at d_n (the a_{n+1} = a_n predictor fails worse)
        R = self._tmp
        zeros = self._bc_zeros
        r0 = None
        step_its = 0
        for _ in range(self.max_it):
            # a(d), v(d)
            self.a.waxpy(-1.0, d_star, d)
            self.a.scale(1.0 / (b * dt**2))
            self.v.waxpy(g * dt, self.a, v_star)
            if self.conserving:
                # R = M (a + a_n)/2 + C (v + v_n)/2 + ∫ f_int - (f_n + f_ext)/2
                self._tmp2.waxpy(1.0, self.a, a_old)
                self.M.mult(self._tmp2, R)
                R.scale(0.5)
                if self.ra or self.rb:
                    fs = w["fs"]
                    fs.waxpy(1.0, self.v, v_old)
                    self.damping_force(fs, self._tmp2)
                    R.axpy(0.5, self._tmp2)
                self.average_internal_force(d_old, d, self._tmp2)
                R.axpy(1.0, self._tmp2)
                R.axpy(-0.5, f_ext)
                R.axpy(-0.5, self.f_prev)
            else:
                # R = M a + C v + f_int - f_ext
                self.M.mult(self.a, R)
                if self.ra or self.rb:
                    self.damping_force(self.v, self._tmp2)
                    R.axpy(1.0, self._tmp2)
                self.internal_force(d, self._tmp2)
                R.axpy(1.0, self._tmp2)
                R.axpy(-1.0, f_ext)
            R.setValues(self._bc_dofs, zeros)
            R.assemble()
            rn = R.norm()
            r0 = rn if r0 is None else r0
            if step_its > 0 and (rn <= self.atol or rn <= self.rtol * r0):
                break
            if not self.linear:
                self.update_tangent(d, d_old if self.conserving else None)
            checked_solve(self.ksp, R, du, f"Newmark Newton step at t = {self.t + dt:.6g}")
            d.axpy(-1.0, du)
            self.newton_its += 1
            step_its += 1
            if self.linear:  # one correction is exact
                break
            if du.norm() <= 1e-12 * max(d.norm(), 1e-300):
                break  # round-off floor of the residual reached
        else:
            raise RuntimeError(
                f"Newmark Newton loop: no convergence in {self.max_it} iterations at t = "
                f"{self.t + dt:.6g} (|R| {rn:.3e}, first {r0:.3e})"
            )
        self.a.waxpy(-1.0, d_star, d)  # a, v of the final iterate
        self.a.scale(1.0 / (b * dt**2))
        self.v.waxpy(g * dt, self.a, v_star)
        self.last_iterations = step_its
        # energy bookkeeping (trapezoidal work of the external and damping forces)
        dd, fm = w["dd"], w["fm"]
        d.copy(dd)
        dd.axpy(-1.0, d_old)
        self.f_prev.copy(fm)
        fm.axpy(1.0, f_ext)
        self.work_ext += 0.5 * fm.dot(dd)
        if self.ra or self.rb:
            v_old.axpy(1.0, self.v)
            v_old.scale(0.5)
            self.damping_force(v_old, self._tmp2)
            self.work_damp += self._tmp2.dot(dd)
        f_ext.copy(self.f_prev)
        self.t += dt
        self.steps += 1
        return self.t

    def energies(self) -> dict:
        """Kinetic ½vᵀMv, strain ½dᵀKd, external work, damping dissipation and the balance."""
        self.M.mult(self.v, self._tmp2)
        kin = 0.5 * self.v.dot(self._tmp2)
        if self.linear:
            self.internal_force(self.d, self._tmp2)
            strain = 0.5 * self.d.dot(self._tmp2)
        else:
            self._at(self.d)
            strain = self.model.mesh.comm.allreduce(fem.assemble_scalar(self._pi))
        return {
            "kinetic": kin,
            "strain": strain,
            "external_work": self.work_ext,
            "damping": self.work_damp,
            "balance": kin + strain + self.work_damp - self.work_ext,
        }

    def state(self) -> State:
        return State(
            self.t,
            self.d.array.copy(),
            self.v.array.copy(),
            self.a.array.copy(),
            {
                "work_ext": self.work_ext,
                "work_damp": self.work_damp,
                "f_prev": self.f_prev.array.copy(),
            },
        )

    def restore(self, s: State) -> None:
        self.t = s.t
        self.d.array[:] = s.d
        self.v.array[:] = s.v
        self.a.array[:] = s.a
        self.work_ext = s.energy["work_ext"]
        self.work_damp = s.energy["work_damp"]
        self.f_prev.array[:] = s.energy["f_prev"]

    def function(self, which: str = "d") -> fem.Function:
        """The current d, v or a as a mixed Function."""
        f = fem.Function(
            self.model.V, name={"d": "displacement", "v": "velocity"}.get(which, which)
        )
        getattr(self, which).copy(f.vector)
        f.x.scatter_forward()
        return f
