"""Linear potential theory of sloshing in a 2D rectangular tank: free modes and the forced
response from rest to a base acceleration a(t) = a0 sin(ωt) (the reference of the forced
sloshing test and study).

Tank 0 <= x <= L, still water depth H, z measured up from the still surface (−H <= z <= 0),
gravity g. In the tank frame the base acceleration a(t) along x is the body force −a(t) e_x,
with potential a(t) x. Inviscid, irrotational, small amplitude: the relative velocity is ∇φ,

    ∇²φ = 0,   φ_x = 0 at x = 0, L,   φ_z = 0 at z = −H,
    η_t = φ_z,   φ_t + g η + a(t) x = 0   at z = 0                        (linearised)

Modes: φ = Σ q_n(t) cos(k_n x) cosh(k_n (z + H))/cosh(k_n H), η = Σ η_n(t) cos(k_n x),
k_n = nπ/L, so that the kinematic condition gives η_n' = k_n tanh(k_n H) q_n and

    ω_n² = g k_n tanh(k_n H)                                              (1)

(Lamb 1932, §257; Ibrahim 2005, Liquid Sloshing Dynamics, eq. 1.40). Expanding the forcing
potential in the same cosines, x = L/2 + Σ X_n cos(k_n x) with

    X_n = (2/L) ∫_0^L x cos(k_n x) dx = 2((−1)^n − 1)/(L k_n²) = −4L/(n²π²)  (n odd), 0 (n even),

the dynamic condition projected on mode n is q_n' + g η_n + a(t) X_n = 0, hence

    η_n'' + ω_n² η_n = −(ω_n²/g) X_n a(t) = ω_n² S_n a(t),   S_n = 4L/(g n²π²)  (n odd)   (2)

Only the odd (antisymmetric) modes are excited. From rest, η_n(0) = η_n'(0) = 0, with
a = a0 sin(ωt) and an optional modal damping ratio ζ (η_n'' + 2ζω_n η_n' + ω_n²η_n = ...):

    ζ = 0:  η_n(t) = S_n a0 ω_n²/(ω_n² − ω²) [sin ωt − (ω/ω_n) sin ω_n t]           (3)
    ζ > 0:  η_n = P sin ωt + Q cos ωt + e^(−ζω_n t)(B sin ω_d t − Q cos ω_d t),
            P = F(ω_n² − ω²)/D, Q = −2Fζω_nω/D, D = (ω_n² − ω²)² + (2ζω_nω)², F = ω_n² S_n a0,
            ω_d = ω_n √(1 − ζ²), B = (ζω_n(−Q) − Pω)/ω_d

The free-surface elevation at the walls (cos(k_n·0) = 1, cos(k_n L) = −1 for odd n):

    η(0, t) = Σ_{n odd} η_n(t),   η(L, t) = −Σ_{n odd} η_n(t)                  (4)

Checks (tests/fluid/test_linear_theory.py): η and η_t vanish at t = 0; the quasi-static limit
ω, t → slow gives the tilted plane η = −(a/g)(x − L/2), since Σ_{n odd} 8/(n²π²) = 1, so that
η(L) = −a L/(2g); the resonance ω → ω_n is the secular limit (finite, linear growth in t).

A weakly compressible liquid (sound speed c) sloshes slower: with ∇²φ = φ_tt/c² the modes are
cosh(m_n(z + H)), m_n² = k_n² − ω_n²/c², and (1) becomes ω_n² = g m_n tanh(m_n H) (solved by
fixed point in `compressible_frequency`). For the paper's tank (L = 0.8 m, H = 0.3 m) and the
SPH default c0 = 10 √(gH) = 17.2 m/s this lowers ω1 by 0.25 %, i.e. the period of a converged
WCSPH run should be 0.25 % longer than (1) gives.
"""

from __future__ import annotations

import math

import numpy as np


def wavenumber(n: int, length: float) -> float:
    """k_n = nπ/L."""
    return n * math.pi / length


def frequency(n: int, length: float, depth: float, g: float = 9.81) -> float:
    """ω_n [rad/s] of eq. (1): ω_n² = g k_n tanh(k_n H)."""
    k = wavenumber(n, length)
    return math.sqrt(g * k * math.tanh(k * depth))


def sloshing_frequency(length: float, depth: float, g: float = 9.81, mode: int = 1) -> float:
    """f_n = ω_n / 2π [Hz] of eq. (1), the first sloshing frequency f1 for ``mode`` = 1 (the
    one home of f1: ``fsi check``, the studies and the tests import it)."""
    return frequency(mode, length, depth, g) / (2.0 * math.pi)


#: ξ1: the first root of J1'(ξ) = 0, the first antisymmetric sloshing mode of an upright cylinder
XI1 = 1.8411837813406593


def cylinder_sloshing_frequency(radius: float, depth: float, g: float = 9.81) -> float:
    """f1 [Hz] of an upright cylindrical tank of radius R filled to H: the first antisymmetric
    mode η ∝ J1(ξ1 r/R) cos θ, f1 = (1/2π) √(g ξ1/R · tanh(ξ1 H/R)) (Ibrahim 2005, Liquid
    Sloshing Dynamics, eq. 2.38; Eurocode 8-4 Annex A eq. A.5)."""
    return math.sqrt(g * XI1 / radius * math.tanh(XI1 * depth / radius)) / (2.0 * math.pi)


