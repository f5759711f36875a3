"""Eurocode 8 elastic response spectra and spectrum-compatible artificial accelerograms.

**Horizontal elastic spectrum**, EN 1998-1:2004 §3.2.2.2, eqs. (3.2)–(3.5)::

    0 ≤ T ≤ T_B:    S_e = a_g S [1 + T/T_B (2.5 η − 1)]
    T_B ≤ T ≤ T_C:  S_e = a_g S η 2.5
    T_C ≤ T ≤ T_D:  S_e = a_g S η 2.5 T_C/T
    T_D ≤ T ≤ 4 s:  S_e = a_g S η 2.5 T_C T_D/T²

with the soil factor S and the corner periods of Table 3.2 (type 1, large earthquakes,
M_s > 5.5) or Table 3.3 (type 2) for ground types A–E, and the damping correction
η = sqrt(10/(5 + ξ)) ≥ 0.55 (eq. 3.6), ξ the viscous damping in percent (η = 1 at 5 %).

**Vertical elastic spectrum**, §3.2.2.3, eqs. (3.8)–(3.11): the same shape with 3.0 for 2.5,
no soil factor, a_vg = 0.90 a_g (type 1) or 0.45 a_g (type 2) and T_B, T_C, T_D = 0.05, 0.15,
1.0 s (Table 3.4).

**Artificial accelerograms**, §3.2.3.1.2: a stationary random process, a sum of sinusoids with
random phases (Gasparini & Vanmarcke 1976, SIMQKE), under an envelope I(t),

    a(t) = I(t) Σ_k A_k sin(ω_k t + φ_k),

its amplitudes A_k corrected iteratively by the ratio of the target to the computed 5 %
spectrum at ω_k until the code's condition holds: no ordinate of the spectrum below 90 % of
the target between 0.2 T1 and 2 T1 (T1 the structure's fundamental period; without one a wide
band such as 0.05–4 s), and its zero-period value (the PGA) not below a_g S (§3.2.3.1.2(4)).
The stationary part lasts at least 10 s (§3.2.3.1.2(3)). The code states the 90 % rule for the
mean spectrum of a set of at least three accelerograms; here each accelerogram meets it on its
own, which is stricter (a set of seeds then meets it too). Envelopes: trapezoidal (rise, strong
part, linear decay) or Saragoni & Hart (1974), I(t) = a (t/t_n)^b exp(−c t/t_n) with
b = −ε ln η_e / (1 + ε (ln ε − 1)), c = b/ε, a = (e/ε)^b: I = 1 at t = ε t_n and
I = η_e at t = t_n (ε = 0.2, η_e = 0.05, as Boore 2003, Pure Appl. Geophys. 160, eq. 11).
The generated motion is baseline-corrected (:func:`fsi.motion.processing.baseline_correct`,
order 3) inside the iteration, so that the spectrum checked is that of the motion that is run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .processing import baseline_correct
from .spectra import response_spectrum

#: ground type -> (S, T_B, T_C, T_D) [-, s, s, s]: EN 1998-1 Table 3.2 (type 1), 3.3 (type 2)
HORIZONTAL = {
    1: {
        "A": (1.0, 0.15, 0.4, 2.0),
        "B": (1.2, 0.15, 0.5, 2.0),
        "C": (1.15, 0.20, 0.6, 2.0),
        "D": (1.35, 0.20, 0.8, 2.0),
        "E": (1.4, 0.15, 0.5, 2.0),
    },
    2: {
        "A": (1.0, 0.05, 0.25, 1.2),
        "B": (1.35, 0.05, 0.25, 1.2),
        "C": (1.5, 0.10, 0.25, 1.2),
        "D": (1.8, 0.10, 0.30, 1.2),
        "E": (1.6, 0.05, 0.25, 1.2),
    },
}
#: spectrum type -> (a_vg/a_g, T_B, T_C, T_D): EN 1998-1 Table 3.4
VERTICAL = {1: (0.90, 0.05, 0.15, 1.0), 2: (0.45, 0.05, 0.15, 1.0)}
TOLERANCE = 0.90  # §3.2.3.1.2(4)(c): no ordinate below 90 % of the target in the band


def damping_correction(xi_percent: float) -> float:
    """η = sqrt(10/(5 + ξ)) ≥ 0.55, eq. (3.6); ξ in percent of critical."""
    return max(math.sqrt(10.0 / (5.0 + xi_percent)), 0.55)


def _shape(T, a, tb, tc, td, eta, plateau):
    T = np.asarray(T, float)
    return np.select(
        [T <= tb, T <= tc, T <= td],
        [a * (1.0 + T / tb * (plateau * eta - 1.0)), a * eta * plateau * np.ones_like(T),
         a * eta * plateau * tc / np.maximum(T, 1e-12)],
        a * eta * plateau * tc * td / np.maximum(T, 1e-12) ** 2,
    )  # fmt: skip


def elastic_spectrum(
    T, ag: float, ground_type: str = "A", spectrum_type: int = 1, damping: float = 5.0
) -> np.ndarray:
    """Horizontal S_e(T) [units of ``ag``], eqs. (3.2)–(3.5); ``damping`` ξ in percent."""
    S, tb, tc, td = HORIZONTAL[spectrum_type][ground_type]
    return _shape(T, ag * S, tb, tc, td, damping_correction(damping), 2.5)


def vertical_spectrum(T, ag: float, spectrum_type: int = 1, damping: float = 5.0) -> np.ndarray:
    """Vertical S_ve(T), eqs. (3.8)–(3.11), a_vg from Table 3.4."""
    ratio, tb, tc, td = VERTICAL[spectrum_type]
    return _shape(T, ag * ratio, tb, tc, td, damping_correction(damping), 3.0)


def envelope(t: np.ndarray, kind: str, rise: float, strong: float, decay: float) -> np.ndarray:
    """I(t) in [0, 1]: "trapezoidal" (0 → 1 over ``rise``, 1 for ``strong``, 1 → 0 over
    ``decay``) or "saragoni_hart" over the same total length (module docstring)."""
    total = rise + strong + decay
    if kind == "trapezoidal":
        return np.clip(np.minimum(t / rise, (total - t) / decay), 0.0, 1.0)
    eps, eta = 0.2, 0.05
    b = -eps * math.log(eta) / (1.0 + eps * (math.log(eps) - 1.0))
    c = b / eps
    a = (math.e / eps) ** b
    x = np.clip(t / total, 0.0, None)
    return a * x**b * np.exp(-c * x)


@dataclass(frozen=True, eq=False)
class Generated:
    """An artificial accelerogram with its check against the target."""

    dt: float
    acc: np.ndarray  # m/s²
    periods: np.ndarray  # the band's check periods [s]
    target: np.ndarray  # S_e at those periods [m/s²]
    psa: np.ndarray  # the accelerogram's 5 % (or ξ) spectrum there [m/s²]
    iterations: int

    @property
    def min_ratio(self) -> float:
        return float(np.min(self.psa / self.target))


def compatible_accelerogram(
    target,
    band: tuple[float, float],
    *,
    pga: float,
    dt: float = 0.01,
    rise: float = 2.0,
    strong: float = 10.0,
    decay: float = 5.0,
    envelope_kind: str = "trapezoidal",
    damping: float = 5.0,
    seed: int = 0,
    iterations: int = 60,
) -> Generated:
    """A spectrum-compatible accelerogram (module docstring).

    ``target``: T [s] → S_e(T) [m/s²]; ``band`` (T_lo, T_hi) [s] the periods where every
    ordinate must be ≥ 90 % of the target; ``pga`` the zero-period value the PGA must reach
    (a_g S). Raises ValueError when the iteration does not meet the condition.
    """
    rng = np.random.default_rng(seed)
    n = int(round((rise + strong + decay) / dt)) + 1
    t = dt * np.arange(n)
    env = envelope(t, envelope_kind, rise, strong, decay)
    # frequencies: log-spaced from below the band to the Nyquist frequency's half
    f_lo = 0.5 / max(band[1], 1.0)
    f_hi = min(0.25 / dt, 50.0)
    freqs = np.geomspace(f_lo, f_hi, 240)
    omega = 2.0 * np.pi * freqs
    periods = 1.0 / freqs
    phases = rng.uniform(0.0, 2.0 * np.pi, freqs.size)
    # first amplitudes from the stationary estimate of a lightly damped oscillator's response,
    # σ_u² ≈ π G(ω)/(4ζω³) (Vanmarcke 1976), PSA ≈ r ω² σ_u: with A_k² = 2 G(ω_k) Δω_k this is
    # A_k ∝ S_e(T_k) sqrt(ζ Δω_k/ω_k) = S_e sqrt(ζ Δln ω); the peak factor r is left to the
    # iteration
    zeta = damping / 100.0
    dlog = np.log(freqs[1] / freqs[0])
    amp = np.asarray(target(periods), float) * np.sqrt(zeta * dlog)
    check_T = np.geomspace(band[0], band[1], 60)
    check_S = np.asarray(target(check_T), float)
    basis = np.sin(omega[None, :] * t[:, None] + phases[None, :])

    def synth(a):
        return baseline_correct(env * (basis @ a), dt, 3)

    aim = np.asarray(target(periods), float) * 1.05  # a margin above the 90 % floor
    best, best_min, best_it = None, -1.0, 0
    for it in range(1, iterations + 1):
        acc = synth(amp)
        chk = response_spectrum(acc, dt, check_T, zeta).psa / check_S
        if chk.min() > best_min:
            best, best_min, best_it = acc, chk.min(), it
        if chk.min() >= 0.95 and chk.max() <= 1.3:
            break
        sp = response_spectrum(acc, dt, periods, zeta).psa
        amp = amp * aim / np.maximum(sp, 1e-12)
    acc, it = best, best_it
    # the PGA condition: scale up (only up, which keeps the band condition)
    peak = np.abs(acc).max()
    if peak < pga:
        acc = acc * (pga / peak)
    chk = response_spectrum(acc, dt, check_T, zeta).psa
    gen = Generated(dt=dt, acc=acc, periods=check_T, target=check_S, psa=chk, iterations=it)
    if gen.min_ratio < TOLERANCE:
        raise ValueError(
            f"the generated accelerogram's spectrum is {100 * gen.min_ratio:.1f} % of the target "
            f"at its lowest in {band[0]:g}–{band[1]:g} s after {it} iterations (EN 1998-1 "
            f"§3.2.3.1.2 asks >= {100 * TOLERANCE:.0f} %): try another seed or a longer strong "
            "part"
        )
    return gen
