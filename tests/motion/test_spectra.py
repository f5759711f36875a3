"""The oscillator response and the response spectrum (fsi.motion.spectra) against closed forms
and against the published spectral values of the El Centro 1940 N-S record."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fsi.motion import records
from fsi.motion.spectra import (
    nigam_jennings,
    oscillator_history,
    peak_displacements,
    response_spectrum,
)

W, ZETA = 2.0 * np.pi / 0.7, 0.05  # an oscillator of T = 0.7 s, 5 % damping


def _free(t, w, z, u0, v0):
    """Damped free vibration from u0, v0 (Chopra eq. 2.2.4)."""
    wd = w * math.sqrt(1 - z * z)
    e = np.exp(-z * w * t)
    return e * (u0 * np.cos(wd * t) + (v0 + z * w * u0) / wd * np.sin(wd * t))


def test_step_base_acceleration_is_exact():
    # a_g = a0 from t = 0: u = −a0/ω² [1 − e^{−ζωt}(cos ω_D t + ζ/√(1−ζ²) sin ω_D t)]
    # (Chopra §4.3); a constant is linear between samples, so eq. (2) is exact to round-off.
    dt, n, a0 = 0.013, 800, 2.0
    t = dt * np.arange(n)
    u = oscillator_history(np.full(n, a0), dt, W, ZETA)[:, 0]
    exact = -a0 / W**2 + _free(t, W, ZETA, a0 / W**2, 0.0)
    assert np.max(np.abs(u - exact)) < 1e-10 * np.max(np.abs(exact)), "step response"


def test_ramp_base_acceleration_is_exact():
    # a_g = r t: particular u_p = −r/ω² (t − 2ζ/ω), plus the free vibration that starts it
    # from rest; linear input, so exact to round-off.
    dt, n, r = 0.01, 600, 3.0
    t = dt * np.arange(n)
    h = oscillator_history(r * t, dt, W, ZETA)
    up0, vp = r / W**2 * 2 * ZETA / W, -r / W**2
    exact = -r / W**2 * (t - 2 * ZETA / W) + _free(t, W, ZETA, -up0, -vp)
    assert np.max(np.abs(h[:, 0] - exact)) < 1e-10 * np.max(np.abs(exact)), "ramp response"


@pytest.mark.parametrize("ratio", [0.5, 1.0, 2.0])
def test_harmonic_base_acceleration_converges_to_the_closed_form(ratio):
    # a_g = A sin Ωt from rest: u = C sin Ωt + D cos Ωt + free vibration (Chopra §3.2);
    # the record is the sine interpolated linearly between samples, so the error is that
    # of the interpolation, O(Δt²): 1e-3 of the peak at 200 samples a forcing period, and
    # the error must fall by ≈ 4 when Δt halves.
    A, Om = 1.5, ratio * W
    den = (W**2 - Om**2) ** 2 + (2 * ZETA * W * Om) ** 2
    C, D = -A * (W**2 - Om**2) / den, A * 2 * ZETA * W * Om / den
    errors = []
    for per in (200, 400):
        dt = 2 * np.pi / Om / per
        t = dt * np.arange(int(12 * per))
        u = oscillator_history(A * np.sin(Om * t), dt, W, ZETA)[:, 0]
        exact = C * np.sin(Om * t) + D * np.cos(Om * t) + _free(t, W, ZETA, -D, -C * Om)
        errors.append(np.max(np.abs(u - exact)) / np.max(np.abs(exact)))
    assert errors[0] < 1e-3, f"error {errors[0]:.2e} at 200 samples a period"
    assert 3.5 < errors[0] / errors[1] < 4.5, f"not second order: {errors}"


def test_kernels_match_their_python_versions():
    rng = np.random.default_rng(1)
    acc = rng.normal(size=300)
    omegas = np.array([3.0, 10.0, 40.0])
    np.testing.assert_allclose(nigam_jennings(10.0, 0.05, 0.01),
                               nigam_jennings.py_func(10.0, 0.05, 0.01), rtol=1e-13)  # fmt: skip
    np.testing.assert_allclose(
        peak_displacements(acc, 0.01, omegas, 0.05),
        peak_displacements.py_func(acc, 0.01, omegas, 0.05),
        rtol=1e-12,
    )


def test_zero_period_is_the_peak_ground_acceleration_and_damping_lowers_the_spectrum():
    rng = np.random.default_rng(2)
    acc = rng.normal(size=2000)
    s0 = response_spectrum(acc, 0.01, [0.0, 0.3, 1.0], 0.0)
    s5 = response_spectrum(acc, 0.01, [0.0, 0.3, 1.0], 0.05)
    assert s5.psa[0] == pytest.approx(np.abs(acc).max()), "PSA(0) = PGA"
    assert np.all(s5.psa[1:] < s0.psa[1:]), "5 % damping must lower the undamped spectrum"
    # a very stiff oscillator follows the ground: PSA(T → 0) → PGA (within 2 % at T = 4 dt
    # for this smooth input)
    smooth = np.sin(2 * np.pi * 0.5 * 0.01 * np.arange(2000))
    stiff = response_spectrum(smooth, 0.01, [0.0, 0.04], 0.05).psa
    assert stiff[1] == pytest.approx(stiff[0], rel=0.02)


def test_el_centro_spectrum_against_chopra():
    # Chopra, "Dynamics of Structures" (El Centro N-S of his Appendix 6, the file shipped),
    # Fig. 6.4.1 and §6.6: deformation D at 2 % damping: 2.67 in at T = 0.5 s, 5.97 in at
    # T = 1 s, 7.47 in at T = 2 s; pseudo-accelerations A = 1.09 g, 0.610 g, 0.191 g.
    # Three significant figures published: tolerance 0.5 %.
    rec = records.read("fsi:elcentro_1940_ns.csv", units="g")
    s = response_spectrum(rec.acc, rec.dt, [0.5, 1.0, 2.0], 0.02)
    inch = 0.0254
    np.testing.assert_allclose(s.sd / inch, [2.67, 5.97, 7.47], rtol=5e-3, err_msg="D [in]")
    np.testing.assert_allclose(s.psa / records.G0, [1.09, 0.610, 0.191], rtol=5e-3,
                               err_msg="A [g]")  # fmt: skip
