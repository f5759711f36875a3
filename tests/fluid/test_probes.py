"""A probe's kernel is the fluid's W(·, h); its search radius only bounds the particles read;
the one-sided sum reads only the particles on its side of a plane.

References: W(r, h) = 0 for r >= 2h (compact support, `kernels`), so searching beyond 2h adds
only zero weights and must give the same pressure to round-off (were h taken from the radius,
a 3h search would give a different kernel and a 0.1-0.3 % different value); hydrostatics
ρ0 g (d − z) (+ a constant) on each side of a thin part; the plain NumPy sum of eq. (27).
"""

import numpy as np
import pytest

from fsi.fluid.equations import BOUNDARY, FLUID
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


def _two_liquids(step: float | None, dim: int = 2):
    """The liquid at rest at its start (each particle at ρ0 g (d − z), d = 0.1 m, Δ = 10 mm,
    h = 1.5 Δ) cut by a part 2Δ = 20 mm thick at x = 0.1 m (its two columns of particles made
    boundary particles, as a wet part's): thinner than 2h + Δ/2 = 35 mm, so the kernel support
    about a point on one face (x = 0.11 m) reaches the far face's first layer (x = 0.085 m,
    25 mm < 2h). The far side's (x < 0.09 m) particles carry ρ0 g (d − z) + ``step`` (their
    density from the inverse of eq. 6), or, ``step`` None, are no liquid (dry)."""
    s = FluidSolver(hydrostatic_scene(dim=dim, length=0.2, width=0.1, depth=0.1, spacing=0.01))
    x = s.pos[:, 0]
    fluid = s.kind == FLUID
    s.kind[fluid & (np.abs(x - 0.1) < 0.01)] = BOUNDARY
    far = (s.kind == FLUID) & (x < 0.09)
    if step is None:
        s.kind[far] = BOUNDARY
    else:
        p = s.rho0 * 9.81 * (0.1 - s.pos[far, 2]) + step
        s.rho[far] = s.rho0 * (1.0 + p / s.B) ** (1.0 / s.gamma)
    return s


def _faces(z, y=0.0):
    """Points on the two faces x = 0.1 ± 0.01 m at heights z, each with its one-sided plane:
    the mid-surface point and the normal towards the face (fsi.coupling.transfer)."""
    n = len(z)
    pts = np.zeros((2 * n, 3))
    pts[:, 0] = np.repeat([0.11, 0.09], n)
    pts[:, 1] = y
    pts[:, 2] = np.tile(z, 2)
    planes = np.zeros((2 * n, 6))
    planes[:, :3] = pts
    planes[:, 0] = 0.1
    planes[:n, 3], planes[n:, 3] = 1.0, -1.0
    return pts, planes


@pytest.mark.parametrize(("order", "mixed"), [(1, 0.03), (2, 0.003)])
def test_one_sided_average_reads_its_own_side(order, mixed):
    """On the two faces of the thin part of `_two_liquids` with 300 Pa more on the far side,
    the one-sided sums (order 2: the body-corrected average, exact for each side's hydrostatic
    particles; order 1: MLS, exact for a linear field) read each face's own side's hydrostatic
    pressure, ρ0 g (d − z) on the "+" face and that + 300 Pa on the other, to 1e-9 relative (the
    density's round trip through eq. 6), where the two-sided sums about the same points read
    the mixture, more than ``mixed`` of the step off towards the far side (measured: MLS 5.7 %,
    the average 0.55 %, the far layer at 25 mm = 1.67 h carrying a small weight)."""
    step = 300.0
    s = _two_liquids(step)
    z = np.array([0.02, 0.05, 0.08])
    pts, planes = _faces(z)
    exact = s.rho0 * 9.81 * (0.1 - pts[:, 2]) + np.repeat([0.0, step], len(z))
    one = s.sample_pressure(pts, order=order, planes=planes)
    np.testing.assert_allclose(one, exact, rtol=1e-9, err_msg="one-sided: its own side")
    off = (s.sample_pressure(pts, order=order) - exact) / step
    print("two-sided, off by (of the step)", off)
    assert np.all(off[: len(z)] > mixed), "+ face: the two-sided sum reads the far side"
    assert np.all(off[len(z) :] < -mixed), "− face: the two-sided sum reads the far side"


def test_one_sided_average_of_a_face_with_a_dry_far_side():
    """The same part with no liquid beyond the "−" face (a weir): the wet face's one-sided
    average reads ρ0 g (d − z) to 1e-12 (no density round trip), and the dry face reads 0,
    where the two-sided average about the dry face, normalised over the few particles of the
    far face's liquid within 2h (its first layer 25 mm off), reads their pressure in full, the
    wet face's ρ0 g (d − z)."""
    s = _two_liquids(None)
    z = np.array([0.02, 0.05, 0.08])
    pts, planes = _faces(z)
    wet = s.rho0 * 9.81 * (0.1 - z)
    p = s.sample_pressure(pts, order=2, planes=planes)
    np.testing.assert_allclose(p[:3], wet, rtol=1e-12)
    assert np.all(p[3:] == 0.0), "the dry face's own side holds no liquid"
    np.testing.assert_allclose(s.sample_pressure(pts, order=2)[3:], wet, rtol=1e-12)


