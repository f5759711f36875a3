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

Two optional wall terms of fluid–boundary pairs (`wall_rates`, a pass of their own after the
pair loop, so that the loop of every other scheme is left as it is):

- wall-only artificial viscosity beside the laminar viscosity: Π_ab of Monaghan with
  α = ``wall_alpha``, β = 0 (DualSPHysics' practice of a viscosity confined to the boundary
  interaction); it acts on every approaching pair, sliding ones included, so it damps the
  flow along the walls as much as the flow into them;
- repulsive wall force (Monaghan 1994, J. Comput. Phys. 110, 399–406) between a fluid and a
  boundary particle closer than r0 (`wall_reach`): dv_a/dt += D [(r0/r)¹² − (r0/r)⁴] r_ab/r²,
  a conservative short-range force (no dissipation) that stops a fluid particle short of the
  wall face where the DBC particles are not compressed enough to hold it: at the free surface
  by a wall, where wall and liquid pressures are both about zero and a shaken contact line
  drifts into the wall (measured: `fsi.studies.numerics_front`).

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
    wall_alpha (α of the wall-only artificial viscosity beside the laminar term, 0: off),
    wall_rep (D of the repulsive wall force [m²/s²], 0: off) and wall_r0 (its reach r0 [m]),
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
    wall_alpha: float = 0.0
    wall_rep: float = 0.0
    wall_r0: float = 0.0
    kernel: int = 0
    dim: int = 2
    visc: int = VISC_ARTIFICIAL
    energy: bool = False


