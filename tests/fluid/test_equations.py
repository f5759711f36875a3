"""The pair loop `compute_rates` against a plain NumPy evaluation of eqs. (4), (5), (11), the
viscosity terms and δ-SPH, on a small random particle set (all pairs, no cell lists).

`numpy_rates` is an independent reference on purpose: it writes the equations of
`fsi.fluid.equations`' docstring out again in NumPy (it shares no code with the loops), so a
slip in the one implementation of the pair terms there shows up here."""

import numpy as np
import pytest

from fsi.fluid.equations import (
    BOUNDARY,
    FLUID,
    VISC_ARTIFICIAL,
    VISC_LAMINAR,
    artificial_viscosity,
    boundary_forces,
    compute_rates,
    compute_rates_sym,
    has_wall_terms,
    make_scheme,
    pair_blocks,
    rate_buffer,
    wall_pairs,
    wall_rates,
)
from fsi.fluid.kernels import CUBIC, WENDLAND, cubic_fac, wendland_fac
from fsi.fluid.neighbours import NeighbourSearch, make_grid


def numpy_rates(pos, vel, rho, p, m, kind, par):
    h, rho0, c0, alpha, beta, nu, delta, g = (
        par.h,
        par.rho0,
        par.c0,
        par.alpha,
        par.beta,
        par.nu,
        par.delta,
        par.g,
    )
    kid, dim, visc = par.kernel, par.dim, par.visc
    fac_fn = cubic_fac if kid == CUBIC else wendland_fac
    eta2 = 0.01 * h * h
    n = len(pos)
    acc, drho, de = np.zeros((n, 3)), np.zeros(n), np.zeros(n)
    for a in range(n):
        r = pos[a] - pos  # r_ab
        v = vel[a] - vel  # v_ab
        r2 = (r**2).sum(axis=1)
        near = (r2 < 4 * h * h) & (np.arange(n) != a)
        if kind[a] == BOUNDARY:
            near &= kind == FLUID
        for b in np.flatnonzero(near):
            F = fac_fn(np.sqrt(r2[b]), h, dim)
            vr = v[b] @ r[b]
            drho[a] += m[b] * F * vr  # (5)
            if kind[a] == BOUNDARY:
                continue
            pt = p[a] / rho[a] ** 2 + p[b] / rho[b] ** 2
            pi = 0.0
            if visc == VISC_ARTIFICIAL and vr < 0:
                mu = h * vr / (r2[b] + eta2)
                pi = (-alpha * c0 * mu + beta * mu * mu) / (0.5 * (rho[a] + rho[b]))
            if visc == VISC_LAMINAR:
                acc[a] += m[b] * 4 * nu * F * r2[b] / ((rho[a] + rho[b]) * (r2[b] + eta2)) * v[b]
                if kind[b] == BOUNDARY and vr < 0:  # the walls' own α, β = 0
                    mu = h * vr / (r2[b] + eta2)
                    pi = -par.wall_alpha * c0 * mu / (0.5 * (rho[a] + rho[b]))
            if kind[b] == BOUNDARY and r2[b] < par.wall_r0**2:
                # Monaghan (1994): D [(r0/r)^12 − (r0/r)^4] r_ab / r², per unit mass of a
                q = par.wall_r0 / np.sqrt(r2[b])
                acc[a] += par.wall_rep * (q**12 - q**4) / r2[b] * r[b]
            acc[a] -= m[b] * (pt + pi) * F * r[b]  # (4)
            de[a] += 0.5 * m[b] * (pt + pi) * F * vr  # (11)
            if delta > 0 and kind[b] == FLUID:
                dh = g * rho0 / c0**2 * r[b][2]
                drho[a] += (
                    2 * delta * h * c0 * (rho[a] - rho[b] + dh) * F * r2[b] / (r2[b] + eta2)
                ) * (m[b] / rho[b])
    return acc, drho, de


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kid", [CUBIC, WENDLAND])
@pytest.mark.parametrize("visc", [VISC_ARTIFICIAL, VISC_LAMINAR])
def test_rates_match_numpy(dim, kid, visc):
    rng = np.random.default_rng(7 + dim + 10 * kid + 100 * visc)
    n, h = 60, 0.15
    pos = rng.uniform(0, 0.5, size=(n, 3))
    if dim == 2:
        pos[:, 1] = 0.0
    vel = rng.normal(0, 0.3, size=(n, 3))
    rho = 1000 * (1 + 0.01 * rng.normal(size=n))
    kind = np.where(rng.uniform(size=n) < 0.3, BOUNDARY, FLUID).astype(np.int8)
    c0, rho0 = 10.0, 1000.0
    b = c0**2 * rho0 / 7
    p = b * ((rho / rho0) ** 7 - 1)
    m = np.full(n, 0.02)
    par = make_scheme(h=h, rho0=rho0, b=b, gamma=7.0, c0=c0, alpha=0.1, beta=0.2, nu=1e-3,
                      delta=0.1, g=9.81, kernel=kid, dim=dim, visc=visc, energy=True)  # fmt: skip
    nbr = np.tile(np.arange(n, dtype=np.int32), (n, 1))  # everybody is a candidate
    count = np.full(n, n, dtype=np.int32)
    acc, drho, de, vs = np.zeros((n, 3)), np.zeros(n), np.zeros(n), np.zeros(n)
    npair = np.zeros(n, dtype=np.int64)
    compute_rates(pos, vel, rho, p, m, kind, nbr, count, par, acc, drho, de, vs, npair)
    ra, rd, re = numpy_rates(pos, vel, rho, p, m, kind, par)
    d2 = ((pos[:, None] - pos[None]) ** 2).sum(axis=2)
    close = (d2 < 4 * h * h) & ~np.eye(n, dtype=bool)
    close[kind == BOUNDARY] &= (kind == FLUID)[None, :].repeat((kind == BOUNDARY).sum(), 0)
    np.testing.assert_array_equal(npair, close.sum(axis=1), err_msg="pairs evaluated")
    np.testing.assert_allclose(acc, ra, rtol=1e-9, atol=1e-9 * np.abs(ra).max(), err_msg="dv/dt")
    np.testing.assert_allclose(drho, rd, rtol=1e-9, atol=1e-9 * np.abs(rd).max(), err_msg="drho")
    np.testing.assert_allclose(de, re, rtol=1e-9, atol=1e-9 * np.abs(re).max(), err_msg="de/dt")


