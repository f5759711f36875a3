"""The linear forced-sloshing reference (`fsi.fluid.linear_theory`) against properties it must
have independently of its derivation, and the oscillation measurement tools.

References: eq. (1) ω1 of the paper's tank 0.8 m x 0.3 m is 0.898 Hz (paper, Sec. 4); the
quasi-static limit is the tilted plane η = −(a/g)(x − L/2) (hydrostatics in the accelerated
frame); the initial conditions η = η_t = 0 (from rest); the undamped response of a mode to
a0 sin ωt solves its ODE (2) (checked by finite differences); the Stokes-layer damping of
mode 1 scales as √ν.
"""

import math

import numpy as np
import pytest

from fsi.fluid import linear_theory as lt
from fsi.fluid.oscillation import fit_damped_oscillation
from fsi.fluid.scales import sound_speed_auto

L, H, G = 0.8, 0.3, 9.81


def test_first_mode_frequency_and_compressible_shift():
    f1 = lt.sloshing_frequency(L, H)
    assert abs(f1 - 0.898) < 1e-3, f"f1 = {f1:.4f} Hz, paper 0.898 Hz"
    c0 = sound_speed_auto(G, H)  # the scheme's c0 = 10 sqrt(g H)
    shift = lt.compressible_frequency(1, L, H, c0) / lt.frequency(1, L, H) - 1
    # a compressible liquid is slower; the shift is of order −(ω/(c k))²·(1 + …)/2 ≈ −0.25 %
    assert -0.004 < shift < -0.001, f"compressible shift {shift:+.3%}"
    assert abs(lt.compressible_frequency(1, L, H, 1e6) / lt.frequency(1, L, H) - 1) < 1e-9


def test_forced_response_starts_from_rest():
    w = 0.8 * lt.frequency(1, L, H)
    dt = 1e-6
    eta = lt.wall_elevation(np.array([0.0, dt, 2 * dt]), 0.1, w, L, H)
    assert abs(eta[0]) < 1e-15
    # η ~ t³ at the start (a ∝ t): the slope over 2 µs must vanish to round-off
    assert abs(eta[1]) < 1e-12 and abs(eta[2]) < 1e-12, f"η(dt) = {eta[1]:.3e} m"


def test_quasi_static_limit_is_the_tilted_plane():
    # ω ≪ ω1 and t at the forcing peak, long after the start: the free-mode part is
    # (ω/ω_n)·S_n a0, small, so the surface is the hydrostatic tilt −(a/g)(x − L/2)
    a0 = 0.05
    w = 1e-3 * lt.frequency(1, L, H)
    t = np.array([0.5 * math.pi / w])  # a = a0
    for x in (0.0, 0.2, 0.6, L):
        eta = lt.forced_elevation(x, t, a0, w, L, H, n_modes=2000)[0]
        exact = -(a0 / G) * (x - L / 2)
        assert abs(eta - exact) < 2e-3 * abs(a0 * L / (2 * G)), f"x = {x}: {eta} vs {exact}"


@pytest.mark.parametrize("zeta", [0.0, 0.02])
def test_modal_response_solves_its_ode(zeta):
    # η'' + 2ζω1η' + ω1²η = ω1² S1 a0 sin ωt, checked by central differences at 50 times
    a0, w1 = 0.2, lt.frequency(1, L, H)
    w = 0.9 * w1
    t = np.linspace(0.3, 9.0, 50)
    d = 1e-4
    e = [lt.modal_response(t + s * d, [1], a0, w, L, H, zeta=zeta)[0] for s in (-1, 0, 1)]
    acc = (e[0] - 2 * e[1] + e[2]) / d**2
    vel = (e[2] - e[0]) / (2 * d)
    lhs = acc + 2 * zeta * w1 * vel + w1**2 * e[1]
    rhs = w1**2 * lt.modal_gain(1, L) * a0 * np.sin(w * t)
    assert np.max(np.abs(lhs - rhs)) < 1e-5 * np.max(np.abs(rhs))


def test_resonant_limit_is_continuous():
    w1 = lt.frequency(1, L, H)
    t = np.linspace(0, 10, 7)
    at = lt.modal_response(t, [1], 0.1, w1, L, H)[0]
    near = lt.modal_response(t, [1], 0.1, w1 * (1 + 1e-7), L, H)[0]
    assert np.allclose(at, near, rtol=1e-4, atol=1e-9)


def test_viscous_damping_of_the_first_mode():
    z = lt.stokes_layer_damping(1, L, H, 1e-6)
    # order of magnitude of a laminar 2D tank: 0.01 % – 0.1 % of critical (Keulegan 1959)
    assert 1e-4 < z < 1e-3, f"ζ1 = {z:.3%}"
    # the wall layers scale as √ν, the bulk (2νk²/ω, Lamb §348) as ν
    k, w = math.pi / L, lt.frequency(1, L, H)
    bulk = 2e-6 * k * k / w
    z100 = lt.stokes_layer_damping(1, L, H, 1e-4)
    assert abs((z100 - 100 * bulk) / (z - bulk) - 10.0) < 1e-9


def test_fit_recovers_period_and_damping():
    t = np.linspace(0, 20, 4001)
    w, zeta = 5.6, 0.005
    wd = w * math.sqrt(1 - zeta**2)
    y = 0.3 + 1e-4 * t + 2e-3 * np.exp(-zeta * w * t) * np.cos(wd * t + 0.7)
    r = fit_damped_oscillation(t, y, 0.85)
    assert abs(r["period"] * wd / (2 * math.pi) - 1) < 1e-6
    assert abs(r["zeta"] / zeta - 1) < 1e-4
    assert abs(r["log_decrement"] - 2 * math.pi * zeta / math.sqrt(1 - zeta**2)) < 1e-6
