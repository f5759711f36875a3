"""Time integration with the variable step of eq. (12): the paper's predictor–corrector and a
position-Verlet scheme with one evaluation of the rates a step (``INTEGRATORS``).

"predictor_corrector" (Monaghan 1989, the paper's), two evaluations of the rates a step:
Stage 1 (rates F^n at t^n):    v^½ = v^n + Δt/2 F^n,  r^½ = r^n + Δt/2 v^n,  ρ^½ = ρ^n + Δt/2 D^n
Stage 2 (rates F^½ at t^½):    v^{n+1} = v^n + Δt F^½,  r^{n+1} = r^n + Δt (v^n + Δt/2 F^½),
                               ρ^{n+1} = ρ^n + Δt D^½
(the corrector v^½ = v^n + Δt/2 F^½ followed by v^{n+1} = 2 v^½ − v^n, written out).

"symplectic": position Verlet (drift–kick–drift; Monaghan 2005, Rep. Prog. Phys. 68, §8.1;
Leimkuhler & Reich 2004, ch. 4), one evaluation a step, at the half step:
    r^½ = r^n + Δt/2 v^n,   (v^½, ρ^½) = (v^n, ρ^n) + Δt/2 (F, D)^{n−½}
    rates (F, D)^{n+½} at (r^½, v^½, ρ^½)
    v^{n+1} = v^n + Δt F^{n+½},   r^{n+1} = r^½ + Δt/2 v^{n+1},   ρ^{n+1} = ρ^n + Δt D^{n+½}.
These are the same two stages as above with stage 1's rates replaced by those the previous step
evaluated at its half step (so `predictor` and `corrector` serve both). The positions see only
r^½, exact: for forces of the positions alone the map (r, v) -> (r, v) is the symplectic,
time-reversible Störmer–Verlet step. The velocity and density at the half step, which only the
viscous, continuity and pressure terms read, are estimated with rates half a step old
(O(Δt²) off: the scheme stays second order). The first step, and a step after
`FluidSolver.restore_state` of a state without rates, evaluates stage 1 as the predictor–
corrector does. Linear stability at the scheme's CFL: on the acoustic pair (ρ, v) an undamped
mode of frequency ω grows by a factor of about 1 + 0.27 (ωΔt)^4 a step, the predictor–corrector's
by 1 + 0.125 (ωΔt)^4 (the explicit midpoint rule); the artificial viscosity and the density
treatment damp both. Measured (benchmarks/integrator_error.py, 2D, dx = 0.01): with δ-SPH
(δ = 0.1) position Verlet gives the predictor–corrector's hydrostatic pressure, linear sloshing
period and damping to four digits at half the pair-loop evaluations; with MLS re-initialisation
alone (h = 1.5 dx, α = 0.01, no δ-SPH) the acoustic noise of water at rest grows (peak speed
5.3 % of √(g H) after 2 s against 0.6 %, pressure noise 17 times larger) and the first mode
comes out 1.6 % fast with ζ = 2.3 % against 1.2 % and 1.5 %. Hence the predictor–corrector
stays the default and "symplectic" is the choice for the δ-SPH numerics.

Time step (12):  Δt = CFL · min(Δt_f, Δt_cv),  CFL = 0.3,
    Δt_f  = min_a √(h / |f_a|)                       (f_a: acceleration of fluid particle a)
    Δt_cv = min_a h / (c_s + max_b |h v_ab·r_ab / (r_ab² + η²)|)

F = dv/dt is the interaction part plus gravity g = (0, 0, −g) and the body force −a_g(t) e_dir
of the base excitation in the tank frame. Boundary particles keep their prescribed position and
velocity; their density follows the continuity equation freely (it is their pressure that is kept
>= 0, see `eos.pressures`: clamping the density instead, as DualSPHysics does, forgets the
decompression when the liquid falls along a wall and ratchets the wall stiffer every cycle).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .eos import power
from .equations import FLUID

INTEGRATORS = {"predictor_corrector": 0, "symplectic": 1}  # the scene's numerics.integrator
SYMPLECTIC = INTEGRATORS["symplectic"]


_DT_CHUNK = 1024  # particles a chunk of `time_step` takes its maxima over


@njit(cache=True, parallel=True, nogil=True)
def time_step(acc, vsig, kind, rho, h, c0, rho0, gamma, body, cfl):
    """Δt = CFL · min(Δt_f, Δt_cv) of eq. (12) from the stage-1 rates; ``body`` (3,) is g plus
    the excitation body force.

    Δt_f = min_a √(h/|f_a|) and Δt_cv = min_a h/(c_a + vsig_a) are decreasing functions of
    |f_a|² and of c_a + vsig_a, and so are their rounded values (√ and ÷ round monotonically):
    each is taken, bitwise the same, from the largest |f_a|² and c_a + vsig_a, with no √ or ÷
    per particle (a third of the time), as the maxima of chunks (no n-long array; a maximum is
    the same in any order). The walls' rows add 0 to both maxima."""
    n = acc.shape[0]
    cexp = 0.5 * (gamma - 1.0)
    chunks = (n + _DT_CHUNK - 1) // _DT_CHUNK
    f2max = np.zeros(max(chunks, 1))
    cmax = np.zeros(max(chunks, 1))
    for c in prange(chunks):
        m2 = 0.0
        mc = 0.0
        for a in range(c * _DT_CHUNK, min(n, (c + 1) * _DT_CHUNK)):
            w = 1.0 if kind[a] == FLUID else 0.0
            fx = acc[a, 0] + body[0]
            fy = acc[a, 1] + body[1]
            fz = acc[a, 2] + body[2]
            m2 = max(m2, w * (fx * fx + fy * fy + fz * fz))
            mc = max(mc, w * (c0 * power(rho[a] / rho0, cexp) + vsig[a]))
        f2max[c] = m2
        cmax[c] = mc
    f2, cv = f2max.max(), cmax.max()
    tf = math.sqrt(h / math.sqrt(f2)) if f2 > 0.0 else np.inf
    tcv = h / cv if cv > 0.0 else np.inf
    return cfl * min(tf, tcv)


