"""The SPH equations: one small function per physical term, and the loop over particle pairs.

Notation (PySPH / DualSPHysics): particle a (``d_``, destination) receives from its neighbour b
(``s_``, source); r_ab = r_a − r_b, v_ab = v_a − v_b, ∇_a W_ab = F(r) r_ab with F = (dW/dr)/r
(`kernels.kernel_fac`), η² = 0.01 h² keeps 1/r² finite.

Terms (equation numbers are the paper's; all summed over the neighbours b of a):

- continuity (5):      dρ_a/dt = Σ m_b v_ab·∇_a W_ab
- momentum (4):        dv_a/dt = −Σ m_b (P_a/ρ_a² + P_b/ρ_b² + Π_ab) ∇_a W_ab + g (+ body force)
- artificial viscosity (Monaghan 1992): Π_ab = (−α c̄ μ_ab + β μ_ab²) / ρ̄_ab when v_ab·r_ab < 0,
                         μ_ab = h v_ab·r_ab / (r_ab² + η²), else 0
- laminar viscosity (Lo & Shao 2002; Morris et al. 1997), replaces Π:
                         dv_a/dt += Σ m_b 4 ν (r_ab·∇_a W_ab) / ((ρ_a + ρ_b)(r_ab² + η²)) v_ab
- density diffusion (δ-SPH, Molteni & Colagrossi 2009), fluid–fluid pairs:
                         dρ_a/dt += 2 δ h c0 Σ (ρ_a − ρ_b + Δρ^H_ba)(r_ab·∇_a W_ab)/(r_ab² + η²) V_b
                         V_b = m_b/ρ_b; Δρ^H_ba = ρ0 g (z_a − z_b)/c0² removes the hydrostatic part
                         of the density difference (Fourtakas et al. 2019, linearised), so that a
                         fluid at rest stays at rest; ``hydrostatic=False`` gives the original.
- energy (11), optional: de_a/dt = ½ Σ m_b (P_a/ρ_a² + P_b/ρ_b² + Π_ab) v_ab·∇_a W_ab

Dynamic boundary particles (Crespo et al. 2007) obey the continuity equation with their fluid
neighbours only (boundary–boundary pairs of one wall have v_ab = 0 for a rigid wall and would be
spurious for a deforming one); they exert the pressure and viscous forces of (4) on the fluid.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .kernels import SUPPORT, kernel_fac

FLUID = 0
BOUNDARY = 1

VISC_ARTIFICIAL = 0
VISC_LAMINAR = 1
VISCOSITY = {"artificial": VISC_ARTIFICIAL, "laminar": VISC_LAMINAR}


class Scheme(NamedTuple):
    """The named parameters of the pair loops (a Numba-typed record; built once per solver).

    h smoothing length [m], rho0 reference density, b and gamma of the Tait equation (6), c0
    sound speed, alpha and beta of Monaghan's viscosity, nu kinematic viscosity (laminar
    term), delta of δ-SPH (0: off), g gravity, hydrostatic (factor on the Δρ^H correction
    of δ-SPH: 1 on, 0 the original scheme),
    wall_visc (factor on the viscous term of fluid–boundary pairs, 1 = as fluid–fluid),
    kernel (registry id, `kernels`), dim (2 or 3), visc (VISC_*), energy (integrate (11))."""

    h: float
    rho0: float
    b: float
    gamma: float
    c0: float
    alpha: float
    beta: float
    nu: float
    delta: float
    g: float
    hydrostatic: float = 1.0
    wall_visc: float = 1.0
    kernel: int = 0
    dim: int = 2
    visc: int = VISC_ARTIFICIAL
    energy: bool = False


_SCHEME_TYPES = (float,) * 12 + (int, int, int, bool)  # Scheme's fields, in order


def make_scheme(**kw) -> Scheme:
    """A `Scheme` with every value converted to its field's type, so that the compiled loops see
    one signature whether a caller passes 1 or 1.0."""
    s = Scheme(**kw)
    return Scheme(*(t(v) for t, v in zip(_SCHEME_TYPES, s, strict=True)))


# -------------------------------------------------------------------------------------------
# One pair's terms: the only implementation, inlined into every loop (`compute_rates`,
# `compute_rates_sym`, `boundary_forces`, the benchmark's plain cell-list loop).
# F = fac = (dW/dr)/r, inv = 1/(r_ab² + η²), vr = v_ab·r_ab.


@njit(cache=True, inline="always")
def viscous_mu(h, vr, inv):
    """μ_ab = h v_ab·r_ab / (r_ab² + η²) of Monaghan's viscosity, also the signal speed of (12)."""
    return h * vr * inv


