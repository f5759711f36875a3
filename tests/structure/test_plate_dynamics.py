"""Modes and Newmark dynamics of the simply supported plate.

Reference: f_mn = (π/2)(m²/a² + n²/b²) √(D/(ρ t)) (Kirchhoff plate, Leissa, *Vibration of
Plates*, NASA SP-160, eq. 4.26), computed here. Newmark average acceleration conserves the
energy of a linear undamped system exactly (Hughes, *The Finite Element Method*, §9.3), and a
suddenly applied constant load gives a peak dynamic amplification of 2 (undamped SDOF; for the
plate's centre every odd-odd mode peaks at t = T₁₁/2 since ω_mn/ω_11 = (m²+n²)/2 is odd).
"""

import numpy as np

from fsi.structure import loads, meshing
from fsi.structure.dynamics import Newmark
from fsi.structure.modal import natural_modes
from fsi.structure.shell import ShellModel

E, NU, RHO = 210e9, 0.3, 7800.0
AX, BY, T = 1.0, 0.8, 0.01
SS = {e: "simply_supported" for e in ("x0", "x1", "y0", "y1")}
CENTRE = [AX / 2, BY / 2, 0.0]


def f_mn(m, n, by=BY):
    D = E * T**3 / (12 * (1 - NU**2))
    return np.pi / 2 * (m**2 / AX**2 + n**2 / by**2) * np.sqrt(D / (RHO * T))


def model(n=8, by=BY):
    sm = meshing.rectangle(AX, by, n, n)
    return ShellModel(sm, E, NU, RHO, T, supports=SS)


def test_first_four_frequencies():
    """First four natural frequencies within 1 % of f_mn."""
    freqs, modes = natural_modes(model(8), 4)
    pairs = sorted(((m, n) for m in range(1, 5) for n in range(1, 5)), key=lambda p: f_mn(*p))
    ref = np.array([f_mn(*p) for p in pairs[:4]])
    for (m, n), f, r in zip(pairs, freqs, ref, strict=False):
        print(f"f_{m}{n}: FE {f:9.4f} Hz  analytic {r:9.4f} Hz  err {f / r - 1:+.3%}")
    assert np.all(np.abs(freqs / ref - 1) < 0.01), (freqs, ref)
    assert len(modes) == 4


def _centre_dof(m):
    return m.nearest_dof(CENTRE, 2)


def test_free_vibration_period_and_energy():
    """Released from its static shape, period of f_11 within 1 %; undamped energy
    drift < 1e-6 (relative) over 100 periods."""
    m = model(4)
    f11 = f_mn(1, 1)
    steps_per_period, periods = 40, 100
    nm = Newmark(m, dt=1.0 / f11 / steps_per_period)
    f = m.assemble_vector(loads.pressure_form(m, 1.0e3))
    w0 = m.solve_static(loads.pressure_form(m, 1.0e3))
    nm.initialise(d0=w0.vector)  # released at rest, no load
    zero = f.duplicate()
    zero.set(0.0)
    dof = _centre_dof(m)
    e0 = nm.energies()["balance"]
    ts, ws, drift = [0.0], [nm.d.array[dof]], 0.0
    for _ in range(steps_per_period * periods):
        ts.append(nm.step(zero))
        ws.append(nm.d.array[dof])
        drift = max(drift, abs(nm.energies()["balance"] - e0) / e0)
    ts, ws = np.array(ts), np.array(ws)
    s = np.sign(ws)
    i = np.nonzero(s[:-1] * s[1:] < 0)[0]
    tz = ts[i] - ws[i] * (ts[i + 1] - ts[i]) / (ws[i + 1] - ws[i])  # linear interpolation
    period = 2 * np.mean(np.diff(tz))
    print(
        f"f_11: Newmark {1 / period:.4f} Hz, analytic {f11:.4f} Hz, err {1 / period / f11 - 1:+.3%}"
    )
    print(f"energy drift over {periods} periods: {drift:.2e}")
    assert abs(1 / period / f11 - 1) < 0.01
    assert drift < 1e-6
    # Sharper: the trapezoidal rule maps ω to ω̄ with ω̄Δt = 2 arctan(ωΔt/2) (Hughes, *The Finite
    # Element Method*, §9.3; -0.205 % at 40 steps a period), applied to the FE model's own f_11
    # (+0.022 % on 4x4). The higher modes in the static shape shift the zero crossings by
    # about 0.002 %.
    fh = natural_modes(m, 1)[0][0]
    w_dt = 2 * np.pi * fh * nm.dt
    f_newmark = fh * 2 * np.arctan(w_dt / 2) / w_dt
    print(f"FE f_11 {fh:.4f} Hz -> Newmark {f_newmark:.4f} Hz; measured {1 / period:.4f} Hz")
    assert abs(1 / period / f_newmark - 1) < 5e-4


