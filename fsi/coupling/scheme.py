"""Partitioned time stepping of the fluid and the structure (paper, section 4).

Both sides live in one frame, the tank's: the tank moves with the ground, the fluid feels the
body force −a_g(t) (`fsi.fluid.solver`), the structure the load −M r a_g(t) of eq. (15)
(`fsi.structure.dynamics`), so a tank whose walls are stiff responds as the rigid tank.

Initial state (``coupling.initial_state``): the fluid starts at rest in hydrostatic equilibrium;
the pressure it exerts on each wall is sampled and, "hydrostatic" (the default), the walls take
their static deflection under it (and their self-weight) and the particle tank is that deflected
tank: the wall particles follow the displacement from the static state on
(`fsi.coupling.transfer`), so nothing rings at t = 0. "undeformed": the walls start undeformed
at rest under the same load, suddenly applied — a free vibration about the static state, from
which the wet frequency is measured.

One structure step t_n → t_{n+1} = t_n + Δt_s (the structure's own step, scene
``structure.numerics.time_step``), the fluid sub-cycling with its variable Δt (eq. 12):

- ``staggered`` (conventional serial staggering, CSS): the wall is predicted at t_{n+1} by
  d^P = d_n + Δt v_n + Δt²/2 a_n, v^P = v_n + Δt a_n; the fluid sub-cycles to t_{n+1} with its
  wall particles moved along the straight line between the wall at t_n and the prediction
  (eq. 25 at every sub-step) at that chord's velocity (x^P − x_n)/Δt (below); the wet-face
  pressure is sampled after every sub-step and its
  time average over the step (trapezoidal rule) P̄ is the load of the structure's Newmark step
  to t_{n+1}, f = −Q·P̄. One fluid pass per structure step: cheap, and stable as long as the
  weak compressibility keeps the added mass small over a step (`shared/reference/added_mass.md`:
  the group ρf c0 Δt / (ρs t)); the default.

The wall particles' velocity. The fluid's integrator holds the wall particles where they were
put for a whole sub-step and reads their velocity in the continuity equation (5) and the
viscous term; the liquid is compressed by the wall motion it integrates, Σ v Δt_f. They are
given the velocity of the chord they move along, so that this sum is the wall's displacement
over the structure step. The wall's own velocity interpolated between v_n and v^P instead
gives the particle placed at t_n the velocity v_n for a step in which the wall moves by
Δt (v_n + v^P)/2: the liquid is compressed half a structure step late, which on a liquid
spring stiffer than the wall is negative damping. Measured on the steel cylinder
(`fsi.studies.cylinder_flexible`, c0 = 1480 m/s, Δt_s = 2e-5 s, one fluid step per structure
step, particle-force load, 0.1 g pulse): with the interpolated velocity the wall's 600–850 Hz
wet modes grow ×2 every 10 ms (the high-frequency part of the wall load F_x from 1 kN rms to
1.3 MN by 0.11 s); with the chord's velocity it stays at 1–2 kN rms over 0.1 s, the level of
the same tank with a wall 100 times stiffer.

The load on the wall (``coupling.load``): "pressure", the paper's transfer (eqs. 26–28): the
wet-face pressure sampled from the fluid, f = −Q·P; or "particle_force", the fluid's force on
each wall particle (`Fluid.wall_forces`, the reaction of what the particle exerts on the fluid
in eq. 4) spread, on a tank wall, over the patch of one particle spacing square about the
particle's material point (`fsi.structure.binding.patch_matrix`: a thin wall's bending length
can be far below the spacing, and loaded at points it dimples under each particle) as consistent
nodal loads, the transpose of the interpolation that moves the particle with the patch's mean
motion (`Structure.set_point_forces`): then the power the
fluid receives from the wall particles and the power the structure receives from the fluid
are the same sum Σ F·v, step by step — the transfer is conservative, whereas the sampled
pressure and the wall particles' force differ by the wall's discretisation error (5 % at
H/dx = 15, first order in dx; `tests/coupling`) and can feed energy into the wall. Measured on
the steel cylinder at c0 = 1480 m/s (the liquid's breathing stiffness ρ c0² 2/R ten times the
wall's hoop stiffness E t/R²): with the pressure load the wall's displacement grows ×2 to ×4
every 10 ms, at rest and after a pulse, whichever velocity the wall particles carry; with the
particle force it stays bounded (`fsi.studies.cylinder_flexible` takes it).

The structure's Newmark step must damp its unresolved high modes (the shear and membrane modes
of the shell, ω Δt_s ≫ 1): the average-acceleration rule (γ = ½) keeps them undamped, their
velocities alternate in sign from step to step, the wall particles carry those velocities into
the fluid, and the fluid's pressure response feeds them back with the lag of a partitioned
step — measured: the Fourey plate (tests/coupling) diverges after 0.3 s with γ = ½, whether
staggered or implicit, and is stable with γ = 0.6, β = (γ + ½)²/4 = 0.3025, which damps the
modes with ω Δt ≫ 1 and keeps the resolved ones (their numerical damping ratio is about
(γ − ½) ω Δt / 2: 0.1 % for the paper's wall, 3.2 Hz at Δt_s = 5 ms). So a coupled scene's
default Newmark is γ = 0.6, β = 0.3025 (`fsi.scene`).
- ``implicit``: fixed-point iterations on the interface displacement d̃ at t_{n+1}: both sides
  restart from t_n, the fluid sub-cycles towards the wall d̃^k, the structure steps under the
  resulting P̄^k to d^k; r^k = d^k − d̃^k; Aitken's relaxation
  ω_k = −ω_{k−1} r^{k−1}·(r^k − r^{k−1}) / |r^k − r^{k−1}|², d̃^{k+1} = d̃^k + ω_k r^k
  (ω_0 = ``coupling.relaxation``), until |r^k| ≤ tol·|d^k − d_n|. For walls light against the
  water they carry, where the staggered scheme is unstable (the added-mass effect).
"""