def _random_set(seed, n=60, h=0.15, dim=2, boundary=0.3):
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, 0.5, size=(n, 3))
    if dim == 2:
        pos[:, 1] = 0.0
    vel = rng.normal(0, 0.3, size=(n, 3))
    rho = 1000 * (1 + 0.01 * rng.normal(size=n))
    kind = np.where(rng.uniform(size=n) < boundary, BOUNDARY, FLUID).astype(np.int8)
    m = 0.02 * (1 + 0.1 * rng.uniform(size=n))
    return pos, vel, rho, kind, m


def _rates(pos, vel, rho, kind, m, **wall):
    c0, rho0 = 10.0, 1000.0
    b = c0**2 * rho0 / 7
    p = b * ((rho / rho0) ** 7 - 1)
    par = make_scheme(h=0.15, rho0=rho0, b=b, gamma=7.0, c0=c0, alpha=0.0, beta=0.0, nu=1e-3,
                      delta=0.1, g=9.81, kernel=WENDLAND, dim=2, visc=VISC_LAMINAR,
                      energy=True, **wall)  # fmt: skip
    n = len(pos)
    nbr = np.tile(np.arange(n, dtype=np.int32), (n, 1))
    count = np.full(n, n, dtype=np.int32)
    acc, drho, de, vs = np.zeros((n, 3)), np.zeros(n), np.zeros(n), np.zeros(n)
    npair = np.zeros(n, dtype=np.int64)
    compute_rates(pos, vel, rho, p, m, kind, nbr, count, par, acc, drho, de, vs, npair)
    if has_wall_terms(par):
        wall_rates(pos, vel, rho, m, wall_pairs(nbr, count, kind), par, acc, de)
    return acc, de, (p, nbr, count, par)