_SCHEME_TYPES = (float,) * 15 + (int, int, int, bool)  # Scheme's fields, in order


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
    when v_ab·r_ab >= 0: `compute_rates` tests that before the call, `compute_rates_sym`
    passes min(μ_ab, 0) (Π(0) = 0 exactly)."""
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


def wall_reach(dx: float, dim: int) -> float:
    """r0 of `wall_repulsion`: 1.06 (dx/2) √dim, 6 % beyond the point of the wall face farthest
    from the first boundary layer's particles (dx/2 behind the face on a lattice of spacing
    dx: (dx/2) √dim away, between 2 particles in 2D and 4 in 3D), so that no fluid particle
    reaches the face unrepelled; a fluid particle on its lattice site, half a spacing in front
    of the face, lies dx from its nearest wall particle, beyond r0 (0.75 dx in 2D, 0.92 dx in
    3D)."""
    return 1.06 * 0.5 * dx * math.sqrt(dim)


@njit(cache=True, inline="always")
def wall_repulsion(d, r02, r2):
    """f = D [(r0/r)¹² − (r0/r)⁴] / r² for r < r0, else 0: the repulsive boundary force of
    Monaghan (1994) between a fluid particle a and a boundary particle b, per unit mass of a:
    dv_a/dt += f r_ab, and the wall takes −m_a f r_ab. ``d`` = D [m²/s²], ``r02`` = r0²."""
    if r2 >= r02:
        return 0.0
    q4 = (r02 / r2) ** 2
    return d * (q4 * q4 * q4 - q4) / r2


def has_wall_terms(par) -> bool:
    """Whether the scheme ``par`` has a wall term of `wall_rates` to add."""
    return par.wall_alpha > 0.0 or par.wall_rep > 0.0


@njit(cache=True, parallel=True, nogil=True)
def _wall_rows(nbr, count, kind, wstart, partners, fill):
    """Not ``fill``: wstart[a + 1] = the number of boundary particles in fluid particle a's
    list. ``fill``: those into partners[wstart[a]:wstart[a + 1]], in list order."""
    for a in prange(count.shape[0]):
        if kind[a] != FLUID:
            continue
        j = wstart[a] if fill else 0
        for k in range(count[a]):
            b = nbr[a, k]
            if kind[b] != FLUID:
                if fill:
                    partners[j] = b
                j += 1
        if not fill:
            wstart[a + 1] = j


@njit(cache=True, nogil=True)
def wall_pairs(nbr, count, kind):
    """The fluid–boundary pairs of a neighbour list, for `wall_rates`: (rows, wstart, partners)
    with rows the fluid particles that have a boundary particle in their list (ascending) and
    row i's boundary partners partners[wstart[i]:wstart[i + 1]], in list order. Made once per
    list: the wall terms then visit the particles near a wall only, not every list."""
    n = count.shape[0]
    cnt = np.zeros(n + 1, dtype=np.int64)
    _wall_rows(nbr, count, kind, cnt, np.empty(0, dtype=np.int64), False)
    m = 0
    for a in range(n):
        m += cnt[a + 1] > 0
        cnt[a + 1] += cnt[a]
    partners = np.empty(cnt[n], dtype=np.int64)
    _wall_rows(nbr, count, kind, cnt, partners, True)
    rows = np.empty(m, dtype=np.int64)
    wstart = np.empty(m + 1, dtype=np.int64)
    i = 0
    for a in range(n):
        if cnt[a + 1] > cnt[a]:
            rows[i] = a
            wstart[i] = cnt[a]
            i += 1
    wstart[m] = cnt[n]
    return rows, wstart, partners


@njit(cache=True, parallel=True, fastmath=True)
def wall_rates(pos, vel, rho, mass, pairs, par, acc, de):
    """Add the wall terms of the fluid–boundary pairs (the module docstring: the wall-only α,
    β = 0, and the repulsive wall force) to the rates acc[a] and, when ``par.energy``, de[a]
    of the fluid particles a near a wall, over the pairs of `wall_pairs`; each particle sums
    its own row in list order, so the rates are the same on any number of threads."""
    h, c0, walpha, wrep = par.h, par.c0, par.wall_alpha, par.wall_rep
    wr02 = par.wall_r0 * par.wall_r0
    kid, dim, energy = par.kernel, par.dim, par.energy
    eta2 = 0.01 * h * h
    r2max = (SUPPORT * h) ** 2
    rows, wstart, partners = pairs
    for i in prange(rows.shape[0]):
        a = rows[i]
        ax = 0.0
        ay = 0.0
        az = 0.0
        ea = 0.0
        for k in range(wstart[i], wstart[i + 1]):
            b = partners[k]
            dx = pos[a, 0] - pos[b, 0]
            dy = pos[a, 1] - pos[b, 1]
            dz = pos[a, 2] - pos[b, 2]
            r2 = dx * dx + dy * dy + dz * dz
            if r2 >= r2max:
                continue
            if wrep > 0.0:
                f = wall_repulsion(wrep, wr02, r2)
                ax += f * dx
                ay += f * dy
                az += f * dz
            if walpha > 0.0:
                vr = ((vel[a, 0] - vel[b, 0]) * dx + (vel[a, 1] - vel[b, 1]) * dy
                      + (vel[a, 2] - vel[b, 2]) * dz)  # fmt: skip
                if vr < 0.0:
                    fac = kernel_fac(kid, math.sqrt(r2), h, dim)
                    mu = viscous_mu(h, vr, 1.0 / (r2 + eta2))
                    pi = artificial_viscosity(mu, c0, 0.5 * (rho[a] + rho[b]), walpha, 0.0)
                    m_b = mass[b]
                    ax -= m_b * pi * fac * dx
                    ay -= m_b * pi * fac * dy
                    az -= m_b * pi * fac * dz
                    if energy:
                        ea += energy_term(m_b, 0.0, pi, fac * vr)
        acc[a, 0] += ax
        acc[a, 1] += ay
        acc[a, 2] += az
        de[a] += ea


@njit(cache=True, parallel=True, nogil=True)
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


class PairBlocks(NamedTuple):
    """The pairs of the symmetric pair loop `compute_rates_sym` and the fixed cut of the sorted
    particles into blocks (a Numba-typed record, from `pair_blocks`; it depends on the
    neighbour list only, never on the thread count).

    Particle a's partners are pairs[pstart[a] .. pstart[a+1]−1]: its list entries b > a,
    boundary–boundary pairs left out, in list order, packed one row after the other (the
    loop reads them in sequence; the rows of the dense table are as wide as the widest list,
    about three times the mean, and the loop read them 1.1 times slower). Block c owns the
    particles start[c] .. start[c+1]−1 and writes only their rows of the accumulator; what
    its pairs give to particles start[c+1] .. top[c]−1 beyond it goes to its own halo rows
    n + offset[c] .. n + offset[c+1]−1 (one per particle, in order)."""

    start: np.ndarray  # (K + 1,) int64
    top: np.ndarray  # (K,) int64: 1 + the highest partner index of the block (>= start[c+1])
    offset: np.ndarray  # (K + 1,) int64
    pstart: np.ndarray  # (N + 1,) int64
    pairs: np.ndarray  # (pstart[N],) uint32
    widest: int  # the longest row of ``pairs``


RATE_COLUMNS = 8  # accumulator row: dv/dt (3), dρ/dt, de/dt, v_sig, padding (64 bytes)
MIN_BLOCKS = 8
MAX_BLOCKS = 64


@njit(cache=True, parallel=True, nogil=True)
def upper_rows(nbr, count, kind, pstart, pairs, far, fill):
    """Not ``fill``: pstart[a + 1] = the number of a's partners (list entries b > a, not both
    boundary particles). ``fill``: the partners of each a into pairs[pstart[a]:pstart[a + 1]]
    (pstart then the prefix sum), in list order, and far[a] = max(a, its highest partner)."""
    for a in prange(count.shape[0]):
        fluid_a = kind[a] == FLUID
        j = pstart[a] if fill else 0
        f = a
        for k in range(count[a]):
            b = nbr[a, k]
            if b > a and (fluid_a or kind[b] == FLUID):
                if fill:
                    pairs[j] = b
                    f = max(f, b)
                j += 1
        if fill:
            far[a] = f
        else:
            pstart[a + 1] = j


@njit(cache=True, nogil=True)
def pair_blocks(nbr, count, kind):
    """`PairBlocks` of a neighbour list (nbr[a, :count[a]]; any order within a row).

    K = n / (widest index reach of a particle's partners), kept within [8, 64] (and at most
    n/32): enough blocks for the threads of a machine, while the halos, K times the reach,
    stay about one row per particle. The cuts balance the partners (the cost of a particle),
    so that K blocks dealt in equal numbers to the threads give each the same work. K is a
    multiple of 8 (where there are 8 blocks or more), so that 2, 4 or 8 threads are dealt
    equal numbers of blocks: the parallel loop deals its iterations in contiguous equal shares,
    and 9 blocks on 2 threads give one thread 5/9 of the work, a two-thread ceiling of 1.8x
    (measured on the flowing 3D dam break of `fsi bench sph` at 5.7e4 fluid particles, where
    n / reach goes from 10 to 9 and 8 as the flow spreads; at the bench's 2e4 it stays 8)."""
    n = count.shape[0]
    pstart = np.zeros(n + 1, dtype=np.int64)
    pairs = np.empty(0, dtype=np.uint32)
    far = np.empty(n, dtype=np.int64)  # the highest partner index of each particle
    upper_rows(nbr, count, kind, pstart, pairs, far, False)
    widest = 0
    for a in range(n):
        widest = max(widest, pstart[a + 1])
        pstart[a + 1] += pstart[a]
    pairs = np.empty(pstart[n], dtype=np.uint32)
    upper_rows(nbr, count, kind, pstart, pairs, far, True)
    reach = 1
    cost = np.zeros(n + 1, dtype=np.int64)
    for a in range(n):
        reach = max(reach, far[a] - a)
        cost[a + 1] = cost[a] + pstart[a + 1] - pstart[a] + 1
    k = min(max(n // reach, MIN_BLOCKS), MAX_BLOCKS, max(n // 32, 1))
    if k >= MIN_BLOCKS:
        k -= k % MIN_BLOCKS
    start = np.empty(k + 1, dtype=np.int64)
    start[0] = 0
    start[k] = n
    j = 0
    for c in range(1, k):
        target = cost[n] * c // k
        while cost[j] < target:
            j += 1
        start[c] = j
    top = np.empty(k, dtype=np.int64)
    offset = np.zeros(k + 1, dtype=np.int64)
    for c in range(k):
        hi = start[c + 1]
        t = hi
        for a in range(start[c], hi):
            t = max(t, far[a] + 1)
        top[c] = t
        offset[c + 1] = offset[c] + t - hi
    return PairBlocks(start, top, offset, pstart, pairs, widest)


def rate_rows(blocks: PairBlocks, n: int) -> int:
    """Rows the accumulator of `compute_rates_sym` needs: n own rows and the halo rows."""
    return n + int(blocks.offset[-1])


def rate_buffer(blocks: PairBlocks, n: int, spare: float = 0.0) -> np.ndarray:
    """An accumulator for `compute_rates_sym` (uninitialised: the loop zeroes what it uses),
    with a ``spare`` fraction of rows beyond `rate_rows` for the lists to come."""
    return np.empty((int((1.0 + spare) * rate_rows(blocks, n)), RATE_COLUMNS))


def buffer_bytes(n: int) -> int:
    """Bytes of `rate_buffer` for n particles, bounded by 2 n rows of 64 bytes (the halos
    come to about one row per particle, `pair_blocks`)."""
    return 2 * n * RATE_COLUMNS * 8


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
def compute_rates_sym(pos, vel, rho, p, mass, kind, par, blocks, buf, acc, drho, de, vsig,
                      npair):  # fmt: skip
    """The same rates as `compute_rates`, each pair evaluated once (b > a) and given to both,
    summed in an order fixed by the particles and their neighbour list alone (through
    ``blocks``, `pair_blocks`), so that the rates are bitwise the same on any number of threads.

    ∇_b W_ba = −∇_a W_ab and v_ba = −v_ab, so one kernel evaluation serves both particles:
    continuity m_b F v_ab·r_ab → a and m_a F v_ab·r_ab → b; momentum −m_b(...)F r_ab → a and
    +m_a(...)F r_ab → b; δ-SPH and the laminar term change sign for b.
    ``npair[a]`` counts the pairs (a, b > a) evaluated, each pair once (2 Σ npair is the
    count of `compute_rates`; a per-particle count of both sides cost 4 % of the loop).

    Order of the sums: the sorted particles are cut into the fixed blocks of ``blocks``
    (`pair_blocks`), processed in parallel, each in particle order. A block owns its rows of
    ``buf`` (from `rate_buffer`): a particle's row gets the shares of the pairs (a', a) of its
    block with a' < a, then the sum of its own pairs (a, b > a), summed in list order in
    registers (a sum kept in its row instead waits on the memory round trip of the previous
    pair's store: the loop ran 1.3 times slower); the shares its block's pairs give beyond
    the block go to the block's halo rows. A second pass adds the halo rows of the earlier
    blocks to each row, block by block in ascending order, and writes the rates. Which thread
    runs a block changes nothing (no per-thread buffers, no atomics).

    A particle's partners (blocks.pairs) are read in two passes: the first computes r_ab of
    each and keeps, without a branch, those within 2h with their separation; the second
    evaluates their terms. About a third of the partners lie in the skin of the list
    (2h <= r_ab < 2h + skin), at random: a branch on r_ab in one pass was mispredicted and
    cost the loop 1.15 times its time.
    Π_ab is evaluated for every pair with min(μ_ab, 0), which is exactly 0 for a receding
    pair (μ_ab >= 0), so no branch on the sign of v_ab·r_ab either (about half the pairs
    each way, at random: that branch cost the loop 1.2 times its time)."""
    dhc, hydro, eta2, r2max = scheme_constants(par)
    h, c0, alpha, beta, nu, wvisc = par.h, par.c0, par.alpha, par.beta, par.nu, par.wall_visc
    kid, dim, visc, energy = par.kernel, par.dim, par.visc, par.energy
    n = pos.shape[0]
    start, top, offset = blocks.start, blocks.top, blocks.offset
    pstart, pairs = blocks.pstart, blocks.pairs
    nblk = start.shape[0] - 1
    ncol = 6  # the columns in use (a row is padded to 64 bytes)
    pr = pressure_over_rho2(p, rho)
    for c in prange(nblk):
        lo = start[c]
        hi = start[c + 1]
        base = n + offset[c] - hi  # the halo row of a particle b >= hi is base + b
        sel = np.empty(blocks.widest, dtype=np.uint32)  # a row's partners with r_ab < 2h
        sep = np.empty((blocks.widest, 4))  # and their x_ab, y_ab, z_ab, r_ab²
        for i in range(lo, hi):
            for j in range(ncol):
                buf[i, j] = 0.0
        for i in range(n + offset[c], n + offset[c + 1]):
            for j in range(ncol):
                buf[i, j] = 0.0
        for a in range(lo, hi):
            xa = pos[a, 0]
            ya = pos[a, 1]
            za = pos[a, 2]
            ua = vel[a, 0]
            va = vel[a, 1]
            wa = vel[a, 2]
            rho_a = rho[a]
            m_a = mass[a]
            pr_a = pr[a]
            vol_a = m_a / rho_a
            fluid_a = kind[a] == FLUID
            ax = 0.0
            ay = 0.0
            az = 0.0
            dr = 0.0
            ea = 0.0
            vs = 0.0
            ni = 0
            m = 0  # pass 1: the pairs to evaluate, without a branch
            for k in range(pstart[a], pstart[a + 1]):
                b = pairs[k]  # unsigned: no negative-index wrap on its loads
                dx = xa - pos[b, 0]
                dy = ya - pos[b, 1]
                dz = za - pos[b, 2]
                r2 = dx * dx + dy * dy + dz * dz
                sel[m] = b
                sep[m, 0] = dx
                sep[m, 1] = dy
                sep[m, 2] = dz
                sep[m, 3] = r2
                m += r2 < r2max
            for t in range(m):  # pass 2: the pairs' terms
                b = sel[t]
                fluid_b = kind[b] == FLUID
                dx = sep[t, 0]
                dy = sep[t, 1]
                dz = sep[t, 2]
                r2 = sep[t, 3]
                row = b if b < hi else base + b
                ni += 1
                fac = kernel_fac(kid, math.sqrt(r2), h, dim)
                dvx = ua - vel[b, 0]
                dvy = va - vel[b, 1]
                dvz = wa - vel[b, 2]
                vr = dvx * dx + dvy * dy + dvz * dz
                m_b = mass[b]
                rho_b = rho[b]
                dra = continuity_term(m_b, fac * vr)
                drb = continuity_term(m_a, fac * vr)
                inv = 1.0 / (r2 + eta2)
                mu = viscous_mu(h, vr, inv)
                pterm = pressure_term(pr_a, pr[b])
                both = fluid_a and fluid_b
                pi_ab = 0.0
                if visc == VISC_ARTIFICIAL:
                    rhobar = 0.5 * (rho_a + rho_b)
                    pi_ab = artificial_viscosity(min(mu, 0.0), c0, rhobar, alpha, beta)
                    pi_ab = pi_ab if both else pi_ab * wvisc
                else:
                    sl = laminar_viscosity(nu, fac, r2, inv, rho_a, rho_b)
                    if not both:
                        sl *= wvisc
                    if fluid_a:
                        ax += m_b * sl * dvx
                        ay += m_b * sl * dvy
                        az += m_b * sl * dvz
                    if fluid_b:
                        buf[row, 0] -= m_a * sl * dvx
                        buf[row, 1] -= m_a * sl * dvy
                        buf[row, 2] -= m_a * sl * dvz
                f = momentum_term(pterm, pi_ab, fac)
                amu = abs(mu)
                if fluid_a:
                    ax -= m_b * f * dx
                    ay -= m_b * f * dy
                    az -= m_b * f * dz
                    if energy:
                        ea += energy_term(m_b, pterm, pi_ab, fac * vr)
                    vs = max(vs, amu)
                if fluid_b:
                    buf[row, 0] += m_a * f * dx
                    buf[row, 1] += m_a * f * dy
                    buf[row, 2] += m_a * f * dz
                    if energy:
                        buf[row, 4] += energy_term(m_a, pterm, pi_ab, fac * vr)
                    buf[row, 5] = max(buf[row, 5], amu)
                if dhc > 0.0 and both:
                    d = density_diffusion(dhc, rho_a, rho_b, hydro * dz, fac, r2, inv)
                    dra += d * (m_b / rho_b)
                    drb -= d * vol_a
                dr += dra
                buf[row, 3] += drb
            buf[a, 0] += ax
            buf[a, 1] += ay
            buf[a, 2] += az
            buf[a, 3] += dr
            buf[a, 4] += ea
            buf[a, 5] = max(buf[a, 5], vs)
            npair[a] = ni
    for c in prange(nblk):
        lo = start[c]
        hi = start[c + 1]
        for c2 in range(c):  # the halos of the earlier blocks that reach into this one
            end = min(hi, top[c2])
            base = n + offset[c2] - start[c2 + 1]
            for x in range(lo, end):
                for j in range(5):
                    buf[x, j] += buf[base + x, j]
                buf[x, 5] = max(buf[x, 5], buf[base + x, 5])
        for x in range(lo, hi):
            acc[x, 0] = buf[x, 0]
            acc[x, 1] = buf[x, 1]
            acc[x, 2] = buf[x, 2]
            drho[x] = buf[x, 3]
            de[x] = buf[x, 4]
            vsig[x] = buf[x, 5]


@njit(cache=True, parallel=True, nogil=True)
def boundary_forces(ids, pos, vel, rho, p, mass, kind, nbr, count, par):
    """Force (M, 3) of the fluid on each boundary particle of ``ids``: minus the forces of (4)
    (and of the wall terms of `wall_rates`) that the particle exerts on its fluid neighbours f,

        F_b = Σ_f m_f m_b (P_f/ρ_f² + P_b/ρ_b² + Π_fb) ∇_f W_fb  (− the laminar term),

    evaluated pair by pair as the fluid sees it (the neighbour list of a boundary particle
    holds its fluid neighbours only), so Σ_b F_b·v_b is exactly the power the wall particles
    put into the fluid."""
    dhc, hydro, eta2, r2max = scheme_constants(par)
    h, c0, alpha, beta, nu, wvisc = par.h, par.c0, par.alpha, par.beta, par.nu, par.wall_visc
    walpha, wrep, wr02 = par.wall_alpha, par.wall_rep, par.wall_r0 * par.wall_r0
    kid, dim, visc = par.kernel, par.dim, par.visc
    out = np.zeros((ids.shape[0], 3))
    for i in prange(ids.shape[0]):  # one row each: the same sums on any thread count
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
                if walpha > 0.0 and vr < 0.0:  # the wall terms of `wall_rates`
                    mu = viscous_mu(h, vr, inv)
                    pi_fb = artificial_viscosity(mu, c0, 0.5 * (rho[f] + rho[b]), walpha, 0.0)
            pterm = pressure_term(p[f] / (rho[f] * rho[f]), pb)
            c = m_f * m_b * momentum_term(pterm, pi_fb, fac)
            if wrep > 0.0:
                c -= m_f * wall_repulsion(wrep, wr02, r2)
            fx += c * dx
            fy += c * dy
            fz += c * dz
        out[i, 0] = fx
        out[i, 1] = fy
        out[i, 2] = fz
    return out
