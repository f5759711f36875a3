"""EN 1998-1 elastic spectra and spectrum-compatible accelerograms (fsi.motion.eurocode8)."""

from __future__ import annotations

import numpy as np
import pytest

from fsi.motion import eurocode8 as ec8
from fsi.motion.spectra import response_spectrum

G = 9.80665


def test_damping_correction_eq_3_6():
    assert ec8.damping_correction(5.0) == 1.0
    assert ec8.damping_correction(10.0) == pytest.approx((10 / 15) ** 0.5)
    assert ec8.damping_correction(30.0) == 0.55, "floor of 0.55"


def test_horizontal_spectrum_at_its_corners():
    # type 1, ground C (Table 3.2: S = 1.15, T_B 0.2, T_C 0.6, T_D 2.0 s), a_g = 0.25 g:
    # S_e(0) = a_g S, plateau 2.5 a_g S, then ∝ 1/T to T_D and ∝ 1/T² after (eqs. 3.2–3.5)
    ag = 0.25 * G
    T = np.array([0.0, 0.1, 0.2, 0.6, 1.2, 2.0, 4.0])
    se = ec8.elastic_spectrum(T, ag, "C", 1)
    plateau = 2.5 * ag * 1.15
    expect = [ag * 1.15, ag * 1.15 * (1 + 0.5 * 1.5), plateau, plateau, plateau * 0.5,
              plateau * 0.3, plateau * 0.6 * 2.0 / 16.0]  # fmt: skip
    np.testing.assert_allclose(se, expect, rtol=1e-12)
    # type 2 ground D (Table 3.3: S = 1.8, T_C = 0.30 s) and 10 % damping (η = 0.816)
    se2 = ec8.elastic_spectrum([0.2], ag, "D", 2, damping=10.0)
    assert se2[0] == pytest.approx(ag * 1.8 * 2.5 * (10 / 15) ** 0.5)


def test_vertical_spectrum_table_3_4():
    ag = 0.3 * G
    sv = ec8.vertical_spectrum([0.0, 0.1, 0.5, 2.0], ag, 1)
    avg = 0.9 * ag
    np.testing.assert_allclose(sv, [avg, 3.0 * avg, 3.0 * avg * 0.15 / 0.5,
                                    3.0 * avg * 0.15 * 1.0 / 4.0], rtol=1e-12)  # fmt: skip


@pytest.mark.parametrize(("seed", "ground", "kind"), [(0, "A", "trapezoidal"),
                                                      (7, "D", "saragoni_hart")])  # fmt: skip
def test_generated_accelerogram_meets_the_code(seed, ground, kind):
    # §3.2.3.1.2(4): no ordinate of the 5 % spectrum below 90 % of S_e in the band (here
    # 0.2–2 T1 with T1 = 0.5 s), the PGA not below a_g S; recomputed here independently of
    # the generator's own check, on a finer period grid
    ag = 0.2 * G
    S = ec8.HORIZONTAL[1][ground][0]

    def target(T):
        return ec8.elastic_spectrum(T, ag, ground, 1)

    gen = ec8.compatible_accelerogram(target, (0.1, 1.0), pga=ag * S, seed=seed,
                                      envelope_kind=kind)  # fmt: skip
    T = np.geomspace(0.1, 1.0, 200)
    psa = response_spectrum(gen.acc, gen.dt, T, 0.05).psa
    assert np.min(psa / target(T)) >= 0.9, f"lowest ratio {np.min(psa / target(T)):.3f}"
    assert np.abs(gen.acc).max() >= ag * S * (1 - 1e-12)
    again = ec8.compatible_accelerogram(target, (0.1, 1.0), pga=ag * S, seed=seed,
                                        envelope_kind=kind)  # fmt: skip
    np.testing.assert_array_equal(gen.acc, again.acc, err_msg="a seed gives one accelerogram")


def test_envelopes():
    t = np.linspace(0, 17, 1701)
    trap = ec8.envelope(t, "trapezoidal", 2.0, 10.0, 5.0)
    assert trap[0] == 0 and trap[-1] == 0 and np.all(trap[200:1201] == 1.0)
    sh = ec8.envelope(t, "saragoni_hart", 2.0, 10.0, 5.0)
    # I = 1 at ε t_n (its maximum) and η = 0.05 at t_n (Boore 2003 eq. 11)
    assert sh.max() == pytest.approx(1.0, abs=1e-4) and t[np.argmax(sh)] == pytest.approx(3.4)
    assert sh[-1] == pytest.approx(0.05, rel=1e-9)