def compressible_frequency(
    n: int, length: float, depth: float, c: float, g: float = 9.81, tol: float = 1e-14
) -> float:
    """ω_n [rad/s] of a liquid with sound speed c: ω² = g m tanh(m H), m² = k_n² − ω²/c²."""
    k = wavenumber(n, length)
    w = frequency(n, length, depth, g)
    for _ in range(100):
        m2 = k * k - (w / c) ** 2
        if m2 <= 0.0:
            raise ValueError(f"c = {c} m/s is too slow for mode {n} (no gravity wave)")
        m = math.sqrt(m2)
        w_new = math.sqrt(g * m * math.tanh(m * depth))
        if abs(w_new - w) <= tol * w:
            return w_new
        w = w_new
    return w


def odd_modes(n_modes: int) -> np.ndarray:
    """The first ``n_modes`` odd mode numbers 1, 3, 5, ... (the ones a lateral base
    acceleration excites)."""
    return 2 * np.arange(n_modes) + 1


def modal_gain(n, length: float, g: float = 9.81):
    """S_n = 4L/(g n²π²) of eq. (2): the quasi-static elevation of mode n per unit a [s²]."""
    n = np.asarray(n, dtype=np.float64)
    return 4.0 * length / (g * n * n * math.pi**2)


def modal_response(t, n, a0, omega, length, depth, g=9.81, zeta=0.0) -> np.ndarray:
    """η_n(t) [m] of eq. (3) from rest for a(t) = a0 sin(ωt); array of shape (len(n), len(t)).

    At exact resonance (ω = ω_n, ζ = 0) the secular limit S_n a0 ω_n/2 (sin ω_n t/ω_n − t cos ω_n t)
    is used."""
    t = np.atleast_1d(np.asarray(t, dtype=np.float64))
    n = np.atleast_1d(np.asarray(n))
    out = np.empty((len(n), len(t)))
    for i, ni in enumerate(n):
        wn = frequency(int(ni), length, depth, g)
        f = wn * wn * float(modal_gain(ni, length, g)) * a0
        if zeta > 0.0:
            d = (wn * wn - omega * omega) ** 2 + (2.0 * zeta * wn * omega) ** 2
            p = f * (wn * wn - omega * omega) / d
            q = -2.0 * f * zeta * wn * omega / d
            wd = wn * math.sqrt(1.0 - zeta * zeta)
            b = (-zeta * wn * q - p * omega) / wd
            env = np.exp(-zeta * wn * t)
            out[i] = (p * np.sin(omega * t) + q * np.cos(omega * t)
                      + env * (b * np.sin(wd * t) - q * np.cos(wd * t)))  # fmt: skip
        elif abs(wn - omega) <= 1e-9 * wn:
            out[i] = 0.5 * f / wn * (np.sin(wn * t) / wn - t * np.cos(wn * t))
        else:
            out[i] = f / (wn * wn - omega * omega) * (np.sin(omega * t)
                                                      - omega / wn * np.sin(wn * t))  # fmt: skip
    return out


def forced_elevation(x, t, a0, omega, length, depth, g=9.81, n_modes=200, zeta=0.0) -> np.ndarray:
    """η(x, t) − H [m]: the free-surface elevation above the still level at abscissa x of the
    tank frame, eq. (4) generalised, η = Σ_{n odd} η_n(t) cos(k_n x), from rest, for the base
    acceleration a0 sin(ωt) along +x; ``n_modes`` odd modes (truncation error at the wall
    ~ S_1 a0 / n_modes)."""
    n = odd_modes(n_modes)
    eta_n = modal_response(t, n, a0, omega, length, depth, g, zeta)
    k = n * math.pi / length
    return np.cos(k * float(x)) @ eta_n


def wall_elevation(t, a0, omega, length, depth, g=9.81, n_modes=200, zeta=0.0) -> np.ndarray:
    """η(L, t) − H [m] at the right wall (x = L), eq. (4)."""
    return forced_elevation(length, t, a0, omega, length, depth, g, n_modes, zeta)


def stokes_layer_damping(n, length, depth, nu, g=9.81) -> float:
    """Damping ratio ζ_n of the free mode n of a 2D tank from viscous dissipation: the laminar
    Stokes layers on the bottom and the two end walls plus the irrotational bulk.

    Energy method (Keulegan 1959, J. Fluid Mech. 6, 33–50, for the rectangular basin; the Stokes
    layer dissipation per unit wall area ½ ρ U² √(νω/2) of Landau & Lifshitz, Fluid Mechanics,
    §24): with η = A cos(kx) cos(ωt), E = ¼ ρ g A² L per unit width, the tangential velocity
    amplitudes Aω/sinh(kH)·|sin kx| on the bottom and Aω sinh(k(z+H))/sinh(kH) on the walls,

        ζ_walls = √(ν/(2ω)) k tanh(kH) [L/2 + sinh(2kH)/(2k) − H] / (L sinh²(kH)),
        ζ_bulk = 2 ν k²/ω   (Lamb 1932, §348: amplitude decay rate 2νk²),

    from dE/dt = −2ζωE. For L = 0.8 m, H = 0.3 m, ν = 1e-6 m²/s: ζ1 = 0.043 %. A 3D tank adds
    the two side walls y = 0, W (not included). Returns ζ_walls + ζ_bulk."""
    k = wavenumber(n, length)
    w = frequency(n, length, depth, g)
    kh = k * depth
    walls = length / 2 + math.sinh(2 * kh) / (2 * k) - depth
    zeta_walls = math.sqrt(nu / (2 * w)) * k * math.tanh(kh) * walls / (length * math.sinh(kh) ** 2)
    return zeta_walls + 2.0 * nu * k * k / w
