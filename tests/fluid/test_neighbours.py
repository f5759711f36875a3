"""Cell-list neighbour search against a brute-force NumPy search."""

import numpy as np
import pytest

from fsi.fluid.neighbours import NeighbourSearch, counting_sort, gathered, make_grid


@pytest.mark.parametrize("dim", [2, 3])
def test_neighbour_list_matches_brute_force(dim):
    rng = np.random.default_rng(1)
    n, radius = 400, 0.15
    pos = rng.uniform(-0.1, 1.1, size=(n, 3))  # some outside the grid box [0, 1]: clamped
    if dim == 2:
        pos[:, 1] = 0.0
    grid = make_grid([0, 0, 0], [1, 1, 1], radius, dim)
    ns = NeighbourSearch(grid, radius, n, cap=4)  # too small on purpose: must grow
    order = ns.sort_order(pos)
    pos = np.ascontiguousarray(pos[order])
    kind = (rng.uniform(size=n) < 0.3).astype(np.int8)  # 1 = boundary: lists fluid only
    ns.rebuild(pos, kind)
    d2 = ((pos[:, None, :] - pos[None, :, :]) ** 2).sum(axis=2)
    for i in range(n):
        got = np.sort(ns.nbr[i, : ns.count[i]])
        want = np.flatnonzero((d2[i] < radius**2) & ((kind[i] == 0) | (kind == 0)))
        np.testing.assert_array_equal(got, want, err_msg=f"particle {i} (kind {kind[i]})")
    assert (np.diff(ns.cell) >= 0).all(), "particles not sorted by cell"


def test_counting_sort_is_a_stable_permutation():
    cell = np.array([3, 1, 3, 0, 2, 1], dtype=np.int64)
    order, start = counting_sort(cell, 5)
    np.testing.assert_array_equal(order, np.argsort(cell, kind="stable"))
    np.testing.assert_array_equal(start, [0, 1, 3, 4, 6, 6])


def test_sort_and_gather_equal_numpy_stable_argsort_and_fancy_indexing():
    # the solver's re-sort (cell ids, counting sort, `gathered` rows) against NumPy: the
    # stable argsort of the cell ids and a[order] of each kind of particle array, to the bit
    rng = np.random.default_rng(7)
    n = 5000
    pos = rng.uniform(-0.05, 1.05, size=(n, 3))
    grid = make_grid([0, 0, 0], [1, 1, 1], 0.3, 3)  # 7^3 cells, about 15 particles each
    ns = NeighbourSearch(grid, 0.3, n)
    ix = np.clip(np.floor((pos - grid.lo) * (1.0 / grid.cs)).astype(np.int64), 0, grid.n - 1)
    cell = ix[:, 0] + grid.n[0] * (ix[:, 1] + grid.n[1] * ix[:, 2])
    assert len(np.unique(cell)) < n // 2, "the case needs cells holding several particles"
    want = np.argsort(cell, kind="stable")
    order = ns.sort_order(pos)
    np.testing.assert_array_equal(order, want)
    np.testing.assert_array_equal(ns.cell, cell[want])
    arrays = [
        pos,
        rng.normal(size=n),
        rng.integers(-1, 5, n).astype(np.int8),
        rng.permutation(n).astype(np.int64),
        np.asfortranarray(rng.normal(size=(n, 3))),
    ]
    for a in arrays:
        got = gathered(a, order)
        assert got.dtype == a.dtype and got.shape == a.shape and got.flags.c_contiguous
        np.testing.assert_array_equal(got, a[want])
        assert got.tobytes() == np.ascontiguousarray(a[want]).tobytes(), a.dtype


def test_a_full_row_is_complete_and_one_column_short_grows():
    # the build writes every candidate at the row's next free column (no branch on the
    # distance), the table's last column taking the writes past a full row: a table exactly
    # one column wider than the longest list keeps every list whole, one column narrower grows
    rng = np.random.default_rng(4)
    n, radius = 300, 0.2
    pos = rng.uniform(0.0, 1.0, size=(n, 3))
    grid = make_grid([0, 0, 0], [1, 1, 1], radius, 3)
    kind = np.zeros(n, dtype=np.int8)
    probe = NeighbourSearch(grid, radius, n, cap=n + 1)
    pos = np.ascontiguousarray(pos[probe.sort_order(pos)])
    probe.rebuild(pos, kind)
    longest = int(probe.count.max())
    d2 = ((pos[:, None, :] - pos[None, :, :]) ** 2).sum(axis=2)
    for width, grows in ((longest + 1, False), (longest, True)):
        ns = NeighbourSearch(grid, radius, n, cap=width)
        ns.sort_order(pos)
        ns.rebuild(pos, kind)
        assert (ns.nbr.shape[1] > width) == grows
        for i in range(n):
            got = np.sort(ns.nbr[i, : ns.count[i]])
            np.testing.assert_array_equal(got, np.flatnonzero(d2[i] < radius**2))
