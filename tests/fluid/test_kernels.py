"""Kernel moment identities on a lattice and the kernels against NumPy."""

import numpy as np
import pytest

from fsi.fluid.kernels import KERNELS, get_kernel, kernel_fac, kernel_w


def lattice_moments(kernel, dim, ratio, x0=(0.23, 0.41, 0.17)):
    """Σ V W, Σ V ∇W and Σ V r ⊗ ∇W around an off-lattice point, lattice spacing 1, h = ratio."""
    h = ratio
    n = int(2 * h) + 2
    ax = np.arange(-n, n + 1, dtype=float)
    grid = np.meshgrid(*([ax] * dim), indexing="ij")
    pts = np.stack([g.ravel() for g in grid], axis=1)
    r = np.asarray(x0[:dim]) - pts  # r_ab = x_a − x_b
    rr = np.sqrt((r**2).sum(axis=1))
    w = np.array([kernel.w(q, h, dim) for q in rr])
    fac = np.array([kernel.fac(q, h, dim) for q in rr])
    grad = fac[:, None] * r
    return w.sum(), grad.sum(axis=0), np.einsum("bi,bj->ij", r, grad)


@pytest.mark.parametrize("name", sorted(KERNELS))
@pytest.mark.parametrize("dim", [2, 3])
def test_moment_identities(name, dim):
    # ∫W = 1, ∫∇W = 0, ∫ r ⊗ ∇W = −I (integration by parts); lattice sums with h = 3 dx
    # approximate the integrals to better than 1e-3 (the smooth kernel's lattice error).
    s0, s1, s2 = lattice_moments(get_kernel(name), dim, ratio=3.0)
    assert abs(s0 - 1.0) < 1e-3, f"{name} {dim}D: sum of V W = {s0}, not 1"
    assert np.abs(s1).max() < 1e-3, f"{name} {dim}D: sum of V grad W = {s1}, not 0"
    err = np.abs(s2 + np.eye(dim)).max()
    assert err < 1e-3, f"{name} {dim}D: sum of V r(x)grad W = {s2}, not -I (error {err})"


@pytest.mark.parametrize("name", sorted(KERNELS))
@pytest.mark.parametrize("dim", [2, 3])
def test_sign_and_derivative(name, dim):
    k = get_kernel(name)
    h = 0.7
    r = np.linspace(0.0, 2.2 * h, 400)
    w = np.array([k.w(x, h, dim) for x in r])
    dw = np.array([k.dwdr(x, h, dim) for x in r])
    assert (w >= 0).all(), f"{name}: W < 0 somewhere"
    assert (dw <= 1e-14).all(), f"{name}: dW/dr > 0 somewhere"
    assert w[r >= 2 * h].max() == 0.0, f"{name}: W nonzero outside the support 2h"
    # dW/dr against a central difference of W; (dW/dr)/r against dW/dr divided by r
    e = 1e-6
    fd = np.array([(k.w(x + e, h, dim) - k.w(x - e, h, dim)) / (2 * e) for x in r[1:-1]])
    np.testing.assert_allclose(dw[1:-1], fd, atol=1e-5 / h ** (dim + 1), err_msg=name)
    fac = np.array([k.fac(x, h, dim) for x in r[1:]])
    np.testing.assert_allclose(fac * r[1:], dw[1:], rtol=1e-12, atol=1e-14, err_msg=name)


def test_dispatch_matches_registry_and_py_func():
    for k in KERNELS.values():
        for dim in (2, 3):
            for r in (0.0, 0.3, 0.9, 1.4, 1.99, 2.5):
                assert kernel_w(k.id, r, 1.0, dim) == k.w(r, 1.0, dim)
                assert kernel_fac(k.id, r, 1.0, dim) == k.fac(r, 1.0, dim)
                assert k.w(r, 1.0, dim) == pytest.approx(k.w.py_func(r, 1.0, dim), rel=1e-14)


def test_unknown_kernel_names_the_choices():
    with pytest.raises(ValueError, match="cubic"):
        get_kernel("gaussian")
