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