@njit(cache=True, inline="always")
def artificial_viscosity(mu, cbar, rhobar, alpha, beta):
    """Π_ab of Monaghan (1992) for an approaching pair: (−α c̄ μ_ab + β μ_ab²)/ρ̄_ab. Π_ab = 0
    when v_ab·r_ab >= 0; the loops test that before the call (a test in here, inlined, costs
    the 3D pair loop about 8 % with Numba 0.56)."""
    return (-alpha * cbar * mu + beta * mu * mu) / rhobar


@njit(cache=True, inline="always")
def pressure_term(pr_a, pr_b):
    """P_a/ρ_a² + P_b/ρ_b² of the momentum equation (4), from P/ρ² per particle
    (`pressure_over_rho2`)."""
    return pr_a + pr_b


@njit(cache=True, inline="always")
def momentum_term(pterm, pi_ab, fac):
    """(P_a/ρ_a² + P_b/ρ_b² + Π_ab) F: dv_a/dt −= m_b · this · r_ab and dv_b/dt += m_a · this ·
    r_ab (eq. 4, ∇_a W_ab = F r_ab = −∇_b W_ba)."""
    return (pterm + pi_ab) * fac


@njit(cache=True, inline="always")
def laminar_viscosity(nu, fac, r2, inv, rho_a, rho_b):
    """s = 4 ν (r_ab·∇_a W_ab) / ((ρ_a + ρ_b)(r_ab² + η²)) of Lo & Shao (2002): dv_a/dt += m_b s
    v_ab and dv_b/dt −= m_a s v_ab (s <= 0: it damps v_ab)."""
    return 4.0 * nu * fac * r2 * inv / (rho_a + rho_b)


@njit(cache=True, inline="always")
def continuity_term(m_b, vdw):
    """m_b v_ab·∇_a W_ab, one pair's share of the continuity equation (5) (vdw = F v_ab·r_ab)."""
    return m_b * vdw


@njit(cache=True, inline="always")
def density_diffusion(dhc, rho_a, rho_b, drho_h, fac, r2, inv):
    """d = 2 δ h c0 (ρ_a − ρ_b + Δρ^H_ba) (r_ab·∇_a W_ab)/(r_ab² + η²) of δ-SPH (Molteni &
    Colagrossi 2009): dρ_a/dt += d V_b and dρ_b/dt −= d V_a.

    ``dhc`` = δ h c0; ``drho_h`` = Δρ^H_ba = ρ^H_b − ρ^H_a, the hydrostatic density difference
    (0 for the original scheme)."""
    return 2.0 * dhc * (rho_a - rho_b + drho_h) * fac * r2 * inv


@njit(cache=True, inline="always")
def energy_term(m_b, pterm, pi_ab, vdw):
    """½ m_b (P_a/ρ_a² + P_b/ρ_b² + Π_ab) v_ab·∇_a W_ab, one pair's share of eq. (11)."""
    return 0.5 * m_b * (pterm + pi_ab) * vdw


@njit(cache=True, parallel=True)
def pressure_over_rho2(p, rho):
    """P_a/ρ_a² per particle, so that a pair of (4) costs no division."""
    pr = np.empty(p.shape[0])
    for a in prange(p.shape[0]):
        pr[a] = p[a] / (rho[a] * rho[a])
    return pr


@njit(cache=True, inline="always")
def scheme_constants(par):
    """The constants every pair loop derives from the `Scheme` ``par``, in one place:
    δ h c0 (δ-SPH), the hydrostatic δ-SPH factor g ρ0 / c0² (Δρ^H_ba = this · (z_a − z_b); 0
    when ``par.hydrostatic`` = 0), η² = 0.01 h² (the singularity guard of Π and Δt_cv) and
    the squared support (2h)²."""
    h = par.h
    c0 = par.c0
    dhc = par.delta * h * c0
    hydro = par.hydrostatic * par.g * par.rho0 / (c0 * c0)
    eta2 = 0.01 * h * h
    r2max = (SUPPORT * h) ** 2
    return dhc, hydro, eta2, r2max


