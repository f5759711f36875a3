"""Closed-form and ODE references of large-displacement beams (for tests and studies).

- Cantilever under an end moment M (inextensible, Euler–Bernoulli): constant curvature
  κ = M/(EI), the axis rolls into a circular arc; with θ = κ L the tip rotation,
  −u = L − sin θ/κ,  w = (1 − cos θ)/κ  (a full circle at M_max = 2π EI/L).
- Cantilever under a dead end load P normal to the undeformed axis (the elastica): with s the
  arc length and θ(s) the rotation, EI θ'' = −P cos θ, θ(0) = 0, θ'(L) = 0 (no end moment);
  x(L) = ∫ cos θ ds, w = ∫ sin θ ds. Solved here by shooting on θ'(0) with an adaptive
  Runge–Kutta (rtol 1e-12) and Brent's method (Bisshopp & Drucker 1945 give the same curve by
  elliptic integrals; at P L²/EI = 4: −u/L = 0.32894, w/L = 0.66996, the values of the
  Mattiasson 1981 table).
"""

from __future__ import annotations

import numpy as np


def end_moment_tip(L: float, EI: float, M: float) -> tuple[float, float]:
    """(−u, w) of the tip of a cantilever of length L rolled up by an end moment M."""
    kappa = M / EI
    if abs(kappa) < 1e-14:
        return 0.0, 0.0
    th = kappa * L
    return L - np.sin(th) / kappa, (1 - np.cos(th)) / kappa


def elastica_tip(L: float, EI: float, P: float) -> tuple[float, float]:
    """(−u, w) of the tip of an inextensible cantilever under a dead end load P (see above)."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    k2 = P * L**2 / EI  # in s/L ∈ [0, 1]: θ'' = −k2 cos θ

    def shoot(m0):
        sol = solve_ivp(
            lambda s, y: [y[1], -k2 * np.cos(y[0]), np.cos(y[0]), np.sin(y[0])],
            (0.0, 1.0),
            [0.0, m0, 0.0, 0.0],
            rtol=1e-12,
            atol=1e-12,
        )
        return sol.y[:, -1]

    if k2 == 0:
        return 0.0, 0.0
    m0 = brentq(lambda m: shoot(m)[1], 0.0, k2 + 1e-12, xtol=1e-14)
    y = shoot(m0)
    return L * (1 - y[2]), L * y[3]
