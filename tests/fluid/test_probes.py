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
