"""Closed-form plate references, the one home of each (tests, studies, demos import them; the
tests check each series against the tables of its source first).

- :func:`navier_ss`: simply supported rectangular plate a x b under uniform or triangular
  (hydrostatic) pressure, double sine series (Timoshenko & Woinowsky-Krieger, *Theory of Plates
  and Shells*, §28-30); ``mindlin=True`` multiplies each term by 1 + D k²/(k_s G t), the exact
  Reissner–Mindlin solution for hard simple supports.
- :func:`levy_ss_clamped`: the rectangular plate a x b under uniform pressure, simply supported
  at x = 0, y = 0, y = b and clamped at x = a, by Lévy's single series (Kirchhoff; T&WK ch. 6,
  tabulated for b/a = 1 as w_max = 0.00279 q a⁴/D and clamped-edge moment -0.084 q a²);
- :func:`f_mn`: natural frequencies of the simply supported plate,
  f_mn = (π/2)(m²/a² + n²/b²) √(D/(ρ t)) (Leissa, NASA SP-160, eq. 4.26);
- :func:`circular_ss_linear_load`: the simply supported circular plate of radius a under
  q = q₁ (r/a) cos φ (T&WK §20), w = q₁ r (a² − r²) ((7 + ν) a² − (3 + ν) r²) cos φ /
  (192 a D (3 + ν)) (∇⁴w = q/D, w = M_r = 0 at r = a: checked with sympy in
  tests/structure/test_curved_hard_support.py), plus the shear term ψ/(k_s G t) with
  ∇²ψ = −q, ψ(a) = 0, ψ = q₁ r (a² − r²) cos φ / (8 a) (built as the uniform case's
  Mindlin part, q (a² − r²)/(4 k_s G t) there; 1.3e-3 … 1.7e-3 of w at a/t = 50, and the
  hard-supported disc converges to it within 3e-5: benchmarks/hard_rim.py);
- :func:`circular_ss_uniform`: the same plate under uniform q, Reissner–Mindlin (T&WK §15),
  w = q (a² − r²) ((5 + ν)/(1 + ν) a² − r²)/(64 D) + q (a² − r²)/(4 k_s G t).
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


def levy_ss_clamped(E, nu, t, a, b, q0, x, y, terms=201) -> tuple[float, float]:
    """Kirchhoff (w, M_x = -D(w_xx + ν w_yy)) at (x, y) of the plate a x b under q0, simply
    supported at x = 0, y = 0 and y = b and clamped at x = a (w > 0 along the load).

    w = Σ_n W_n(x) sin(αy), n odd, α = nπ/b, each W_n solving D(W'''' − 2α²W'' + α⁴W) =
    4 q0/(nπ) with W = W'' = 0 at x = 0 and W = W' = 0 at x = a; the homogeneous part in the
    bounded basis e^{-αx}, αx e^{-αx}, e^{-αs}, αs e^{-αs} (s = a − x)."""
    D = rigidity(E, nu, t)
    w = mx = 0.0
    for n in range(1, terms + 1, 2):
        al = n * np.pi / b
        wp = 4 * q0 / (n * np.pi) / (D * al**4)  # particular solution
        e, aa = np.exp(-al * a), al * a
        rows = [
            [1, 0, e, aa * e],  # W(0) = 0
            [1, -2, e, e * (aa - 2)],  # W''(0)/α² = 0
            [e, aa * e, 1, 0],  # W(a) = 0
            [-e, e * (1 - aa), 1, -1],  # W'(a)/α = 0
        ]
        c = np.linalg.solve(np.array(rows), [-wp, 0.0, -wp, 0.0])
        f0, f1 = np.exp(-al * x), np.exp(-al * (a - x))
        sx, ss = al * x, al * (a - x)
        W = wp + c[0] * f0 + c[1] * sx * f0 + c[2] * f1 + c[3] * ss * f1
        W2 = al**2 * (c[0] * f0 + c[1] * f0 * (sx - 2) + c[2] * f1 + c[3] * f1 * (ss - 2))
        w += W * np.sin(al * y)
        mx += -D * (W2 - nu * al**2 * W) * np.sin(al * y)
    return float(w), float(mx)


def f_mn(E, nu, rho, t, a, b, m, n) -> float:
    """Natural frequency [Hz] of mode (m, n) of the simply supported Kirchhoff plate."""
    return np.pi / 2 * (m**2 / a**2 + n**2 / b**2) * np.sqrt(rigidity(E, nu, t) / (rho * t))


def circular_ss_linear_load(E, nu, t, a, q1, r, phi=0.0, k_s=5.0 / 6.0, mindlin=True):
    """w(r, φ) of the simply supported circular plate under q₁ (r/a) cos φ (module docstring)."""
    D, G = rigidity(E, nu, t), E / 2 / (1 + nu)
    r = np.asarray(r, float)
    w = q1 * r * (a**2 - r**2) * ((7 + nu) * a**2 - (3 + nu) * r**2) / (192 * a * D * (3 + nu))
    if mindlin:
        w = w + q1 * r * (a**2 - r**2) / (8 * a) / (k_s * G * t)
    return w * np.cos(phi)


def circular_ss_uniform(E, nu, t, a, q, r, k_s=5.0 / 6.0):
    """w(r) of the simply supported Reissner–Mindlin circular plate under uniform q."""
    D, G = rigidity(E, nu, t), E / 2 / (1 + nu)
    r = np.asarray(r, float)
    bend = q * (a**2 - r**2) * ((5 + nu) / (1 + nu) * a**2 - r**2) / (64 * D)
    return bend + q * (a**2 - r**2) / (4 * k_s * G * t)