WALL = {"wall_alpha": 0.05, "wall_rep": 2.0, "wall_r0": 0.06}


def test_wall_pairs_are_each_fluid_rows_boundary_entries_in_list_order():
    # the fluid–boundary pairs `wall_rates` visits, against the same selection written out:
    # every fluid particle with a boundary particle in its (shuffled) list, those entries in
    # the list's order; no boundary row, no fluid partner
    pos, vel, rho, kind, m = _random_set(5)
    n = len(pos)
    rng = np.random.default_rng(2)
    count = rng.integers(0, n, n).astype(np.int32)
    nbr = np.array([rng.permutation(n) for _ in range(n)], dtype=np.int32)
    rows, wstart, partners = wall_pairs(nbr, count, kind)
    want = {a: [b for b in nbr[a, : count[a]] if kind[b] != FLUID] for a in range(n)}
    want = {a: v for a, v in want.items() if kind[a] == FLUID and v}
    assert rows.tolist() == sorted(want)
    for i, a in enumerate(rows):
        assert partners[wstart[i] : wstart[i + 1]].tolist() == want[a]


def test_wall_terms_match_numpy():
    # the pair loop and `wall_rates`, the wall-only α and Monaghan's (1994) repulsive force,
    # against their formulas written out in `numpy_rates`; r0 = 0.06 in a 0.5 box of 60
    # particles: a few pairs within reach
    pos, vel, rho, kind, m = _random_set(11)
    acc, de, (p, _, _, par) = _rates(pos, vel, rho, kind, m, **WALL)
    d2 = ((pos[:, None] - pos[None]) ** 2).sum(axis=2)
    fb = (kind[:, None] == FLUID) & (kind[None, :] == BOUNDARY) & (d2 < 0.06**2)
    assert fb.sum() >= 3, "no fluid–boundary pair within r0: the repulsion is not exercised"
    ra, _, re = numpy_rates(pos, vel, rho, p, m, kind, par)
    np.testing.assert_allclose(acc, ra, rtol=1e-9, atol=1e-9 * np.abs(ra).max(), err_msg="dv/dt")
    np.testing.assert_allclose(de, re, rtol=1e-9, atol=1e-9 * np.abs(re).max(), err_msg="de/dt")
    bare, _, _ = _rates(pos, vel, rho, kind, m)
    assert np.abs(acc - bare).max() > 1e-3 * np.abs(bare).max(), "the wall terms changed nothing"


def test_wall_terms_vanish_between_fluid_particles():
    # the wall α and the repulsion act in fluid–boundary pairs only: on fluid alone the rates
    # are bitwise those without them
    pos, vel, rho, kind, m = _random_set(12, boundary=0.0)
    with_wall, de_w, _ = _rates(pos, vel, rho, kind, m, **WALL)
    bare, de, _ = _rates(pos, vel, rho, kind, m)
    np.testing.assert_array_equal(with_wall, bare)
    np.testing.assert_array_equal(de_w, de)


@pytest.mark.parametrize("wall", [{}, WALL], ids=["pressure and laminar", "wall alpha, repulsion"])
def test_wall_forces_balance_the_fluid_momentum(wall):
    # Newton's third law pair by pair: the force the fluid feels from the walls,
    # Σ_fluid m_a dv_a/dt (the fluid–fluid pairs cancel), is minus the force on the walls
    # (`boundary_forces`), to round-off
    pos, vel, rho, kind, m = _random_set(13)
    acc, _, (p, nbr, count, par) = _rates(pos, vel, rho, kind, m, **wall)
    ids = np.flatnonzero(kind == BOUNDARY).astype(np.int64)
    on_walls = boundary_forces(ids, pos, vel, rho, p, m, kind, nbr, count, par).sum(axis=0)
    on_fluid = (m[kind == FLUID, None] * acc[kind == FLUID]).sum(axis=0)
    scale = np.abs(m[:, None] * acc).sum()
    np.testing.assert_allclose(on_fluid + on_walls, 0.0, atol=1e-12 * scale)


