"""Numerics and observables of the fluid validation cases (tests, studies, demos); the cases'
scenes are built by `fsi.scene.cases` (the fluid package does not import the scene).

- `LINEAR_SLOSHING`: the numerics for small-amplitude sloshing;
- `zero_crossing_period`, `fit_period`: the period of a gauge signal;
- `front_position`: the surge front of a dam break.
"""

from __future__ import annotations

import numpy as np

# Numerics for small-amplitude (linear) sloshing, chosen from measurements
# (`fsi study sloshing_refinement`, `fsi study wall_lattice`, 2D 0.8 m x 0.3 m tank):
# - h = 3 dx: the wall particles' lattice sum Σ_b V_b ∇W_ab ripples as the liquid slides along
#   the walls and the bottom, and times the hydrostatic pressure it acts as a spring (h = 2 dx,
#   the tank sloshes 1.5-1.7 % fast at dx = 0.01-0.005) or an anti-spring (h = 1.5 dx, noise
#   grows) on the first fluid columns; at h = 3 dx it is ten times weaker;
# - the liquid's laminar viscosity instead of Monaghan's α: α = 0.01 acts as ν ≈ α h c0 / 8,
#   640 times water's at dx = 0.01, h = 3 dx, and damps the first mode by ζ = 0.67 %;
# - δ-SPH (δ = 0.1) instead of the MLS re-initialisation keeps the pressure noise down.
# Costs: (3/1.5)^d = 4 (2D) and 8 (3D) times the neighbours of the default h = 1.5 dx.
LINEAR_SLOSHING = {
    "kernel": "wendland",
    "h_ratio": 3.0,
    "viscosity": "laminar",
    "alpha": 0.0,
    "density_diffusion": 0.1,
    "reinit": "none",
    "boundary_layers": 5,  # a full support at h = 3 dx with DBC; mDBC takes 6 (`layers_needed`)
}


# --------------------------------------------------------------------------------------------
# Observables of the cases


def zero_crossing_period(t, y) -> tuple[float, int]:
    """Mean period of a signal from its mean-level crossings, linearly interpolated.

    Successive crossings (both directions) are half a period apart; returns (period, number of
    half periods used). The mean is taken over whole half-periods between the first and last
    crossing of the raw mean, so a slow drift does not bias it."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    y = y - y.mean()
    s = np.signbit(y)
    idx = np.flatnonzero(s[1:] != s[:-1])
    if len(idx) < 3:
        return float("nan"), 0
    tc = t[idx] - y[idx] * (t[idx + 1] - t[idx]) / (y[idx + 1] - y[idx])
    halves = len(tc) - 1
    return 2.0 * (tc[-1] - tc[0]) / halves, halves


def front_position(solver) -> float:
    """Surge-front position z of a dam break: largest x of the fluid particles that are still
    part of the flow (an x gap wider than 2h from the rest of the fluid marks spray)."""
    fl = solver.kind == 0
    x = np.sort(solver.pos[fl, 0])
    gaps = np.flatnonzero(np.diff(x) > 2.0 * solver.h)
    return float(x[gaps[0]] if len(gaps) else x[-1]) + 0.5 * solver.lattice.dx  # particle extent


def fit_period(t, y, f_guess: float) -> tuple[float, float]:
    """Period [s] of a decaying oscillation on a drifting mean, by least squares:
    y ≈ c0 + c1 t + c2 t² + A e^(−λ t) cos(ω t + φ), started from ω = 2π f_guess; returns
    (period, amplitude A). Robust where zero crossings are not (the mean level of a coarse
    SPH run drifts while the particles settle)."""
    from scipy.optimize import least_squares

    t, y = np.asarray(t, float), np.asarray(y, float)
    scale = max(np.ptp(y), 1e-12)
    yn = (y - y.mean()) / scale

    def model(p):
        c0, c1, c2, a, lam, w, phi = p
        return c0 + c1 * t + c2 * t * t + a * np.exp(-lam * t) * np.cos(w * t + phi)

    best = None
    for phi in np.linspace(0, 2 * np.pi, 8, endpoint=False):
        p0 = [0.0, 0.0, 0.0, 0.5, 0.0, 2 * np.pi * f_guess, phi]
        r = least_squares(lambda p: model(p) - yn, p0)
        if best is None or r.cost < best.cost:
            best = r
    w = abs(best.x[5])
    return 2 * np.pi / w, abs(best.x[3]) * scale