def test_step_load_dynamic_amplification():
    """Suddenly applied uniform pressure from rest: peak / static = 2 within 2 %.

    Square plate: there every odd-odd mode is at its maximum at t = T₁₁/2 (see module doc), so
    the peak at the centre is 2, at T₁₁/2, for the sum of modes, not only for the first one.
    That needs the FE's higher modes to be close to odd multiples of f₁₁: on 4x4 cells they
    are not, and the modes beat to 2.024 at 1.5 T₁₁ (measured); on 8x8 the peak is 2.0001 at
    T₁₁/2."""
    m = model(8, by=AX)
    f11 = f_mn(1, 1, by=AX)
    nm = Newmark(m, dt=1.0 / f11 / 200)
    f = m.assemble_vector(loads.pressure_form(m, 1.0e3))
    dof = _centre_dof(m)
    w_static = m.solve_static(loads.pressure_form(m, 1.0e3)).x.array[dof]
    nm.initialise(f0=f)
    peak, t_peak = 0.0, 0.0
    for _ in range(300):  # 1.5 periods of f_11
        nm.step(f)
        if nm.d.array[dof] / w_static > peak:
            peak, t_peak = nm.d.array[dof] / w_static, nm.t
    print(f"dynamic amplification {peak:.4f} at t = {t_peak * f11:.3f} T11")
    assert abs(peak / 2 - 1) < 0.02
    assert abs(t_peak * f11 - 0.5) < 0.01, "the peak must come at T11/2"


def test_rayleigh_damping_decay_and_energy_balance():
    """Mass-proportional damping C = αM, α = 2ζω₁₁: the (1,1) free vibration decays like
    exp(-ζ ω₁₁ t) (modal damping ζ_i = α/(2ω_i), Chopra, *Dynamics of Structures*, §11.4), and
    kinetic + strain + dissipated energy stays equal to the initial strain energy."""
    m = model(4)
    f11, zeta = f_mn(1, 1), 0.02
    w11 = 2 * np.pi * f11
    nm = Newmark(m, dt=1.0 / f11 / 40, rayleigh_alpha=2 * zeta * w11)
    w0 = m.solve_static(loads.pressure_form(m, 1.0e3))
    nm.initialise(d0=w0.vector)
    zero = nm.d.duplicate()
    zero.set(0.0)
    dof = _centre_dof(m)
    e0 = nm.energies()["balance"]
    ts, ws, bal = [0.0], [nm.d.array[dof]], 0.0
    for _ in range(40 * 10):
        ts.append(nm.step(zero))
        ws.append(nm.d.array[dof])
        bal = max(bal, abs(nm.energies()["balance"] - e0) / e0)
    ws = np.abs(np.array(ws))
    peaks = [i for i in range(1, len(ws) - 1) if ws[i] >= ws[i - 1] and ws[i] > ws[i + 1]]
    rate = -np.polyfit(np.array(ts)[peaks], np.log(ws[peaks]), 1)[0]
    print(f"decay rate {rate:.4f} 1/s, ζω₁₁ = {zeta * w11:.4f} 1/s; energy balance {bal:.1e}")
    assert abs(rate / (zeta * w11) - 1) < 0.03
    assert bal < 1e-6


def test_ground_acceleration_load_is_minus_m_r():
    """-M r a_g with r a unit translation along z equals the self-weight load for g = a_g."""
    m = model(2)
    nm = Newmark(m, dt=1e-3)
    mr = nm.ground_load("z")
    sw = m.assemble_vector(loads.self_weight_form(m, gravity=1.0))  # ∫ ρ t (0,0,-1)·δu
    assert np.allclose(-mr.array, sw.array, rtol=1e-10, atol=1e-12 * np.abs(sw.array).max())
    assert np.abs(mr.array).max() > 0
