"""Response of a damped oscillator to a ground acceleration, and the response spectrum.

A single-degree-of-freedom oscillator of natural circular frequency ω = 2π/T and damping ratio ζ
on a base that accelerates with a_g(t) moves relative to the base as

    ü + 2ζω u̇ + ω² u = −a_g(t).                                                       (1)

With a_g linear between samples (the record as a piecewise-linear function), eq. (1) has an
exact solution over each step Δt, and the state (u, u̇) advances as

    [u, u̇]_{i+1} = A [u, u̇]_i + B [a_g,i, a_g,i+1]                                     (2)

with the 2×2 matrices A and B of Nigam & Jennings (1969), "Calculation of response spectra from
strong-motion earthquake records", Bull. Seismol. Soc. Am. 59(2), 909–922, eqs. (9)–(10); they
depend on ω, ζ and Δt only, so a period costs four multiplications a sample. No time-step
restriction applies: the method is exact for the interpolated record at every period.

The spectral displacement is S_d(T, ζ) = max_t |u(t)|, the pseudo-acceleration
PSA = ω² S_d and the pseudo-velocity PSV = ω S_d (Chopra, "Dynamics of Structures", §6.6). At
T = 0 the oscillator is rigid and PSA is the peak ground acceleration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np


@numba.njit(cache=True)
def nigam_jennings(omega: float, zeta: float, dt: float) -> np.ndarray:
    """The matrices A (rows 0–1) and B (rows 2–3) of eq. (2) as one 4×2 array, 0 ≤ ζ < 1."""
    out = np.empty((4, 2))
    root = math.sqrt(1.0 - zeta * zeta)
    wd = omega * root  # damped circular frequency ω_D = ω sqrt(1 − ζ²)
    e = math.exp(-zeta * omega * dt)
    s = math.sin(wd * dt)
    c = math.cos(wd * dt)
    r = zeta / root
    out[0, 0] = e * (r * s + c)
    out[0, 1] = e * s / wd
    out[1, 0] = -omega / root * e * s
    out[1, 1] = e * (c - r * s)
    w2, w3 = omega * omega, omega * omega * omega
    k1 = (2.0 * zeta * zeta - 1.0) / (w2 * dt)
    k2 = 2.0 * zeta / (w3 * dt)
    out[2, 0] = e * ((k1 + zeta / omega) * s / wd + (k2 + 1.0 / w2) * c) - k2
    out[2, 1] = -e * (k1 * s / wd + k2 * c) - 1.0 / w2 + k2
    ds = wd * s + zeta * omega * c  # derivative of e·c with the sign that appears below
    out[3, 0] = e * ((k1 + zeta / omega) * (c - r * s) - (k2 + 1.0 / w2) * ds) + 1.0 / (w2 * dt)
    out[3, 1] = -e * (k1 * (c - r * s) - k2 * ds) - 1.0 / (w2 * dt)
    return out


@numba.njit(cache=True)
def oscillator_history(acc: np.ndarray, dt: float, omega: float, zeta: float) -> np.ndarray:
    """u(t_i) and u̇(t_i) (shape (n, 2)) of eq. (1) from rest, by eq. (2)."""
    m = nigam_jennings(omega, zeta, dt)
    n = acc.size
    out = np.zeros((n, 2))
    u = 0.0
    v = 0.0
    for i in range(n - 1):
        u1 = m[0, 0] * u + m[0, 1] * v + m[2, 0] * acc[i] + m[2, 1] * acc[i + 1]
        v1 = m[1, 0] * u + m[1, 1] * v + m[3, 0] * acc[i] + m[3, 1] * acc[i + 1]
        u, v = u1, v1
        out[i + 1, 0] = u
        out[i + 1, 1] = v
    return out


@numba.njit(cache=True)
def peak_displacements(acc: np.ndarray, dt: float, omegas: np.ndarray, zeta: float) -> np.ndarray:
    """S_d = max |u| of eq. (1) from rest at each ω (the record followed by no free vibration)."""
    sd = np.zeros(omegas.size)
    n = acc.size
    for k in range(omegas.size):
        m = nigam_jennings(omegas[k], zeta, dt)
        u = 0.0
        v = 0.0
        peak = 0.0
        for i in range(n - 1):
            u1 = m[0, 0] * u + m[0, 1] * v + m[2, 0] * acc[i] + m[2, 1] * acc[i + 1]
            v = m[1, 0] * u + m[1, 1] * v + m[3, 0] * acc[i] + m[3, 1] * acc[i + 1]
            u = u1
            if abs(u) > peak:
                peak = abs(u)
        sd[k] = peak
    return sd


@dataclass(frozen=True)
class Spectrum:
    """A response spectrum: periods T [s], S_d [m] and PSA = ω² S_d [m/s²] at damping ζ."""

    periods: np.ndarray
    sd: np.ndarray
    psa: np.ndarray
    damping: float

    @property
    def psv(self) -> np.ndarray:
        """Pseudo-velocity ω S_d [m/s]."""
        w = np.divide(2.0 * np.pi, self.periods, out=np.zeros_like(self.periods),
                      where=self.periods > 0)  # fmt: skip
        return w * self.sd


def response_spectrum(acc, dt: float, periods, damping: float = 0.05) -> Spectrum:
    """The spectrum of the record ``acc`` [m/s²] sampled at ``dt`` [s] at ``periods`` [s].

    ``damping`` is the ratio ζ to critical (0.05 for the engineer's 5 %). A period of 0 gives
    the peak ground acceleration. The record is followed by a tail of zeros as long as the
    longest period, so that a peak reached in the free vibration after the record is counted.
    """
    acc = np.ascontiguousarray(acc, dtype=float)
    periods = np.asarray(periods, dtype=float)
    if not 0.0 <= damping < 1.0:
        raise ValueError(f"damping ratio {damping} must be in [0, 1)")
    if np.any(periods < 0):
        raise ValueError("periods must be >= 0 s")
    tail = int(math.ceil(periods.max(initial=0.0) / dt)) + 1
    padded = np.concatenate([acc, np.zeros(tail)])
    rigid = periods == 0.0
    omegas = 2.0 * np.pi / np.where(rigid, 1.0, periods)
    sd = peak_displacements(padded, float(dt), omegas, float(damping))
    sd[rigid] = 0.0
    psa = omegas**2 * sd
    psa[rigid] = np.abs(acc).max(initial=0.0)
    return Spectrum(periods=periods, sd=sd, psa=psa, damping=damping)


def spectral_acceleration(acc, dt: float, period: float, damping: float = 0.05) -> float:
    """PSA(T) [m/s²] of one period."""
    return float(response_spectrum(acc, dt, [period], damping).psa[0])
