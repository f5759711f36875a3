"""Free sloshing of the first mode in the paper's 0.8 m x 0.3 m tank (issue 3, item 5).

Reference: linear potential theory, ω² = g k tanh(k H), k = π/L (Lamb 1932, §257), computed
here; f1 = 0.898 Hz for L = 0.8 m, H = 0.3 m. Initial surface H + A cos(πx/L), A = 2 mm, at
rest. The period of the right-wall gauge (the paper's A_max gauge) must be within 2 %. It is
fitted (decaying cosine on a slowly drifting mean) over 2.5 s (2.2 periods) at dx = H/30.
"""

import numpy as np

from fsi.fluid.cases import fit_period, sloshing_scene
from fsi.fluid.linear_theory import sloshing_frequency
from fsi.fluid.solver import FluidSolver


def test_first_mode_period_within_2_percent():
    L, H, g = 0.8, 0.3, 9.81
    f1 = sloshing_frequency(L, H, g)
    assert abs(f1 - 0.898) < 1e-3
    s = FluidSolver(sloshing_scene(spacing=0.01, duration=2.5, kernel="wendland"))
    ts, right, left = [], [], []
    while s.time < 2.5:
        s.step()
        if s.n_steps % 10 == 0:
            v = s.probe_values()
            ts.append(s.time)
            right.append(v["eta_right"])
            left.append(v["eta_left"])
    period, amp = fit_period(ts, right, f1)
    period_l, amp_l = fit_period(ts, left, f1)
    err = period * f1 - 1.0
    print(
        f"\nright wall: period {period:.4f} s, theory {1 / f1:.4f} s, error {err:+.2%}, "
        f"amplitude {amp * 1e3:.2f} mm; left wall {period_l * f1 - 1:+.2%}, {amp_l * 1e3:.2f} mm"
    )
    assert abs(err) < 0.02, f"sloshing period off by {err:+.2%} (limit 2 %)"
    assert 1e-3 < amp < 3e-3, f"gauge amplitude {amp * 1e3:.2f} mm for a 2 mm mode"
    assert np.isfinite(right).all()
