"""Forced sloshing from rest against linear potential theory, small size.

Reference: the modal solution of `fsi.fluid.linear_theory` (undamped, 200 odd modes) for the
2D tank 0.8 m x 0.3 m under a0 sin(ωt), ω = 0.5 ω1, a0 such that the linear peak run-up at the
right wall is 1 % of H (3 mm; second-order terms O(k1 ζ) = 1.2 %). The criterion:
peak run-up within 3 % and RMS difference within 5 % of the peak over the record, for the
antisymmetric part of the two wall gauges (the odd modes; see `fsi.studies.forced_response`)
and for the particles' modal wall elevation over the odd modes 1-9 (against the theory's same
nine modes).
Numerics: `fsi.fluid.cases.LINEAR_SLOSHING` (h = 3 dx, laminar viscosity, δ-SPH), the
study's default. With the scene defaults (h = 1.5 dx, α = 0.01, MLS) the peak was 14 % high
and the RMS difference 18 % of the peak at dx = 0.02.
"""

import pytest

from fsi.fluid.cases import LINEAR_SLOSHING
from fsi.studies.forced_response import run_case


@pytest.mark.slow
def test_forced_response_at_half_the_first_frequency(tmp_path):
    r = run_case(0.5, 0.01, 4.0, 0.003, settle=0.5, workdir=tmp_path, **LINEAR_SLOSHING)
    print(f"\ngauges: peak {r['peak_error']:+.1%}, RMS {r['rms_error']:.1%} of the peak; modal: "
          f"peak {r['modal_peak_error']:+.1%}, RMS {r['modal_rms_error']:.1%}")  # fmt: skip
    for kind in ("", "modal_"):
        peak, rms = r[kind + "peak_error"], r[kind + "rms_error"]
        assert abs(peak) < 0.03, f"{kind}peak run-up off by {peak:+.1%}"
        assert rms < 0.05, f"{kind}RMS difference {rms:.1%} of the peak"