def test_one_sided_sums_against_a_plain_reference():
    """The 3D liquid of `_two_liquids` after 10 steps (particles off the lattice), 60 random
    points each with a random plane through a point within h of it: the kernel's one-sided
    Shepard and body-corrected averages (orders 0 and 2) equal the NumPy sum over every fluid
    particle with (r_b − m)·n ≥ 0 within 2h, Σ W V P̃ / Σ W V, to 1e-12 relative; a zero normal
    cuts nothing (bitwise the uncut sum, which is the kernel without planes)."""
    from fsi.fluid.eos import fluid_pressures
    from fsi.fluid.kernels import kernel_w_array

    s = _two_liquids(300.0, dim=3)
    for _ in range(10):
        s.step()
    rng = np.random.default_rng(7)
    pts = rng.uniform([0.02, 0.02, 0.0], [0.18, 0.08, 0.1], (60, 3))
    normal = rng.normal(size=(60, 3))
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    planes = np.hstack([pts + rng.uniform(-s.h, s.h, (60, 3)), normal])
    p = np.empty_like(s.rho)
    fluid_pressures(s.rho, s.kind, s.rho0, s.B, s.gamma, p)
    fl = s.kind == FLUID
    r, vol, pf = s.pos[fl], (s.mass / s.rho)[fl], p[fl]
    body = s._body(s.time)
    for order in (0, 2):
        got = s.sample_pressure(pts, order=order, planes=planes)
        ref = np.empty(len(pts))
        for k, q in enumerate(pts):
            d = np.linalg.norm(q - r, axis=1)
            keep = (d < s.radius) & ((r - planes[k, :3]) @ planes[k, 3:] >= 0.0)
            w = kernel_w_array(s.kernel.id, d[keep], s.h, 3) * vol[keep]
            val = pf[keep] + (s.rho0 * (q - r[keep]) @ body if order == 2 else 0.0)
            ref[k] = np.sum(w * val) / np.sum(w) if w.sum() > 0 else 0.0
        assert np.count_nonzero(ref) > 40, "most points must be wet"
        np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-9, err_msg=f"order {order}")
        uncut = np.hstack([planes[:, :3], np.zeros((60, 3))])
        assert np.array_equal(
            s.sample_pressure(pts, order=order, planes=uncut), s.sample_pressure(pts, order=order)
        ), "a zero normal must cut nothing"


def test_colour_column_in_ranges_equals_one_range_and_a_plain_sum():
    """The gauge's colour function c(z_k) = Σ_b V_b W(|(x, y, z_k) − r_b|) of the 3D liquid
    after 10 steps (off the lattice) on 5 vertical lines: summed in the ranges of samples that
    `surface_elevation` deals to the threads it is bitwise the sum over the whole column in one
    range (the same particles in the same order), and both equal the plain NumPy sum over every
    fluid particle within 2h, to 1e-12 relative (eq. 27's sum with unit values)."""
    from fsi.fluid.kernels import kernel_w_array
    from fsi.fluid.probes import Sources, colour_column

    s = _two_liquids(0.0, dim=3)
    for _ in range(10):
        s.step()
    dzs = 0.25 * s.lattice.dz
    ns = int(s.ztop / dzs) + 2
    assert ns > 50, "the column must span several ranges"
    src = Sources(s.pos, s.mass / s.rho, s.kind)
    st, cells = s._stencil(s.radius), s.search.cells
    fl = s.kind == FLUID
    r, vol = s.pos[fl], (s.mass / s.rho)[fl]
    z = np.arange(ns) * dzs
    for x, y in ((0.05, 0.05), (0.11, 0.03), (0.0, 0.0), (0.19, 0.09), (0.15, 0.051)):
        whole = np.zeros(ns)
        colour_column(x, y, dzs, src, st, cells, whole, 0, ns)
        parts = np.zeros(ns)
        for k0 in range(0, ns, 7):  # ranges of another width than the solver's
            colour_column(x, y, dzs, src, st, cells, parts, k0, min(ns, k0 + 7))
        assert parts.tobytes() == whole.tobytes(), f"ranges differ from one range at {x, y}"
        q = np.stack([np.full(ns, x), np.full(ns, y), z], axis=1)
        d = np.linalg.norm(q[:, None, :] - r[None, :, :], axis=2)
        w = kernel_w_array(s.kernel.id, d.ravel(), s.h, 3).reshape(d.shape)
        w[d >= s.radius] = 0.0
        ref = w @ vol
        assert ref.max() > 0.2, "the line must cross the liquid (a corner: a quarter support)"
        np.testing.assert_allclose(whole, ref, rtol=1e-12, atol=1e-12 * ref.max())
