"""Processing of an accelerogram: integration, baseline correction, band-pass filter, scaling.

Following Boore & Bommer (2005), "Processing of strong-motion accelerograms: needs, options and
consequences", Soil Dyn. Earthq. Eng. 25, 93–115:

- **integration**: v and d by the trapezoidal rule from rest (§2), exact for the piecewise-linear
  record that the response spectrum and the solvers also use;
- **baseline correction** (§4.1): a polynomial d_b(t) = Σ_{k=2}^{n} c_k t^k is fitted by least
  squares to the displacement and its second derivative subtracted from the acceleration,
  a ← a − d_b''(t); with no constant and linear terms the corrected motion still starts from
  rest (d(0) = v(0) = 0); from the third order on, the fit is constrained to the end
  displacement and velocity, so that the motion also ends at rest. This removes the drift
  that a small offset of the acceleration makes grow as t² in the displacement;
- **band-pass filter** (§4.2): a Butterworth filter of order N between the corners f_low and
  f_high [Hz], run forwards and backwards (scipy.signal.sosfiltfilt: zero phase, the gain
  squared, effective order 2N), on the record padded with zeros of length
  T_pad = 1.5·N/f_low at each end (Converse & Brady 1992, as quoted by Boore & Bommer eq. 4),
  so that the filter's transients do not wrap into the record; the pads are cut off again
  (the run starts with the record), and the baseline correction, when stated, comes after
  the filter, so that the motion that drives the run has no displacement drift;
- **scaling**: one factor on every component, to a target peak ground acceleration or to a
  target pseudo-acceleration PSA(T) at a period (5 % damping unless stated) of the geometric
  mean of the horizontal components (the convention of the NGA ground-motion models).
"""

from __future__ import annotations

import math

import numpy as np


def integrate(acc: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Velocity and displacement from rest by the trapezoidal rule (exact for linear a)."""
    acc = np.asarray(acc, float)
    vel = np.concatenate([[0.0], np.cumsum(0.5 * dt * (acc[1:] + acc[:-1]))])
    # d for v piecewise quadratic (a linear): d_{i+1} = d_i + dt v_i + dt²(2a_i + a_{i+1})/6
    inc = dt * vel[:-1] + dt * dt * (2.0 * acc[:-1] + acc[1:]) / 6.0
    disp = np.concatenate([[0.0], np.cumsum(inc)])
    return vel, disp


def baseline_correct(acc: np.ndarray, dt: float, order: int) -> np.ndarray:
    """a − d_b'' with d_b = Σ_{k=2}^{order} c_k t^k fitted to the displacement (module
    docstring); for ``order`` ≥ 3 the fit also matches the end displacement and velocity
    (a least-squares fit under two constraints), so the corrected motion ends at rest.

    The fit is made on the discrete displacement of each term's sampled curvature
    (:func:`integrate`), so the corrected record integrates to exactly what was fitted."""
    if order < 2:
        raise ValueError(f"baseline order {order} must be >= 2")
    acc = np.asarray(acc, float)
    t_end = dt * (acc.size - 1)
    tn = np.arange(acc.size) / (acc.size - 1)  # t/t_end keeps the equations well conditioned
    vel, disp = integrate(acc, dt)
    k = np.arange(2, order + 1)
    # d_b''(t) of each term t^k (in tn): k (k−1) tn^{k−2} / t_end², and what it integrates to
    curv = (k * (k - 1))[None, :] * tn[:, None] ** (k - 2)[None, :] / t_end**2
    terms = [integrate(curv[:, j], dt) for j in range(k.size)]
    D = np.stack([d for _, d in terms], axis=1)
    if order == 2:
        coef, *_ = np.linalg.lstsq(D, disp, rcond=None)
    else:
        # minimise |D c − d|² subject to the end displacement and velocity: the KKT system
        # [[2DᵀD, Cᵀ], [C, 0]] [c, λ] = [2Dᵀd, e]
        C = np.stack([D[-1], [v[-1] for v, _ in terms]])
        e = np.array([disp[-1], vel[-1]])
        n = k.size
        kkt = np.zeros((n + 2, n + 2))
        kkt[:n, :n] = 2.0 * D.T @ D
        kkt[:n, n:] = C.T
        kkt[n:, :n] = C
        coef = np.linalg.solve(kkt, np.concatenate([2.0 * D.T @ disp, e]))[:n]
    return acc - curv @ coef


def pad_length(low: float, order: int, dt: float) -> int:
    """Samples of zeros at each end before an acausal filter: T_pad = 1.5·N/f_low."""
    return int(math.ceil(1.5 * order / low / dt))


def band_pass(
    acc: np.ndarray, dt: float, low: float | None, high: float | None, order: int = 4
) -> np.ndarray:
    """Zero-phase Butterworth: band-pass (both corners), high-pass (``low`` only) or low-pass
    (``high`` only); corners in Hz, ``high`` below the Nyquist frequency 1/(2 dt)."""
    from scipy import signal

    nyquist = 0.5 / dt
    if low is None and high is None:
        return np.asarray(acc, float)
    if high is not None and not 0 < high < nyquist:
        raise ValueError(f"high corner {high} Hz must be in (0, {nyquist:g}) Hz (Nyquist)")
    if low is not None and not 0 < low < (high if high is not None else nyquist):
        raise ValueError(f"low corner {low} Hz must be > 0 and below the high corner")
    if low is not None and high is not None:
        sos = signal.butter(order, [low, high], btype="bandpass", fs=1.0 / dt, output="sos")
    elif low is not None:
        sos = signal.butter(order, low, btype="highpass", fs=1.0 / dt, output="sos")
    else:
        sos = signal.butter(order, high, btype="lowpass", fs=1.0 / dt, output="sos")
    pad = pad_length(low, order, dt) if low is not None else 0
    x = np.concatenate([np.zeros(pad), np.asarray(acc, float), np.zeros(pad)])
    y = signal.sosfiltfilt(sos, x, padtype=None)
    return y[pad : y.size - pad]


def geometric_mean(values) -> float:
    values = np.asarray(values, float)
    return float(np.exp(np.mean(np.log(values))))
