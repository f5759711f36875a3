"""mDBC (`fsi.fluid.mdbc`) and particle shifting (`fsi.fluid.shifting`).

References: the geometry of the ghost nodes (a mirror image across the wall face must land in
the fluid region at the same distance); hydrostatics p = ρ0 g (H − z), both for the wall
densities set from a hydrostatic fluid and for the wall particles of a still tank run; Fick's
law moves a displaced particle back towards the vacancy it left (Lind et al. 2012).
"""

import numpy as np
import pytest

from fsi.fluid import eos
from fsi.fluid.boundaries import tank_boundary
from fsi.fluid.mdbc import interface_geometry
from fsi.fluid.particles import make_lattice
from fsi.fluid.solver import FluidSolver
from fsi.scene.cases import hydrostatic_scene


def test_ghost_nodes_mirror_into_the_fluid():
    lat = make_lattice(0.2, 0.0, 0.1, 0.01, 2)
    bpos, _ = tank_boundary(lat, 0.2, 0.0, 0.15, 3)
    n, d = interface_geometry(bpos, 0.2, 0.0, 2)
    ghost = bpos + 2 * d[:, None] * n
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)
    assert (ghost[:, 0] > 0).all() and (ghost[:, 0] < 0.2).all() and (ghost[:, 2] > 0).all()
    # distance from the ghost to the wall face equals that of the particle
    face = bpos + d[:, None] * n
    assert np.allclose(np.linalg.norm(ghost - face, axis=1), d)
    corner = np.isclose(bpos[:, 0], -0.005) & np.isclose(bpos[:, 2], -0.005)
    assert np.allclose(n[corner], [[2**-0.5, 0, 2**-0.5]]), "a corner's ghost is its mirror image"
    first = np.isclose(bpos[:, 0], -0.005) & (bpos[:, 2] > 0)
    assert np.allclose(n[first], [1, 0, 0]) and np.allclose(d[first], 0.005)


@pytest.mark.slow
def test_wall_density_is_hydrostatic_below_still_water():
    # fluid at the hydrostatic density of the initial state, P = ρ0 g (H − z) in eq. (6); the
    # wall particles must get the density of their own depth. The ghost value is first-order
    # exact; carrying the pressure over 2d with ∇P = ρ_g g instead of ρ0 g adds
    # (ρ_g − ρ0) g 2d / c0² (0.02 kg/m3 for the deepest layer), the bound used below
    s = FluidSolver(hydrostatic_scene(dim=2, spacing=0.01, wall="mdbc", kernel="wendland",
                                      boundary_layers=3), warmup=False)  # fmt: skip
    H = 0.2
    f = s.kind == 0
    s.rho[f] = eos.hydrostatic_density(H - s.pos[f, 2], s.rho0, s.g, s.B)
    s._wall_density()
    ghost = s.pos + 2 * s.wdist[:, None] * s.wnormal
    deep = (s.kind == 1) & (ghost[:, 2] < H - 2 * s.h - 0.01)  # support below the surface
    assert deep.sum() > 40
    exact = eos.hydrostatic_density(H - s.pos[deep, 2], s.rho0, s.g, s.B)
    dist = s.wdist[deep]
    ghost_rho = eos.hydrostatic_density(H - ghost[deep, 2], s.rho0, s.g, s.B)
    bound = (ghost_rho - s.rho0) * s.g * 2 * dist / s.c0**2 * 1.1 + 1e-4
    err = np.abs(s.rho[deep] - exact)
    assert (err < bound).all(), f"wall density off hydrostatics by {err.max():.3e} kg/m3"


def wall_pressure(wall, delta):
    sc = hydrostatic_scene(dim=2, spacing=0.01, duration=1.0, kernel="wendland", wall=wall,
                           density_diffusion=delta, boundary_layers=3)  # fmt: skip
    s = FluidSolver(sc)
    H, rg = sc.tank.fill_depth, 1000.0 * 9.81
    errs = []
    while s.time < 1.0:
        s.step()
        if s.n_steps % 20 == 0 and s.time > 0.5:
            p = s.pressure()
            b = (s.kind == 1) & (s.side == 1) & (s.pos[:, 0] > -0.01) & (s.pos[:, 2] < H - 0.03)
            errs.append((p[b] - rg * (H - s.pos[b, 2])) / (rg * H))
    e = np.array(errs)
    return e.mean(), e.std()


@pytest.mark.slow
def test_hydrostatic_wall_pressure_dbc_and_mdbc():
    # p at the first layer of the left wall against ρ0 g (H − z): bias and noise within 2 % of
    # ρ0 g H (measured about 0.5 % for both)
    for wall in ("dbc", "mdbc"):
        bias, noise = wall_pressure(wall, 0.0)
        print(f"\n{wall}: wall pressure bias {bias:+.3%}, noise {noise:.3%} of rho g H")
        assert abs(bias) < 0.02 and noise < 0.02, wall


def test_shifting_moves_a_displaced_particle_back():
    from fsi.fluid.shifting import shift

    s = FluidSolver(hydrostatic_scene(dim=2, spacing=0.01, kernel="wendland"),
                    warmup=False)  # fmt: skip
    f = np.flatnonzero(s.kind == 0)
    a = f[np.argmin(np.abs(s.pos[f, 0] - 0.105) + np.abs(s.pos[f, 2] - 0.055))]
    step = np.array([0.001, 0.0, 0.0005])
    s.pos[a] += step
    s.vel[:] = 0.0
    s.vel[f, 0] = 0.1
    moved = s.pid[a]
    s._resort()
    out = np.empty_like(s.pos)
    shift(s.pos, s.vel, s.mass, s.rho, s.kind, s.search.nbr, s.search.count, s.h, s.kernel.id,
          2, 2.0, 1e-4, 0.9, out)  # fmt: skip
    b = s._slots([moved])[0]
    assert out[b] @ step < 0, "the shift must point back towards the vacancy"
    assert np.allclose(out[s.kind != 0], 0.0)
    top = (s.kind == 0) & (s.pos[:, 2] > 0.2 - 0.01)
    assert np.allclose(out[top], 0.0), "the surface layer is not shifted"


def test_mdbc_needs_layers_covering_the_support():
    from fsi.scene import SceneError

    with pytest.raises(SceneError, match="boundary_layers.*at least ceil"):
        hydrostatic_scene(dim=2, spacing=0.01, wall="mdbc", h_ratio=2.0, boundary_layers=3)


def test_set_wall_motion_takes_new_normals():
    s = FluidSolver(hydrostatic_scene(dim=2, spacing=0.02, wall="mdbc", kernel="wendland",
                                      boundary_layers=3), warmup=False)  # fmt: skip
    ids = s.wall_particles("x+")
    pos, vel = s.wall_positions(ids)
    tilt = np.tile([-2.0, 0.0, 0.2], (len(ids), 1))  # not unit length: normalised on the way in
    s.set_wall_motion(ids, pos, vel, normals=tilt)
    got = s.wnormal[s._slots(ids)]
    assert np.allclose(got, tilt / np.linalg.norm(tilt[0]))
    with pytest.raises(ValueError, match="normals"):
        s.set_wall_motion(ids, pos, vel, normals=tilt[:-1])


def test_layers_needed_cover_the_support():
    from fsi.fluid.boundaries import layers_needed

    for hr in (1.2, 1.5, 2.0, 2.5):
        k = layers_needed("dbc", hr)  # layer k is k dx from the first fluid column
        assert k < 2 * hr <= k + 1, f"h = {hr} dx: {k} layers"
        assert layers_needed("mdbc", hr) == k + 1
