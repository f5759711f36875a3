"""Tait equation of state (6) and the hydrostatic initial density."""

import numpy as np

from fsi.fluid import eos, scales


def test_tait_and_inverse():
    rho0, c0 = 1000.0, 17.0
    b = scales.tait_b(c0, rho0)
    assert b == c0**2 * rho0 / 7.0
    rho = np.linspace(990.0, 1020.0, 7)
    p = np.empty_like(rho)
    eos.pressures(rho, np.zeros(rho.size, dtype=np.int8), rho0, b, 7.0, p)
    np.testing.assert_allclose(p, b * ((rho / rho0) ** 7 - 1.0), rtol=1e-13)
    back = np.array([eos.tait_density(x, rho0, b, 7.0) for x in p])
    np.testing.assert_allclose(back, rho, rtol=1e-13)


def test_hydrostatic_density_gives_rho_g_depth():
    rho0, g, c0 = 1000.0, 9.81, 17.0
    b = scales.tait_b(c0, rho0)
    depth = np.array([-0.1, 0.0, 0.1, 0.3])
    rho = eos.hydrostatic_density(depth, rho0, g, b)
    p = b * ((rho / rho0) ** 7 - 1.0)
    np.testing.assert_allclose(p, rho0 * g * np.maximum(depth, 0), rtol=1e-10, atol=1e-9)


def test_power_by_products_within_a_few_rounding_errors_of_pow():
    # x⁷ and x³ by products (eos.power) round three times where pow rounds once: the bound of
    # the rounding errors' sum, 6u for x·x²·(x²)² and 2u for x·x·x (u = 2^-53), against the
    # power in 50-digit decimal arithmetic
    from decimal import Decimal, getcontext

    getcontext().prec = 50
    x = np.random.default_rng(7).uniform(0.9, 1.1, 2000)
    for e in (7, 3):
        exact = np.array([float(Decimal(v) ** e) for v in x])
        got = np.array([eos.power(v, float(e)) for v in x])
        assert np.max(np.abs(got - exact) / exact) <= (6 if e == 7 else 2) * 2.0**-53 * 1.0001
    # any other exponent is the library's pow itself
    assert all(eos.power(v, 7.5) == v**7.5 for v in x[:50])


def test_time_step_from_the_maxima_is_the_minimum_of_eq_12():
    # eq. (12) per particle, Δt = CFL min(min_a √(h/|f_a|), min_a h/(c_a + vsig_a)), with
    # c_a = c0 (ρ_a/ρ0)³, against the kernel that takes it from the maxima: bitwise the same
    from fsi.fluid.integrators import time_step

    rng = np.random.default_rng(3)
    n, h, c0, rho0 = 5000, 0.03, 17.0, 1000.0
    body = np.array([0.0, 0.0, -9.81])
    for _ in range(50):
        rho = rho0 * (1.0 + 1e-3 * rng.random(n))
        kind = (rng.random(n) < 0.3).astype(np.int8)
        acc = rng.standard_normal((n, 3)) * 10 ** rng.uniform(-3, 2)
        vsig = rng.random(n) * 10 ** rng.uniform(-3, 2)
        f = np.sqrt((acc[:, 0] + body[0]) ** 2 + (acc[:, 1] + body[1]) ** 2
                    + (acc[:, 2] + body[2]) ** 2)  # fmt: skip
        x = rho / rho0
        fluid = kind == 0
        tf = np.sqrt(h / f[fluid]).min()
        tcv = (h / (c0 * (x * x * x) + vsig))[fluid].min()
        assert time_step(acc, vsig, kind, rho, h, c0, rho0, 7.0, body, 0.3) == 0.3 * min(tf, tcv)