def test_artificial_viscosity_of_an_approaching_pair():
    # Monaghan (1992): Π = (−α c̄ μ + β μ²)/ρ̄ with μ = h v_ab·r_ab / (r² + η²) < 0 (h = 0.1,
    # v_ab·r_ab = −0.1, r² = 0.01, η² = 1e-4); the loops give Π = 0 to receding pairs
    # (test_rates_match_numpy)
    mu = 0.1 * -0.1 / (0.01 + 1e-4)
    pi = artificial_viscosity(mu, 10.0, 1000.0, 0.1, 0.0)
    assert pi == pytest.approx(-0.1 * 10.0 * mu / 1000.0) and pi > 0


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("visc", [VISC_ARTIFICIAL, VISC_LAMINAR])
@pytest.mark.parametrize("seed", [1, 3])
def test_symmetric_loop_matches_the_full_loop(dim, visc, seed):
    # each pair once, given to both particles (compute_rates_sym) = every pair from both sides
    rng = np.random.default_rng(3 + dim + 10 * visc + 100 * seed)
    n, h = 700, 0.06
    pos = rng.uniform(0, 0.5, size=(n, 3))
    if dim == 2:
        pos[:, 1] = 0.0
    vel = rng.normal(0, 0.3, size=(n, 3))
    rho = 1000 * (1 + 0.01 * rng.normal(size=n))
    kind = np.where(rng.uniform(size=n) < 0.3, BOUNDARY, FLUID).astype(np.int8)
    b = 100.0**2 * 1000 / 7
    p = b * ((rho / 1000) ** 7 - 1)
    m = 0.02 * (1 + 0.1 * rng.uniform(size=n))
    par = make_scheme(h=h, rho0=1000.0, b=b, gamma=7.0, c0=100.0, alpha=0.1, beta=0.2, nu=1e-3,
                      delta=0.1, g=9.81, wall_visc=0.5, kernel=CUBIC, dim=dim, visc=visc,
                      energy=True)  # fmt: skip
    grid = make_grid([0, 0, 0], [0.5, 0.5, 0.5], 2.2 * h, dim)
    ns = NeighbourSearch(grid, 2.2 * h, n)
    order = ns.sort_order(pos)
    pos, vel, rho, p, m, kind = (
        np.ascontiguousarray(x[order]) for x in (pos, vel, rho, p, m, kind)
    )
    ns.rebuild(pos, kind)
    # the rows of a second list in reverse order: the symmetric loop must not rely on the
    # ascending rows of `build_neighbour_list`
    rev = ns.nbr.copy()
    for a in range(n):
        rev[a, : ns.count[a]] = ns.nbr[a, : ns.count[a]][::-1]
    out = []
    for loop in ("full", "sym", "sym reversed rows"):
        acc, drho, de, vs = np.zeros((n, 3)), np.zeros(n), np.zeros(n), np.zeros(n)
        npair = np.zeros(n, dtype=np.int64)
        nbr = rev if loop == "sym reversed rows" else ns.nbr
        args = (pos, vel, rho, p, m, kind)
        if loop == "full":
            compute_rates(*args, nbr, ns.count, par, acc, drho, de, vs, npair)
        else:
            blocks = pair_blocks(nbr, ns.count, kind)
            assert len(blocks.start) > 2  # several blocks, halos between them
            buf = rate_buffer(blocks, n)
            compute_rates_sym(*args, par, blocks, buf, acc, drho, de, vs, npair)
        out.append((acc, drho, de, vs, npair))
    for got in out[1:]:
        for name, x, y in zip(("acc", "drho", "de", "vsig"), out[0][:4], got[:4], strict=True):
            np.testing.assert_allclose(y, x, rtol=1e-9, atol=1e-10 * np.abs(x).max(),
                                       err_msg=name)  # fmt: skip
        # the symmetric loop counts each pair once, the full loop from both sides
        assert 2 * got[4].sum() == out[0][4].sum()


