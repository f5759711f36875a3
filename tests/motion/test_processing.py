"""Integration, baseline correction and the Butterworth filter (fsi.motion.processing)."""

from __future__ import annotations

import numpy as np
import pytest

from fsi.motion.processing import band_pass, baseline_correct, integrate


def test_integration_is_exact_for_a_linear_acceleration():
    # a = a0 + b t: v = a0 t + b t²/2, d = a0 t²/2 + b t³/6 (exact for piecewise-linear a)
    dt = 0.01
    t = dt * np.arange(500)
    v, d = integrate(2.0 + 0.3 * t, dt)
    np.testing.assert_allclose(v, 2.0 * t + 0.15 * t**2, atol=1e-12)
    np.testing.assert_allclose(d, t**2 + 0.05 * t**3, atol=1e-12)


def test_baseline_removes_a_polynomial_drift_exactly():
    # a = 2c + 6e t integrates (from rest) to d = c t² + e t³, which the cubic baseline spans:
    # the corrected acceleration is zero; added to another motion, the drift is removed and
    # that motion's own correction is all that is left (the correction is linear)
    dt = 0.005
    t = dt * np.arange(2001)
    drift = 2 * 0.01 + 6 * 0.002 * t
    np.testing.assert_allclose(baseline_correct(drift, dt, 3), 0.0, atol=1e-12)
    quake = np.sin(2 * np.pi * t) * np.exp(-0.3 * t)
    np.testing.assert_allclose(baseline_correct(quake + drift, dt, 3),
                               baseline_correct(quake, dt, 3), atol=1e-12)  # fmt: skip
    _, d_raw = integrate(quake + drift, dt)
    _, d_fixed = integrate(baseline_correct(quake + drift, dt, 3), dt)
    assert abs(d_fixed[-1]) < 0.05 * abs(d_raw[-1]), "the end displacement drift is removed"
    for order in (3, 5):
        v, d = integrate(baseline_correct(quake, dt, order), dt)
        assert v[0] == 0 and d[0] == 0, "the corrected motion starts from rest"
        scale_v, scale_d = np.abs(v).max(), np.abs(d).max()
        assert abs(v[-1]) < 1e-9 * scale_v and abs(d[-1]) < 1e-9 * scale_d, "and ends at rest"


@pytest.mark.parametrize("order", [2, 4])
def test_zero_phase_butterworth_gain_is_the_square_of_its_magnitude(order):
    # forwards and backwards: gain |H|² = 1/(1 + (f_c/f)^{2N}) (high-pass), no phase shift;
    # at the corner |H|² = 1/2. Checked on sines well inside the record (edges excluded).
    dt, low = 0.01, 0.5
    t = dt * np.arange(6000)
    mid = slice(2000, 4000)
    for f in (0.5, 1.0, 5.0):
        x = np.sin(2 * np.pi * f * t)
        y = band_pass(x, dt, low, None, order)
        gain = 1 / (1 + (low / f) ** (2 * order))
        np.testing.assert_allclose(y[mid], gain * x[mid], atol=2e-3, err_msg=f"f = {f} Hz")


def test_band_pass_refuses_a_corner_above_nyquist():
    with pytest.raises(ValueError, match="Nyquist"):
        band_pass(np.zeros(100), 0.02, 0.1, 30.0)
