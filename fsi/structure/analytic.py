"""Closed-form plate references used by the studies and demos (the tests recompute their own).

- :func:`navier_ss`: simply supported rectangular plate a x b under uniform or triangular
  (hydrostatic) pressure, double sine series (Timoshenko & Woinowsky-Krieger, *Theory of Plates
  and Shells*, §28-30); ``mindlin=True`` multiplies each term by 1 + D k²/(k_s G t), the exact
  Reissner–Mindlin solution for hard simple supports.
- :func:`f_mn`: natural frequencies of the simply supported plate,
  f_mn = (π/2)(m²/a² + n²/b²) √(D/(ρ t)) (Leissa, NASA SP-160, eq. 4.26).
"""

from __future__ import annotations

import numpy as np


def rigidity(E: float, nu: float, t: float) -> float:
    """D = E t³ / (12 (1 - ν²))."""
    return E * t**3 / (12 * (1 - nu**2))


def navier_ss(
    E, nu, t, a, b, q0, x, y, load="uniform", mindlin=True, terms=401, k_s=5.0 / 6.0
) -> tuple[float, float, float]:
    """(w, M_x, M_y) at (x, y); load "uniform" q0 or "triangular" q0 (1 - x/a)."""
    D, G = rigidity(E, nu, t), E / 2 / (1 + nu)
    m = np.arange(1, terms + 1)[:, None]
    n = np.arange(1, terms + 1)[None, :]
    if load == "uniform":
        qmn = np.where((m % 2 == 1) & (n % 2 == 1), 16 * q0 / (np.pi**2 * m * n), 0.0)
    elif load == "triangular":
        qmn = np.where(n % 2 == 1, 8 * q0 / (np.pi**2 * m * n), 0.0)
    else:
        raise ValueError(f"load must be 'uniform' or 'triangular', got {load!r}")
    am, bn = m * np.pi / a, n * np.pi / b
    k2 = am**2 + bn**2
    s = np.sin(am * x) * np.sin(bn * y)
    w = qmn / (D * k2**2) * (1 + (D * k2 / (k_s * G * t) if mindlin else 0.0)) * s
    Mx = qmn / k2**2 * (am**2 + nu * bn**2) * s
    My = qmn / k2**2 * (bn**2 + nu * am**2) * s
    return float(w.sum()), float(Mx.sum()), float(My.sum())


def f_mn(E, nu, rho, t, a, b, m, n) -> float:
    """Natural frequency [Hz] of mode (m, n) of the simply supported Kirchhoff plate."""
    return np.pi / 2 * (m**2 / a**2 + n**2 / b**2) * np.sqrt(rigidity(E, nu, t) / (rho * t))