def test_pair_blocks_pack_each_pair_once():
    # the packed partners of a are its list entries b > a without boundary–boundary pairs,
    # in list order (a plain Python filter of the same list); the blocks tile 0..n and each
    # block's halo reaches its highest partner
    rng = np.random.default_rng(5)
    n, h = 500, 0.06
    pos = rng.uniform(0, 0.5, size=(n, 3))
    kind = np.where(rng.uniform(size=n) < 0.4, BOUNDARY, FLUID).astype(np.int8)
    grid = make_grid([0, 0, 0], [0.5, 0.5, 0.5], 2.2 * h, 3)
    ns = NeighbourSearch(grid, 2.2 * h, n)
    order = ns.sort_order(pos)
    pos, kind = np.ascontiguousarray(pos[order]), np.ascontiguousarray(kind[order])
    ns.rebuild(pos, kind)
    blocks = pair_blocks(ns.nbr, ns.count, kind)
    widest = 0
    for a in range(n):
        want = [b for b in ns.nbr[a, : ns.count[a]] if b > a and FLUID in (kind[a], kind[b])]
        got = blocks.pairs[blocks.pstart[a] : blocks.pstart[a + 1]]
        np.testing.assert_array_equal(got, want, err_msg=f"partners of particle {a}")
        widest = max(widest, len(want))
    assert blocks.widest == widest
    assert blocks.start[0] == 0 and blocks.start[-1] == n and (np.diff(blocks.start) > 0).all()
    for c in range(len(blocks.start) - 1):
        lo, hi = blocks.start[c], blocks.start[c + 1]
        far = max([hi - 1, *blocks.pairs[blocks.pstart[lo] : blocks.pstart[hi]]])
        assert blocks.top[c] == max(hi, far + 1), f"block {c}: halo top"
        assert blocks.offset[c + 1] - blocks.offset[c] == blocks.top[c] - hi


@pytest.mark.parametrize("n", [16000, 24000])  # n / reach 9 and 11
def test_pair_blocks_deal_equal_work_to_2_4_8_threads(n):
    # the parallel loop deals its K blocks in contiguous equal shares: K a multiple of 8, and
    # each share of 2, 4 or 8 threads carries 1/threads of the cost (partners + 1 a particle)
    # to within the cost of one particle a cut
    rng = np.random.default_rng(7)
    side = (n / 6000) ** (1 / 3) * 0.5
    pos = rng.uniform(0, side, size=(n, 3))
    kind = np.full(n, FLUID, dtype=np.int8)
    grid = make_grid([0, 0, 0], [side] * 3, 0.066, 3)
    ns = NeighbourSearch(grid, 0.066, n)
    order = ns.sort_order(pos)
    pos = np.ascontiguousarray(pos[order])
    ns.rebuild(pos, kind)
    blocks = pair_blocks(ns.nbr, ns.count, kind)
    k = len(blocks.start) - 1
    assert k >= 8 and k % 8 == 0, k
    cost = np.concatenate([[0], np.cumsum(np.diff(blocks.pstart) + 1)])
    worst = (np.diff(blocks.pstart) + 1).max()
    for threads in (2, 4, 8):
        cuts = blocks.start[:: k // threads]
        shares = np.diff(cost[cuts])
        assert np.abs(shares - cost[-1] / threads).max() <= k * worst, (threads, shares)
