"""Measuring a sloshing oscillation: the modal amplitude of the particle tank, and the period
and damping of a record.

Modal amplitude (a measure of mode n that no gauge bias and no other mode enters). For a liquid
of uniform density in the domain Ω(t) below the surface η(x, t) of a 2D tank 0 <= x <= L,

    ∫_Ω cos(k_n x) dA = ∫_0^L η(x) cos(k_n x) dx = (L/2) η_n,      k_n = nπ/L,

because the integrand does not depend on z: the integral sees only where the liquid is, not how
it moved inside. The SPH estimate is η_n ≈ (2/L) Σ_b V_b cos(k_n x_b) over the fluid particles,
V_b = m_b/ρ̄ (ρ̄: the mean particle density, so that the hydrostatic stratification, which
depends on z only, drops out); it is orthogonal to every other mode of the linear solution
(`linear_theory`), so the free first mode is read without the third mode that the wall gauge
also sees. In 3D the same sum is divided by the tank width.

Period and damping: a least-squares fit of y(t) ≈ c0 + c1 t + A e^(−ζω t) cos(ω_d t + φ),
ω_d = ω √(1 − ζ²), started from several phases; the logarithmic decrement over the record is
δ = 2πζ/√(1 − ζ²) per period (the decay of successive maxima, ln(y_k / y_{k+1}), read from the
fitted envelope rather than from noisy discrete maxima).
"""

from __future__ import annotations

import math

import numpy as np


def modal_amplitude(pos, mass, rho, fluid_mask, length: float, n: int = 1, width: float = 0.0):
    """η_n [m] of the particle tank: (2/L) Σ_b V_b cos(nπ x_b/L), V_b = m_b / mean(ρ)."""
    m = mass[fluid_mask]
    x = pos[fluid_mask, 0]
    vol = m / rho[fluid_mask].mean()
    s = (vol * np.cos(n * math.pi * x / length)).sum()
    return 2.0 * s / length / (width if width > 0.0 else 1.0)


def fit_damped_oscillation(t, y, f_guess: float) -> dict:
    """Fit y ≈ c0 + c1 t + A e^(−ζωt) cos(ω_d t + φ); returns period (2π/ω_d) [s], frequency
    [Hz], zeta, log_decrement (per period), amplitude A and the RMS residual (fraction of A)."""
    from scipy.optimize import least_squares

    t, y = np.asarray(t, float), np.asarray(y, float)
    scale = max(float(np.ptp(y)), 1e-15)
    yn = (y - y.mean()) / scale
    tt = t - t[0]

    def model(p):
        c0, c1, a, lam, w, phi = p
        return c0 + c1 * tt + a * np.exp(-lam * tt) * np.cos(w * tt + phi)

    best = None
    for phi in np.linspace(0.0, 2.0 * math.pi, 8, endpoint=False):
        p0 = [0.0, 0.0, 0.5, 0.0, 2.0 * math.pi * f_guess, phi]
        r = least_squares(lambda p: model(p) - yn, p0)
        if best is None or r.cost < best.cost:
            best = r
    _, _, a, lam, w, _ = best.x
    w = abs(w)
    wn = math.hypot(w, lam)  # ω from ω_d and ζω
    zeta = lam / wn
    return {
        "period": 2.0 * math.pi / w,
        "frequency": w / (2.0 * math.pi),
        "zeta": zeta,
        "log_decrement": 2.0 * math.pi * lam / w,
        "amplitude": abs(a) * scale,
        "residual": float(np.sqrt(np.mean(best.fun**2)) / max(abs(a), 1e-15)),
    }