from __future__ import annotations

import logging
import time

import numpy as np

from .interface import Fluid, Structure
from .transfer import (
    PRESSURE_ORDER,
    SurfaceMotion,
    WetSide,
    displacement_to_fluid,
    pressures_from_fluid,
)

log = logging.getLogger(__name__)

#: the choices of the scene's [coupling] (fsi.scene.schema.Coupling reads them from here)
SCHEMES = ("staggered", "implicit")
LOADS = ("pressure", "particle_force")
INITIAL_STATES = ("hydrostatic", "undeformed")


class CouplingDivergedError(RuntimeError):
    """The implicit iterations did not converge."""


class CoupledScheme:
    """The coupled fluid + structure of a scene; `step` advances one structure step."""

    def __init__(
        self, fluid: Fluid, structure: Structure, sides, config, both=(), spacing=None, joins=None
    ):
        """``sides``: the wet parts by name (a tank side, or a [[wet_part]]); ``both``: those of
        them wet on both faces, loaded by the pressure jump, each face sampled on it from its
        own side's liquid (`transfer.WetSide.planes`); ``spacing``: the particle spacing, the
        side of the wall patch each particle stands for under load = "particle_force";
        ``joins``: {part: the fluid's tank sides it carries} for a part that carries several
        (a cylinder tank's wall and bottom)."""
        joins = joins or {}
        if not isinstance(fluid, Fluid) or not isinstance(structure, Structure):
            raise TypeError("CoupledScheme needs a coupling.Fluid and a coupling.Structure")
        self.fluid, self.structure, self.config = fluid, structure, config
        self.order = PRESSURE_ORDER[config.pressure]
        self.dt = structure.time_step
        self.timers = {"fluid": 0.0, "structure": 0.0, "transfer": 0.0}
        self.setup_s: dict = {}
        self.iterations: list[int] = []
        t0 = time.perf_counter()
        patch = spacing if config.load == "particle_force" else None
        self.wet = [
            WetSide.build(fluid, structure, s, 2 if s in both else 1, patch,
                          fluid_sides=joins.get(s, ())) for s in sides
        ]  # fmt: skip
        self._p_last, self._ref = {}, {}
        self.timers["transfer"] += time.perf_counter() - t0
        self.steps = 0

    @property
    def time(self) -> float:
        return self.structure.time

    # ------------------------------------------------------------------ helpers
    def _motions(self, states, reference: bool = True) -> dict:
        ref = self._ref if reference else {w.side: None for w in self.wet}
        return {
            w.side: SurfaceMotion.of(self.structure, w, states[w.side], ref[w.side])
            for w in self.wet
        }

    def _sample(self, fluid, points: dict) -> dict:
        """The interface load of every side now: the wet-face pressures at ``points`` (load =
        "pressure"; {side: the wet-face points}), or the fluid's force on each wall particle
        (load = "particle_force")."""
        if self.config.load == "pressure":
            planes = {w.side: w.planes(points[w.side]) for w in self.wet}
            p = pressures_from_fluid(fluid, points, self.order, planes)
            return {w.side: w.load(p[w.side]) for w in self.wet}
        return {w.side: fluid.wall_forces(w.ids) for w in self.wet}

    def _set_pressures(self, loads: dict) -> None:
        for w in self.wet:
            if self.config.load == "pressure":
                self.structure.set_pressure(loads[w.side], w.side)
            else:
                self.structure.set_point_forces(loads[w.side], w.particles)

    def initialise(self) -> None:
        """The hydrostatic initial state (module docstring)."""
        t0 = time.perf_counter()
        s = self.structure
        self._p_last = self._sample(self.fluid, {w.side: w.pressure_points.x0 for w in self.wet})
        self._set_pressures(self._p_last)
        t1 = time.perf_counter()
        s.setup_dynamics(static=self.config.initial_state == "hydrostatic")
        t2 = time.perf_counter()
        self._ref = self._motions(s.state_arrays(), reference=False)
        self.setup_s = {
            "transfer": self.timers["transfer"] + (t1 - t0) + (time.perf_counter() - t2),
            "structure": t2 - t1,
        }
        self.timers = {k: 0.0 for k in self.timers}  # from here on: the cost of the steps

    def _fluid_pass(self, m0: dict, m1: dict) -> dict:
        """Sub-cycle the fluid to t_n + Δt_s with the walls moving from m0 to m1; returns the
        time-averaged wet-face pressure of each side (trapezoidal over the sub-steps)."""
        f, dt = self.fluid, self.dt
        t0 = f.time
        acc = {side: np.zeros_like(p) for side, p in self._p_last.items()}
        last = dict(self._p_last)
        spent = [0.0]
        prev_t = [t0]

        def before(fl):
            c = time.perf_counter()
            a = (fl.time - t0) / dt
            for w in self.wet:
                displacement_to_fluid(fl, w, *m0[w.side].wall_towards(m1[w.side], a, dt))
            spent[0] += time.perf_counter() - c

        def after(fl):
            c = time.perf_counter()
            a = (fl.time - t0) / dt
            h = fl.time - prev_t[0]
            now = {w.side: m0[w.side].points_towards(m1[w.side], a) for w in self.wet}
            for side, p in self._sample(fl, now).items():
                acc[side] += 0.5 * h * (last[side] + p)
                last[side] = p
            prev_t[0] = fl.time
            spent[0] += time.perf_counter() - c

        c0 = time.perf_counter()
        f.advance(t0 + dt, before_step=before, callback=after)
        total = time.perf_counter() - c0
        self.timers["fluid"] += total - spent[0]
        self.timers["transfer"] += spent[0]
        self._p_end = last
        return {side: a / dt for side, a in acc.items()}

    def _structure_step(self, pbar: dict) -> None:
        c = time.perf_counter()

        self._set_pressures(pbar)
        self.structure.advance(self.dt)
        self.timers["structure"] += time.perf_counter() - c

    # ------------------------------------------------------------------ stepping
    def step(self) -> None:
        """One structure step with the fluid sub-cycling inside it."""
        if self.config.scheme == "staggered":
            self._staggered()
        else:
            self._implicit()
        self._p_last = self._p_end
        self.steps += 1

    def _staggered(self) -> None:
        s = self.structure
        c = time.perf_counter()
        m0 = self._motions(s.state_arrays())
        m1 = self._motions(s.state_arrays(predict=self.dt))
        self.timers["transfer"] += time.perf_counter() - c
        self._structure_step(self._fluid_pass(m0, m1))

    def _implicit(self) -> None:
        s, f, cfg = self.structure, self.fluid, self.config
        f_state, s_state = f.save_state(), s.save_state()
        start = s.state_arrays()
        guess = s.state_arrays(predict=self.dt)
        c = time.perf_counter()
        m0 = self._motions(start)
        self.timers["transfer"] += time.perf_counter() - c
        sides = [w.side for w in self.wet]
        omega, r_prev = cfg.relaxation, None
        for k in range(1, cfg.max_iterations + 1):
            c = time.perf_counter()
            m1 = self._motions(guess)
            self.timers["transfer"] += time.perf_counter() - c
            self._structure_step(self._fluid_pass(m0, m1))
            new = s.state_arrays()
            r = np.concatenate([new[p][0] - guess[p][0] for p in sides])
            step = np.concatenate([new[p][0] - start[p][0] for p in sides])
            rn, sn = np.linalg.norm(r), np.linalg.norm(step)
            log.debug("coupling iteration %d: |r| = %.3e, |Δd| = %.3e", k, rn, sn)
            if rn <= cfg.tolerance * max(sn, 1e-300) or rn == 0.0:
                self.iterations.append(k)
                return
            if r_prev is not None:
                dr = r - r_prev
                omega = float(np.clip(-omega * (r_prev @ dr) / max(dr @ dr, 1e-300), -1.0, 1.0))
            r_prev = r
            guess = {
                p: (guess[p][0] + omega * (new[p][0] - guess[p][0]),
                    guess[p][1] + omega * (new[p][1] - guess[p][1]))
                for p in sides
            }  # fmt: skip
            f.restore_state(f_state)
            s.restore_state(s_state)
        raise CouplingDivergedError(
            f"implicit coupling: no convergence in {cfg.max_iterations} iterations at "
            f"t = {s.time:.6g} s (|r|/|Δd| = {rn / max(sn, 1e-300):.2e}, tolerance "
            f"{cfg.tolerance:g}); raise coupling.max_iterations or lower structure.time_step"
        )

    # ------------------------------------------------------------------ diagnostics
    def forces(self) -> dict:
        """Per side: the resultant [N] of the nodal forces −Q·P, the integral of the pressure
        and the fluid's force on the wall particles (3-vectors; N/m in 2D)."""
        out = {}
        for w in self.wet:
            fr = self.structure.interface_force(w.side)
            out[w.side] = {
                "nodal": fr["nodal"],
                "integral": fr["integral"],
                "fluid": self.fluid.wall_force(w.ids),
            }
        return out

    def save_state(self) -> dict:
        return {
            "fluid": self.fluid.save_state(),
            "structure": self.structure.save_state(),
            "p_last": {k: v.copy() for k, v in self._p_last.items()},
            "reference": self._ref,
            "steps": self.steps,
            "iterations": list(self.iterations),
        }

    def restore_state(self, state: dict) -> None:
        self.fluid.restore_state(state["fluid"])
        self.structure.restore_state(state["structure"])
        self._p_last = {k: v.copy() for k, v in state["p_last"].items()}
        self._ref = state["reference"]
        self.steps = state["steps"]
        self.iterations = list(state["iterations"])
