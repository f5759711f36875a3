"""MLS density re-initialisation (eqs. 7–10) and Shepard."""

import numpy as np
import pytest

from fsi.fluid.equations import BOUNDARY, FLUID
from fsi.fluid.kernels import CUBIC, WENDLAND
from fsi.fluid.neighbours import NeighbourSearch, make_grid
from fsi.fluid.reinit import invert_small, mls_density, shepard_density


def lattice_block(dim, n=12, dx=0.01, jitter=0.0, seed=0):
    ax = (np.arange(n) + 0.5) * dx
    axes = [ax, ax, ax] if dim == 3 else [ax, np.zeros(1), ax]
    g = np.meshgrid(*axes, indexing="ij")
    pos = np.stack([a.ravel() for a in g], axis=1)
    pos += jitter * dx * np.random.default_rng(seed).uniform(-1, 1, pos.shape)
    if dim == 2:
        pos[:, 1] = 0.0
    return pos


def neighbours(pos, h, dim):
    grid = make_grid(pos.min(axis=0) - h, pos.max(axis=0) + h, 2 * h, dim)
    ns = NeighbourSearch(grid, 2 * h, len(pos))
    order = ns.sort_order(pos)
    pos = np.ascontiguousarray(pos[order])
    ns.rebuild(pos, np.zeros(len(pos), dtype=np.int8))
    return pos, ns


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kid", [CUBIC, WENDLAND])
def test_mls_reproduces_linear_density(dim, kid):
    # interior particles (full support) must get the linear field back to round-off (1e-10)
    dx, h = 0.01, 0.015
    pos, ns = neighbours(lattice_block(dim, n=12 if dim == 2 else 9, jitter=0.2), h, dim)
    rho = 1000.0 + 50.0 * pos[:, 0] - 80.0 * pos[:, 2] + (30.0 * pos[:, 1] if dim == 3 else 0)
    mass = rho * dx**dim * (1 + 0.1 * np.sin(np.arange(len(pos))))  # any masses: V = m/rho
    rho = rho.copy()
    kind = np.zeros(len(pos), dtype=np.int8)
    out = np.empty_like(rho)
    fell = mls_density(pos, rho, mass, kind, ns.nbr, ns.count, h, kid, dim, out)
    lo, hi = pos.min(axis=0) + 2 * h, pos.max(axis=0) - 2 * h
    inner = (
        np.all((pos >= lo) & (pos <= hi), axis=1)
        if dim == 3
        else (
            (pos[:, 0] >= lo[0])
            & (pos[:, 0] <= hi[0])
            & (pos[:, 2] >= lo[2])
            & (pos[:, 2] <= hi[2])
        )
    )
    assert inner.sum() > 4
    err = np.abs(out[inner] / rho[inner] - 1).max()
    assert err < 1e-10, f"MLS error on a linear field {err:.2e} (want < 1e-10)"
    assert np.isfinite(out).all() and fell == 0
    # linear MLS is exact with a one-sided (wall) support too, as long as A is regular
    assert np.abs(out / rho - 1).max() < 1e-10


@pytest.mark.parametrize("dim", [2, 3])
def test_mls_falls_back_without_nan_at_a_free_surface(dim):
    dx, h = 0.01, 0.015
    pos = lattice_block(dim, n=8)
    spray = np.array([[0.3, 0.0, 0.3], [0.3 + 0.5 * dx, 0.0, 0.3], [0.5, 0.0, 0.5]])
    spray[:, 1] = 0.0 if dim == 2 else 0.04
    pos, ns = neighbours(np.concatenate([pos, spray]), h, dim)
    rho = np.full(len(pos), 1000.0)
    kind = np.zeros(len(pos), dtype=np.int8)
    kind[::17] = BOUNDARY  # boundary particles are left alone
    out = np.empty_like(rho)
    fell = mls_density(pos, rho, np.full(len(pos), 1000.0 * dx**dim), kind, ns.nbr, ns.count,
                       h, CUBIC, dim, out)  # fmt: skip
    assert np.isfinite(out).all(), "MLS produced NaN/inf"
    assert fell >= 3, f"the isolated spray particles must fall back to Shepard ({fell})"
    assert (out > 0).all()
    np.testing.assert_array_equal(out[kind == BOUNDARY], rho[kind == BOUNDARY])


def test_shepard_keeps_a_uniform_density():
    dx, h, dim = 0.01, 0.015, 2
    pos, ns = neighbours(lattice_block(dim, n=10, jitter=0.3), h, dim)
    rho = np.full(len(pos), 1003.0)
    out = np.empty_like(rho)
    shepard_density(pos, rho, rho * dx * dx, np.full(len(pos), FLUID, dtype=np.int8), ns.nbr,
                    ns.count, h, CUBIC, dim, out)  # fmt: skip
    np.testing.assert_allclose(out, 1003.0, rtol=1e-12)


def test_invert_small_against_numpy():
    a = np.array([[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]])
    inv = np.empty_like(a)
    cond = invert_small(a.copy(), inv)
    np.testing.assert_allclose(inv, np.linalg.inv(a), rtol=1e-12)
    assert cond == pytest.approx(np.linalg.cond(a, 1), rel=1e-12)
    assert invert_small(np.ones((3, 3)), inv) == np.inf
