"""Tait equation of state, eq. (6) of the paper (Batchelor 1967; Monaghan 1994).

    P = B [(ρ/ρ0)^γ − 1],   γ = 7,   B = c0² ρ0 / γ

with c0 the numerical speed of sound, by default c0 = 10·√(g H) ("auto", H = fill depth), so that
the density varies by about 1 % (weakly compressible). The local sound speed is
c = c0 (ρ/ρ0)^((γ−1)/2). c0 and B are derived in `scales`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .scales import GAMMA


class Tait(NamedTuple):
    """The constants of eq. (6): reference density ρ0 [kg/m³], B [Pa], exponent γ."""

    rho0: float
    b: float
    gamma: float


@njit(cache=True, inline="always")
def power(x, e):
    """x^e, by products for the exponents of eq. (6): γ = 7, x⁷ = x·x²·(x²)², and the sound
    speed's (γ − 1)/2 = 3, x·x·x. The library's pow takes 11–18 ns and does not vectorise; the
    products vectorise (measured on 15 680 particles: one pass of `pressures` 3.6 µs against
    175 µs, and a step makes three such passes: eq. 6 twice, the sound speed of eq. 12 once).
    They round three times instead of once: x² carries one rounding unit u = 2^-53, (x²)² three,
    x·x² two, so x⁷ is within 6u = 6.7e-16 relative (x³: 2u), B·6.7e-16 in P."""
    if e == 7.0:
        x2 = x * x
        return x * x2 * (x2 * x2)
    if e == 3.0:
        return x * x * x
    return x**e


@njit(cache=True, inline="always")
def tait_pressure(rho, rho0, b, gamma):
    """P = B [(ρ/ρ0)^γ − 1] (eq. 6)."""
    return b * (power(rho / rho0, gamma) - 1.0)


@njit(cache=True, inline="always")
def tait_density(p, rho0, b, gamma):
    """Inverse of eq. (6): ρ = ρ0 (1 + P/B)^(1/γ)."""
    return rho0 * (1.0 + p / b) ** (1.0 / gamma)


@njit(cache=True, parallel=True, nogil=True)
def pressures(rho, kind, rho0, b, gamma, p):
    """p[i] = P(ρ[i]) (eq. 6) in place; boundary particles (kind != 0) get max(P, 0), so that a
    wall pushes but never sucks liquid in."""
    for i in prange(rho.shape[0]):
        pi = tait_pressure(rho[i], rho0, b, gamma)
        p[i] = pi if (kind[i] == 0 or pi > 0.0) else 0.0


@njit(cache=True, parallel=True, nogil=True)
def fluid_pressures(rho, kind, rho0, b, gamma, p):
    """p[i] = P(ρ[i]) (eq. 6) of the fluid particles (kind 0) in place, 0 at the others: all
    that a probe's sum over the fluid reads (`probes.interpolate`), without the walls' powers."""
    for i in prange(rho.shape[0]):
        p[i] = tait_pressure(rho[i], rho0, b, gamma) if kind[i] == 0 else 0.0


def hydrostatic_density(depth: np.ndarray, rho0: float, g: float, b: float, gamma: float = GAMMA):
    """Density in hydrostatic equilibrium at ``depth`` below the free surface.

    P = ρ0 g depth inverted with eq. (6): ρ = ρ0 (1 + ρ0 g depth / B)^(1/γ); depth <= 0 gives ρ0.
    """
    p = rho0 * g * np.maximum(depth, 0.0)
    return rho0 * (1.0 + p / b) ** (1.0 / gamma)
