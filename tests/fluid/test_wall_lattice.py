"""The wall-lattice spring of `fsi.studies.wall_lattice` (the cause of the fast
sloshing at h = 1.5-2 dx).

References: (1) the production pair loop `compute_rates` itself, evaluated on a fluid particle
beside a lattice of boundary particles at one uniform pressure, whose tangential acceleration
must be −(2P/ρ) R_t(s) with R_t from the study's independent lattice sum; (2) the continuum
limit: a wall refined along itself (spacing dx/8) exerts no tangential force at uniform
pressure (translation invariance), so the ripple slope κ must fade towards 0."""

import numpy as np
import pytest

from fsi.fluid.equations import BOUNDARY, FLUID, compute_rates, make_scheme
from fsi.fluid.kernels import get_kernel
from fsi.studies.wall_lattice import ripple_slope, wall_sum


def tangential_acceleration(kernel, h_ratio, column, s, dx=0.01, pressure=1500.0):
    """a_z of a fluid particle at x = (column + ½) dx, z = s dx beside 4 + 2 h/dx boundary
    layers of the fluid lattice, every particle at ρ0 and P (the pair loop of (4))."""
    rho0 = 1000.0
    layers = int(np.ceil(2 * h_ratio)) + 1
    ks = np.arange(-12, 13)
    wall = [(-(j + 0.5) * dx, 0.0, k * dx) for j in range(layers) for k in ks]
    pos = np.array([((column + 0.5) * dx, 0.0, s * dx)] + wall)
    n = len(pos)
    kind = np.array([FLUID] + [BOUNDARY] * (n - 1), dtype=np.int8)
    rho = np.full(n, rho0)
    p = np.full(n, pressure)
    m = np.full(n, rho0 * dx * dx)
    par = make_scheme(h=h_ratio * dx, rho0=rho0, b=1e5, gamma=7.0, c0=10.0, alpha=0.0, beta=0.0,
                      nu=0.0, delta=0.0, g=9.81, kernel=get_kernel(kernel).id, dim=2)  # fmt: skip
    nbr = np.tile(np.arange(n, dtype=np.int32), (n, 1))
    count = np.full(n, n, dtype=np.int32)
    acc, drho, de, vs = np.zeros((n, 3)), np.zeros(n), np.zeros(n), np.zeros(n)
    compute_rates(pos, np.zeros((n, 3)), rho, p, m, kind, nbr, count, par, acc, drho, de, vs,
                  np.zeros(n, dtype=np.int64))  # fmt: skip
    return acc[0, 2], pressure, rho0, dx


@pytest.mark.parametrize("kernel", ["wendland", "cubic"])
@pytest.mark.parametrize("h_ratio", [1.5, 2.0])
@pytest.mark.parametrize("column", [0, 1])
def test_pair_loop_feels_the_lattice_sum(kernel, h_ratio, column):
    for s in (0.0, 0.17, 0.31):
        az, pressure, rho0, dx = tangential_acceleration(kernel, h_ratio, column, s)
        expected = -(2 * pressure / rho0) * wall_sum(kernel, h_ratio, column, s) / dx
        assert az == pytest.approx(expected, rel=1e-9, abs=1e-12)
    # not zero away from s = 0: the spring is there in the production loop
    assert abs(ripple_slope(kernel, h_ratio, column)) > 1e-5


@pytest.mark.parametrize("h_ratio", [1.5, 2.0, 3.0])
def test_ripple_fades_for_a_wall_refined_along_itself(h_ratio):
    cols = range(int(np.ceil(2 * h_ratio - 0.5)))
    lattice = max(abs(ripple_slope("wendland", h_ratio, c)) for c in cols)
    fine = max(abs(ripple_slope("wendland", h_ratio, c, tangential=0.125)) for c in cols)
    assert fine < 0.02 * lattice