@njit(cache=True, parallel=True, nogil=True)
def predictor(pos, vel, rho, ene, pos0, vel0, rho0_, ene0, acc, drho, de, kind, body, dt, rho0):
    """Stage 1: save the state at t^n in ``*0`` and advance everything to t^{n+½}."""
    half = 0.5 * dt
    for a in prange(pos.shape[0]):
        rho0_[a] = rho[a]
        ene0[a] = ene[a]
        if kind[a] == FLUID:
            for k in range(3):
                pos0[a, k] = pos[a, k]
                vel0[a, k] = vel[a, k]
                pos[a, k] += half * vel[a, k]
                vel[a, k] += half * (acc[a, k] + body[k])
            rho[a] += half * drho[a]
            ene[a] += half * de[a]
        else:
            rho[a] += half * drho[a]


@njit(cache=True, parallel=True, nogil=True)
def corrector(pos, vel, rho, ene, pos0, vel0, rho0_, ene0, acc, drho, de, kind, body, dt, rho0):
    """Stage 2: advance from the saved t^n state with the rates at t^{n+½} to t^{n+1}."""
    half = 0.5 * dt
    for a in prange(pos.shape[0]):
        if kind[a] == FLUID:
            for k in range(3):
                f = acc[a, k] + body[k]
                pos[a, k] = pos0[a, k] + dt * (vel0[a, k] + half * f)
                vel[a, k] = vel0[a, k] + dt * f
            rho[a] = rho0_[a] + dt * drho[a]
            ene[a] = ene0[a] + dt * de[a]
        else:
            rho[a] = rho0_[a] + dt * drho[a]
