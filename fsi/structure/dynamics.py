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

so a nonlinear ``internal_force``/tangent (later issue) plugs in unchanged; for the linear model
one Newton correction is exact and J is factorised once (LU) and reused for every step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from dolfinx import fem
from petsc4py import PETSc


@dataclass
class State:
    """Displacement, velocity, acceleration (numpy copies of PETSc vectors) and time."""

    t: float
    d: np.ndarray
    v: np.ndarray
    a: np.ndarray
    energy: dict


class Newmark:
    """Newmark-β integrator of a :class:`fsi.structure.shell.ShellModel` (linear for now)."""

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
    ):
        self.model = model
        self.dt, self.beta, self.gamma = dt, beta, gamma
        self.ra, self.rb = rayleigh_alpha, rayleigh_beta
        self.rtol, self.atol, self.max_it = rtol, atol, max_it
        self.linear = True
        self.K = model.assemble_matrix(model.stiffness_form(), diagonal=1.0)
        self.M = model.assemble_matrix(model.mass_form(), diagonal=1.0)
        c0 = 1.0 / (beta * dt**2)
        c1 = gamma / (beta * dt)
        # J = K + c0 M + c1 (α M + β K)
        self.J = self.K.copy()
        self.J.scale(1.0 + c1 * self.rb)
        self.J.axpy(c0 + c1 * self.ra, self.M)
        self.ksp = model.solver(self.J)
        self.ksp.setUp()
        self.d, self.v, self.a = (self.K.createVecLeft() for _ in range(3))
        self._tmp = self.K.createVecLeft()
        self._tmp2 = self.K.createVecLeft()
        self.f_prev = self.K.createVecLeft()
        names = ("d_old", "v_old", "d_star", "v_star", "du", "dd", "fm")
        self._work = {k: self.K.createVecLeft() for k in names}
        self.t = 0.0
        self.steps = 0
        self.work_ext = 0.0
        self.work_damp = 0.0
        self.newton_its = 0
        self._bc_dofs = (
            np.concatenate([bc.dof_indices()[0] for bc in model.bcs]).astype(np.int32)
            if model.bcs
            else np.zeros(0, np.int32)
        )

    # ---- operators -------------------------------------------------------------------
    def internal_force(self, d: PETSc.Vec, out: PETSc.Vec) -> None:
        """f_int(d) = K d (linear); replace for geometric/material nonlinearity."""
        self.K.mult(d, out)

    def damping_force(self, v: PETSc.Vec, out: PETSc.Vec) -> None:
        """C v = α M v + β K v."""
        self.M.mult(v, out)
        out.scale(self.ra)
        if self.rb:
            self.K.mult(v, self._tmp2)
            out.axpy(self.rb, self._tmp2)

    def influence_vector(self, direction: str) -> PETSc.Vec:
        """r: unit rigid translation along ``direction`` (every node, supports included)."""
        f = self.model.translation(direction)  # keep f alive: f.vector wraps its memory
        return f.vector.copy()

    def ground_load(self, direction: str) -> PETSc.Vec:
        """M r with the unconstrained mass (the supports move with the ground), zero on the
        constrained rows: multiply by -a_g(t) to get the tank-frame inertia load."""
        import dolfinx.fem.petsc

        r = self.influence_vector(direction)
        M_free = dolfinx.fem.petsc.assemble_matrix(fem.form(self.model.mass_form()))
        M_free.assemble()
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
        rhs.setValues(self._bc_dofs, np.zeros(len(self._bc_dofs)))
        rhs.assemble()
        ksp = self.model.solver(self.M)
        ksp.solve(rhs, self.a)
        ksp.destroy()
        self.t = t0
        self.work_ext = self.work_damp = 0.0

    def step(self, f_ext: PETSc.Vec) -> float:
        """Advance by dt under the external load vector f_ext(t_{n+1}); returns the new time."""
        dt, b, g = self.dt, self.beta, self.gamma
        w = self._work
        d_old, v_old, d_star, v_star, du = w["d_old"], w["v_old"], w["d_star"], w["v_star"], w["du"]
        self.d.copy(d_old)
        self.v.copy(v_old)
        # predictors
        self.d.copy(d_star)
        d_star.axpy(dt, self.v)
        d_star.axpy(dt**2 * (0.5 - b), self.a)
        self.v.copy(v_star)
        v_star.axpy(dt * (1 - g), self.a)
        d = self.d  # Newton iterate, starts at d_n
        R = self._tmp
        zeros = np.zeros(len(self._bc_dofs))
        r0 = None
        for it in range(self.max_it):
            # a(d), v(d)
            self.a.waxpy(-1.0, d_star, d)
            self.a.scale(1.0 / (b * dt**2))
            self.v.waxpy(g * dt, self.a, v_star)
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
            if it > 0 and (rn <= self.atol or rn <= self.rtol * r0):
                break
            self.ksp.solve(R, du)
            d.axpy(-1.0, du)
            self.newton_its += 1
            if self.linear:  # one correction is exact: finish a, v and stop
                self.a.waxpy(-1.0, d_star, d)
                self.a.scale(1.0 / (b * dt**2))
                self.v.waxpy(g * dt, self.a, v_star)
                break
        else:
            raise RuntimeError(f"Newmark Newton loop: no convergence in {self.max_it} iterations")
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
        self.internal_force(self.d, self._tmp2)
        strain = 0.5 * self.d.dot(self._tmp2)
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