def rate_buffers(nchunk: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The per-worker accumulators of `compute_rates_sym`: (nchunk, n, 6) float64 and
    (nchunk, n) int32, allocated once per solver (`buffer_bytes` is their size)."""
    return np.zeros((nchunk, n, 6)), np.zeros((nchunk, n), dtype=np.int32)


def buffer_bytes(nchunk: int, n: int) -> int:
    """Bytes of `rate_buffers` (nchunk, n): 52 per particle and worker thread."""
    return nchunk * n * (6 * 8 + 4)


@njit(cache=True, parallel=True, fastmath=True)
def compute_rates(pos, vel, rho, p, mass, kind, nbr, count, par, acc, drho, de, vsig, npair):
    """Rates of every particle a from its neighbour list, each pair seen from both sides (the
    reference for `compute_rates_sym`; the same term functions).

    Writes acc[a] (interaction part of dv/dt, gravity and body force excluded), drho[a],
    de[a] (when ``par.energy``), vsig[a] = max_b |h v_ab·r_ab/(r_ab² + η²)| (time step (12))
    and npair[a], the number of pairs evaluated (r_ab < 2h; the list also holds the skin).
    """
    dhc, hydro, eta2, r2max = scheme_constants(par)
    h, c0, alpha, beta, nu, wvisc = par.h, par.c0, par.alpha, par.beta, par.nu, par.wall_visc
    kid, dim, visc, energy = par.kernel, par.dim, par.visc, par.energy
    npart = pos.shape[0]
    pr = pressure_over_rho2(p, rho)  # a separate function: the two loops must not be fused
    for a in prange(npart):
        xa = pos[a, 0]
        ya = pos[a, 1]
        za = pos[a, 2]
        ua = vel[a, 0]
        va = vel[a, 1]
        wa = vel[a, 2]
        rho_a = rho[a]
        ax = 0.0
        ay = 0.0
        az = 0.0
        dr = 0.0
        ea = 0.0
        vs = 0.0
        fluid_a = kind[a] == FLUID
        ni = 0
        for k in range(count[a]):
            b = nbr[a, k]
            if b == a:
                continue
            if not fluid_a and kind[b] != FLUID:
                continue
            dx = xa - pos[b, 0]
            dy = ya - pos[b, 1]
            dz = za - pos[b, 2]
            r2 = dx * dx + dy * dy + dz * dz
            if r2 >= r2max:
                continue
            ni += 1
            fac = kernel_fac(kid, math.sqrt(r2), h, dim)
            dvx = ua - vel[b, 0]
            dvy = va - vel[b, 1]
            dvz = wa - vel[b, 2]
            vr = dvx * dx + dvy * dy + dvz * dz
            m_b = mass[b]
            dr += continuity_term(m_b, fac * vr)
            if not fluid_a:
                continue
            rho_b = rho[b]
            inv = 1.0 / (r2 + eta2)
            mu = viscous_mu(h, vr, inv)
            fluid_b = kind[b] == FLUID
            pterm = pressure_term(pr[a], pr[b])
            pi_ab = 0.0
            if visc == VISC_ARTIFICIAL:
                if vr < 0.0:
                    pi_ab = artificial_viscosity(mu, c0, 0.5 * (rho_a + rho_b), alpha, beta)
                    if not fluid_b:
                        pi_ab *= wvisc
            else:
                sl = laminar_viscosity(nu, fac, r2, inv, rho_a, rho_b)
                if not fluid_b:
                    sl *= wvisc
                ax += m_b * sl * dvx
                ay += m_b * sl * dvy
                az += m_b * sl * dvz
            f = momentum_term(pterm, pi_ab, fac)
            ax -= m_b * f * dx
            ay -= m_b * f * dy
            az -= m_b * f * dz
            if dhc > 0.0 and fluid_b:
                dr += density_diffusion(dhc, rho_a, rho_b, hydro * dz, fac, r2, inv) * (m_b / rho_b)
            if energy:
                ea += energy_term(m_b, pterm, pi_ab, fac * vr)
            mu = abs(mu)
            if mu > vs:
                vs = mu
        acc[a, 0] = ax
        acc[a, 1] = ay
        acc[a, 2] = az
        drho[a] = dr
        de[a] = ea
        vsig[a] = vs
        npair[a] = ni


@njit(cache=True, parallel=True, fastmath=True)
def compute_rates_sym(pos, vel, rho, p, mass, kind, nbr, count, par, acc, drho, de, vsig, npair,
                      buf, cnt):  # fmt: skip
    """The same rates as `compute_rates`, each pair evaluated once (b > a) and given to both.

    ∇_b W_ba = −∇_a W_ab and v_ba = −v_ab, so one kernel evaluation serves both particles:
    continuity m_b F v_ab·r_ab → a and m_a F v_ab·r_ab → b; momentum −m_b(...)F r_ab → a and
    +m_a(...)F r_ab → b; δ-SPH and the laminar term change sign for b. The particles are cut
    into blocks of 256 dealt round-robin to nchunk = buf.shape[0] workers (one per thread),
    each accumulating into its own slice of ``buf`` (nchunk, >= n, 6) and ``cnt`` (nchunk,
    >= n), from `rate_buffers` (no races, no atomics; zeroed here); they are summed at the end.
    """
    dhc, hydro, eta2, r2max = scheme_constants(par)
    h, c0, alpha, beta, nu, wvisc = par.h, par.c0, par.alpha, par.beta, par.nu, par.wall_visc
    kid, dim, visc, energy = par.kernel, par.dim, par.visc, par.energy
    n = pos.shape[0]
    nchunk = buf.shape[0]
    pr = pressure_over_rho2(p, rho)
    block = 256
    nblocks = (n + block - 1) // block
    for c in prange(nchunk):
        bc = buf[c]  # ax, ay, az, drho, de, vsig
        nc = cnt[c]
        for a in range(n):  # (a slice assignment here trips Numba 0.56's parfor pass)
            for j in range(6):
                bc[a, j] = 0.0
            nc[a] = 0
        for blk in range(c, nblocks, nchunk):  # blocks dealt round-robin: balanced load
            for a in range(blk * block, min((blk + 1) * block, n)):
                xa = pos[a, 0]
                ya = pos[a, 1]
                za = pos[a, 2]
                ua = vel[a, 0]
                va = vel[a, 1]
                wa = vel[a, 2]
                rho_a = rho[a]
                m_a = mass[a]
                fluid_a = kind[a] == FLUID
                for k in range(count[a]):
                    b = nbr[a, k]
                    if b <= a:
                        continue
                    fluid_b = kind[b] == FLUID
                    if not fluid_a and not fluid_b:
                        continue
                    dx = xa - pos[b, 0]
                    dy = ya - pos[b, 1]
                    dz = za - pos[b, 2]
                    r2 = dx * dx + dy * dy + dz * dz
                    if r2 >= r2max:
                        continue
                    nc[a] += 1
                    nc[b] += 1
                    fac = kernel_fac(kid, math.sqrt(r2), h, dim)
                    dvx = ua - vel[b, 0]
                    dvy = va - vel[b, 1]
                    dvz = wa - vel[b, 2]
                    vr = dvx * dx + dvy * dy + dvz * dz
                    m_b = mass[b]
                    bc[a, 3] += continuity_term(m_b, fac * vr)
                    bc[b, 3] += continuity_term(m_a, fac * vr)
                    rho_b = rho[b]
                    inv = 1.0 / (r2 + eta2)
                    mu = viscous_mu(h, vr, inv)
                    pterm = pressure_term(pr[a], pr[b])
                    pi_ab = 0.0
                    if visc == VISC_ARTIFICIAL:
                        if vr < 0.0:
                            rhobar = 0.5 * (rho_a + rho_b)
                            pi_ab = artificial_viscosity(mu, c0, rhobar, alpha, beta)
                            if not (fluid_a and fluid_b):
                                pi_ab *= wvisc
                    else:
                        sl = laminar_viscosity(nu, fac, r2, inv, rho_a, rho_b)
                        if not (fluid_a and fluid_b):
                            sl *= wvisc
                        if fluid_a:
                            bc[a, 0] += m_b * sl * dvx
                            bc[a, 1] += m_b * sl * dvy
                            bc[a, 2] += m_b * sl * dvz
                        if fluid_b:
                            bc[b, 0] -= m_a * sl * dvx
                            bc[b, 1] -= m_a * sl * dvy
                            bc[b, 2] -= m_a * sl * dvz
                    f = momentum_term(pterm, pi_ab, fac)
                    amu = abs(mu)
                    if fluid_a:
                        bc[a, 0] -= m_b * f * dx
                        bc[a, 1] -= m_b * f * dy
                        bc[a, 2] -= m_b * f * dz
                        if energy:
                            bc[a, 4] += energy_term(m_b, pterm, pi_ab, fac * vr)
                        if amu > bc[a, 5]:
                            bc[a, 5] = amu
                    if fluid_b:
                        bc[b, 0] += m_a * f * dx
                        bc[b, 1] += m_a * f * dy
                        bc[b, 2] += m_a * f * dz
                        if energy:
                            bc[b, 4] += energy_term(m_a, pterm, pi_ab, fac * vr)
                        if amu > bc[b, 5]:
                            bc[b, 5] = amu
                    if dhc > 0.0 and fluid_a and fluid_b:
                        d = density_diffusion(dhc, rho_a, rho_b, hydro * dz, fac, r2, inv)
                        bc[a, 3] += d * (m_b / rho_b)
                        bc[b, 3] -= d * (m_a / rho_a)
    for a in prange(n):
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        s3 = 0.0
        s4 = 0.0
        s5 = 0.0
        ni = 0
        for c in range(nchunk):
            s0 += buf[c, a, 0]
            s1 += buf[c, a, 1]
            s2 += buf[c, a, 2]
            s3 += buf[c, a, 3]
            s4 += buf[c, a, 4]
            s5 = max(s5, buf[c, a, 5])
            ni += cnt[c, a]
        acc[a, 0] = s0
        acc[a, 1] = s1
        acc[a, 2] = s2
        drho[a] = s3
        de[a] = s4
        vsig[a] = s5
        npair[a] = ni


@njit(cache=True)
def boundary_forces(ids, pos, vel, rho, p, mass, kind, nbr, count, par):
    """Force (M, 3) of the fluid on each boundary particle of ``ids``: minus the forces of (4)
    that the particle exerts on its fluid neighbours f,

        F_b = Σ_f m_f m_b (P_f/ρ_f² + P_b/ρ_b² + Π_fb) ∇_f W_fb  (− the laminar term),

    evaluated pair by pair as the fluid sees it (the neighbour list of a boundary particle
    holds its fluid neighbours only), so Σ_b F_b·v_b is exactly the power the wall particles
    put into the fluid."""
    dhc, hydro, eta2, r2max = scheme_constants(par)
    h, c0, alpha, beta, nu, wvisc = par.h, par.c0, par.alpha, par.beta, par.nu, par.wall_visc
    kid, dim, visc = par.kernel, par.dim, par.visc
    out = np.zeros((ids.shape[0], 3))
    for i in range(ids.shape[0]):
        b = ids[i]
        m_b = mass[b]
        pb = p[b] / (rho[b] * rho[b])
        fx = 0.0
        fy = 0.0
        fz = 0.0
        for k in range(count[b]):
            f = nbr[b, k]
            if kind[f] != FLUID:
                continue
            dx = pos[f, 0] - pos[b, 0]
            dy = pos[f, 1] - pos[b, 1]
            dz = pos[f, 2] - pos[b, 2]
            r2 = dx * dx + dy * dy + dz * dz
            if r2 >= r2max:
                continue
            fac = kernel_fac(kid, math.sqrt(r2), h, dim)
            dvx = vel[f, 0] - vel[b, 0]
            dvy = vel[f, 1] - vel[b, 1]
            dvz = vel[f, 2] - vel[b, 2]
            vr = dvx * dx + dvy * dy + dvz * dz
            inv = 1.0 / (r2 + eta2)
            m_f = mass[f]
            pi_fb = 0.0
            if visc == VISC_ARTIFICIAL:
                if vr < 0.0:
                    mu = viscous_mu(h, vr, inv)
                    rhobar = 0.5 * (rho[f] + rho[b])
                    pi_fb = wvisc * artificial_viscosity(mu, c0, rhobar, alpha, beta)
            else:
                sl = wvisc * m_f * m_b * laminar_viscosity(nu, fac, r2, inv, rho[f], rho[b])
                fx -= sl * dvx
                fy -= sl * dvy
                fz -= sl * dvz
            pterm = pressure_term(p[f] / (rho[f] * rho[f]), pb)
            c = m_f * m_b * momentum_term(pterm, pi_fb, fac)
            fx += c * dx
            fy += c * dy
            fz += c * dz
        out[i, 0] = fx
        out[i, 1] = fy
        out[i, 2] = fz
    return out
