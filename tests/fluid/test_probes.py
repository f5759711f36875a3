"""A probe's kernel is the fluid's W(·, h); its search radius only bounds the particles read.

Reference: W(r, h) = 0 for r >= 2h (compact support, `kernels`), so searching beyond 2h adds
only zero weights and must give the same pressure to round-off (were h taken from the radius,
a 3h search would give a different kernel and a 0.1-0.3 % different value).
"""

import numpy as np
import pytest

from fsi.fluid.solver import FluidSolver
from fsi.scene.cases import hydrostatic_scene


@pytest.mark.parametrize("order", [0, 1, 2])
def test_search_radius_does_not_change_the_kernel(order):
    s = FluidSolver(hydrostatic_scene(dim=2, length=0.2, depth=0.1, spacing=0.01))
    for _ in range(5):
        s.step()
    pts = np.array([[0.1, 0.0, 0.02], [0.005, 0.0, 0.05], [0.15, 0.0, 0.09]])
    p2h = s.sample_pressure(pts, order=order)
    p3h = s.sample_pressure(pts, radius=1.5 * s.radius, order=order)
    assert np.all(p2h > 0.0)
    np.testing.assert_allclose(p3h, p2h, rtol=1e-12)


def test_shift_carries_the_average_along_the_body_force():
    """The body-corrected average (order 2) about q carried to q + s: in the liquid at rest at
    its start (each particle at ρ0 g (d − z), the hydrostatic state) it reads ρ0 g (d − z − s_z)
    to round-off, the value at q + s, whatever the horizontal part of s (the gradient ρ0 b is
    vertical); a dry point still reads 0 (fsi/fluid/probes.py)."""
    s = FluidSolver(hydrostatic_scene(dim=2, length=0.2, depth=0.1, spacing=0.01))
    rg = s.rho0 * 9.81
    pts = np.array([[0.1, 0.0, 0.02], [0.005, 0.0, 0.05], [0.15, 0.0, 0.08], [0.1, 0.0, 0.2]])
    shift = np.array([[0.0, 0.0, 0.015], [0.01, 0.0, -0.015], [-0.02, 0.0, 0.01], [0, 0, 0.01]])
    p = s.sample_pressure(pts, order=2, shift=shift)
    exact = rg * (0.1 - pts[:3, 2] - shift[:3, 2])
    np.testing.assert_allclose(p[:3], exact, rtol=1e-9)
    assert p[3] == 0.0
    np.testing.assert_allclose(s.sample_pressure(pts[:3], order=2), rg * (0.1 - pts[:3, 2]), 1e-9)
