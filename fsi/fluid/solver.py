"""`FluidSolver`: the weakly-compressible SPH time loop of a liquid in a tank.

One step (all particle work in Numba, see the modules named):

1. (every ``reinit_interval`` steps) density re-initialisation, MLS or Shepard  — `reinit`
2. pressures from the Tait equation (6)                                         — `eos`
3. rates at t^n: continuity (5), momentum (4), viscosity, δ-SPH, energy (11)   — `equations`
   (the "symplectic" integrator skips this and reuses the rates of step 5 before)
4. Δt = CFL·min(Δt_f, Δt_cv), eq. (12); predictor to t^{n+½}                   — `integrators`
5. rates at t^{n+½}; corrector to t^{n+1}
6. particles re-sorted by cell, neighbour list rebuilt for the next step       — `neighbours`

Gravity is (0, 0, −g); a base excitation a_g(t) = (a_x, a_y, a_z)(t), any of its horizontal and
vertical components, enters as the body force −a_g(t) in the tank frame. The arrays are
structure-of-arrays, sorted by cell after every step; ``pid`` keeps each particle's stable id
(fluid ids first, then boundary ids), which is what
`wall_particles` returns and `set_wall_motion` takes.
"""

from __future__ import annotations

import copy
import math
import time

import numba
import numpy as np

from . import eos, packing, scales, wet_parts
from .boundaries import SIDES, place
from .equations import (
    BOUNDARY,
    FLUID,
    VISCOSITY,
    boundary_forces,
    compute_rates_sym,
    has_wall_terms,
    make_scheme,
    pair_blocks,
    rate_buffer,
    rate_rows,
    wall_pairs,
    wall_rates,
    wall_reach,
)
from .geometry import Wall, clear_of, obstacle_shape, tank_shape
from .integrators import INTEGRATORS, SYMPLECTIC, corrector, predictor, time_step
from .kernels import SUPPORT, get_kernel, kernel_w_array
from .mdbc import Faces, ghost_density
from .neighbours import NeighbourSearch, gathered, make_grid, max_displacement
from .probes import Sources, Stencil, interpolate, surface_elevation
from .reinit import REINIT, mls_density, shepard_density
from .shifting import shift

_ARRAYS = ("pos", "vel", "rho", "ene", "mass", "kind", "side", "pid", "wnormal", "wdist")
_RATES = ("acc", "drho", "de", "vsig")  # the last evaluation's rates (the symplectic step's)


class FluidSolver:
    """SPH model of the liquid in a rigid (or externally moved) tank, built from a `Scene`.

    Keyword options beyond the scene (for studies and tests):
      ddt_hydrostatic: hydrostatic correction of the δ-SPH term (see `equations`), default True
      probe_order: 1 = MLS-corrected pressure probe (default), 0 = plain Shepard
      skin: Verlet skin of the neighbour list as a fraction of 2h (0.1; 0 = rebuild every step)

    The solver runs on whatever Numba thread count the caller set (``fsi.threads``: the
    driver's policy); its results are bitwise the same on any.
    """

    def __init__(
        self,
        scene,
        *,
        ddt_hydrostatic: bool = True,
        probe_order: int = 1,
        skin: float = 0.1,
        warmup: bool = True,
    ):
        if not scene.has_fluid:
            raise ValueError("FluidSolver needs a scene with [tank] and [fluid]")
        self.scene = scene
        tank, fluid, num = scene.tank, scene.fluid, scene.fluid.numerics
        column_length = tank.column_length  # None: the liquid spans the tank (no dry bed)
        self.dim = dim = int(scene.dimension)

        dx = num.spacing
        self.rho0 = fluid.density
        self.g = fluid.gravity
        # h, c0 and B as the scene derived them once (`fsi.fluid.scales`, `scene.derived`)
        d = scene.derived
        self.h, self.c0, self.B = d.h, d.c0, d.B
        depth = tank.fill_depth
        self.gamma = scales.GAMMA
        self.tait = eos.Tait(self.rho0, self.B, self.gamma)
        self.kernel = get_kernel(num.kernel)
        if num.viscosity not in VISCOSITY:
            raise ValueError(f"unknown viscosity {num.viscosity!r}; choose from {list(VISCOSITY)}")
        self.visc = VISCOSITY[num.viscosity]
        self.reinit = REINIT[num.reinit]
        self.reinit_interval = int(num.reinit_interval)
        self.cfl = num.cfl
        if num.integrator not in INTEGRATORS:
            raise ValueError(
                f"unknown integrator {num.integrator!r}; choose from {list(INTEGRATORS)}"
            )
        self.integrator = INTEGRATORS[num.integrator]
        self._have_rates = False  # acc, drho, de, vsig hold the last half step's rates
        self.n_evaluations = 0  # evaluations of the pair loop so far
        self.energy = bool(num.energy)
        self.packing = bool(num.packing)
        self.probe_order = probe_order
        self.par = make_scheme(
            h=self.h, rho0=self.rho0, b=self.B, gamma=self.gamma, c0=self.c0, alpha=num.alpha,
            beta=num.beta_visc, nu=fluid.viscosity, delta=num.density_diffusion, g=self.g,
            hydrostatic=1.0 if ddt_hydrostatic else 0.0, wall_visc=num.wall_viscosity,
            wall_alpha=num.wall_alpha, wall_rep=num.wall_repulsion * self.c0**2,
            wall_r0=wall_reach(dx, dim), kernel=self.kernel.id, dim=dim, visc=self.visc,
            energy=self.energy,
        )  # fmt: skip
        self.wall_terms = has_wall_terms(self.par)  # the wall α or the repulsion (`wall_rates`)

        # --- particles: fluid lattice in hydrostatic equilibrium, boundary layers on the
        # container's walls and in the obstacles (`geometry`)
        self.shape = shape = tank_shape(tank, dim, dx, self.kernel.id, num.h_ratio)
        self.obstacles = [obstacle_shape(o, dim, dx) for o in scene.obstacles]
        # the parts wet on both faces: plates whose particles follow a structure (`wet_parts`)
        plates = wet_parts.shapes(scene)
        self.wet_codes = wet_parts.codes(scene)
        self.obstacles += plates
        lat = shape.lattice(dx, depth)
        self.lattice = lat
        eta = shape.surface(tank.initial_surface, depth, tank.initial_amplitude)
        fpos, fvol = shape.fluid(lat, eta, column_length)
        clear = clear_of(self.obstacles, fpos, 0.5 * min(lat.dx, lat.dz))
        cleared = fpos[~clear]  # the lattice's points the solids took
        fpos, fvol = fpos[clear], fvol[clear]
        layers = num.boundary_layers
        wall_tank = shape.surface_particles(lat, layers)
        solids = (
            [wall_tank]
            + [o.surface_particles(lat, layers) for o in self.obstacles[: len(scene.obstacles)]]
            + wet_parts.particles(plates, lat)
        )
        wall = Wall.join(solids)
        # the liquid against solids off its lattice packed evenly (`packing`)
        shaped = fpos, fvol
        fpos, fvol, self.n_packed = self._pack(fpos, fvol, eta, solids, lat, cleared)
        bpos, bside = wall.pos, wall.side
        nf, nb = len(fpos), len(bpos)
        self.n_fluid, self.n_boundary = nf, nb
        pos = np.concatenate([fpos, bpos])
        depth_f = eta(fpos[:, 0], fpos[:, 1]) - fpos[:, 2]
        # walls beside / below the liquid carry its hydrostatic head; a dry bed (dam break) none
        level = shape.bounds()[0][2] + depth  # the still surface (a mesh's base is its lowest z)
        wet = np.ones(nb, dtype=bool) if column_length is None else bpos[:, 0] <= column_length
        depth_b = np.where(wet, level - bpos[:, 2], 0.0)
        rho = np.concatenate(
            [
                eos.hydrostatic_density(depth_f, self.rho0, self.g, self.B, self.gamma),
                eos.hydrostatic_density(depth_b, self.rho0, self.g, self.B, self.gamma),
            ]
        )
        # m = ρ V with V the lattice volume (not ρ0 V): with it the symmetric pressure term of
        # (4) balances the hydrostatic gradient dP/dz = −ρ g exactly to first order, whereas
        # ρ0 V leaves a deficit 2P/(ρ c0²) of g (2 % at the bottom) and the fluid settles.
        self.mass = rho * np.concatenate([fvol, wall.vol])
        # the wall offset is density bookkeeping only (taken after the masses are set)
        rho[nf:] -= self._wall_deficit(lat, *shaped, bpos, bside, tank, column_length is None)
        n_tank = len(wall_tank.pos)
        walls = [SIDES[w.side] for w in scene.walls if w.side in SIDES]  # deformable sides
        bside = wet_parts.claim_shadows(plates, shape, bpos, bside, n_tank, layers * lat.dx, walls)
        self.pos = np.ascontiguousarray(pos)
        self.vel = np.zeros_like(self.pos)
        self.rho = rho
        self.ene = np.zeros(nf + nb)
        self.kind = np.concatenate([np.full(nf, FLUID), np.full(nb, BOUNDARY)]).astype(np.int8)
        self.side = np.concatenate([np.full(nf, -1, dtype=np.int8), bside])
        self.pid = np.arange(nf + nb, dtype=np.int64)
        # wall treatment: DBC, or mDBC with each boundary particle's interface normal and
        # distance (its ghost node x_b + 2 d n, `mdbc`); zero for the fluid particles
        self.mdbc = num.wall == "mdbc"
        self.wnormal = np.concatenate([np.zeros((nf, 3)), wall.normal])
        self.wdist = np.concatenate([np.zeros(nf), wall.dist])
        self.n_mdbc_fallback = 0
        self.shifting = float(num.shifting)  # A of D = A h |v| Δt; 0 = no particle shifting
        n = nf + nb
        self.p = np.empty(n)
        self.acc = np.zeros((n, 3))
        self.drho = np.zeros(n)
        self.de = np.zeros(n)
        self.vsig = np.zeros(n)
        self._blocks = None  # the pair loop's fixed blocks (`pair_blocks`), from the list
        self._buf = np.empty((0, 0))  # and its accumulator (`rate_buffer`), grown when short
        self._wall_pairs = None  # the list's fluid–boundary pairs (`wall_pairs`), with them
        self.pos0 = np.empty_like(self.pos)
        self.vel0 = np.empty_like(self.vel)
        self.rho_n = np.empty(n)
        self.ene_n = np.empty(n)
        self.rho_tmp = np.empty(n)

        # --- cell grid over the tank and its walls (particles outside are clamped in)
        lay = (num.boundary_layers + 1) * max(lat.dx, lat.dz)
        blo, bhi = shape.bounds()
        top = blo[2] + max(tank.height, depth + tank.initial_amplitude) + 2 * self.h
        lo = blo - lay
        hi = np.array([bhi[0] + lay, bhi[1] + lay, top])
        self.radius = SUPPORT * self.h
        self.skin = skin * self.radius  # Verlet skin of the neighbour list
        self.grid = make_grid(lo, hi, self.radius + self.skin, dim)
        self.search = NeighbourSearch(self.grid, self.radius + self.skin, n, cap=self._cap_guess())
        self.npair = np.zeros(n, dtype=np.int64)
        self.pos_sorted = np.empty_like(self.pos)
        self._moved_of = None  # the positions `_moved` measured last (None: none), and by
        self._moved_by = 0.0  # how far they had moved since the sort
        self.n_rebuilds = 0
        self.n_reinits = 0
        self.ztop = top

        self.time = 0.0
        self.n_steps = 0
        self.n_reinit_fallback = 0
        self.interactions = 0
        self.run_time_s = 0.0
        self.last_dt = 0.0
        self.last_dt_allowed = math.inf  # eq. (12) at the last step, before any landing cut
        self.min_dt = math.inf
        self.compile_time_s = 0.0
        exc = scene.excitation
        self._exc = exc if exc is not None and exc.kind != "none" else None
        if self._exc is not None and dim == 2 and "y" in exc.axes:
            raise ValueError("a 2D tank (x-z plane) can only be excited along x and z")
        # a force or moment probe reads the liquid's load on the rigid tank; on a deformable
        # wall the coupling gives the structure's side of it (driver.CoupledModel)
        loads = ("force", "moment") if not scene.walls else ("moment",)
        self._probes = [p for p in scene.probes if p.kind in ("elevation", "pressure", *loads)]
        self._stale = True
        self._resort()
        if warmup:
            self._warm_up()

    # ------------------------------------------------------------------ internals
    def _pack(self, fpos, fvol, eta, solids, lat, cleared):
        """(positions, volumes, the number moved) of the liquid relaxed against the obstacles,
        wet parts and container faces off its lattice (`packing.off_lattice`; ``solids`` the
        tank's particles, then each obstacle's and each wet part's); as it is where
        ``packing`` is off."""
        turn = [packing.off_lattice(o) for o in self.obstacles]
        tank_turned = packing.off_lattice(self.shape)  # a meshed container's turned faces
        if not self.packing or not (any(turn) or tank_turned):
            return fpos, fvol, 0
        support = SUPPORT * self.h
        near = np.zeros(len(fpos), dtype=bool)
        for o, t in zip(self.obstacles, turn, strict=True):
            if t:
                near |= o.signed_distance(fpos, support) < support
        half = 0.5 * min(lat.dx, lat.dz)
        for o, t in zip(self.obstacles, turn, strict=True):
            if t:  # a solid's share of its gap
                back = packing.taken_back(o, cleared, eta, lat)
                others = [b for b in self.obstacles if b is not o]
                back = back[clear_of(others, back, half)]
                back = back[-self.shape.signed_distance(back, 2.0 * half) >= half * (1 - 1e-6)]
                fpos = np.concatenate([fpos, back])
                fvol = np.concatenate([fvol, np.full(len(back), lat.volume)])
                near = np.concatenate([near, np.ones(len(back), dtype=bool)])
        level = None
        if tank_turned:
            # the liquid's share of the gap along a meshed container's turned faces, which
            # `fluid` left out (`MeshTank.gap_points`); the liquid beside those faces relaxed
            # up to its (flat) surface, within 2h of it in the horizontal plane
            gap_pts = self.shape.gap_points(lat, eta)
            gap_pts = gap_pts[clear_of(self.obstacles, gap_pts, half)]
            fpos = np.concatenate([fpos, gap_pts])
            fvol = np.concatenate([fvol, np.full(len(gap_pts), lat.volume)])
            near = np.concatenate([near, np.zeros(len(gap_pts), dtype=bool)])
            level = self.shape.turned_distance(fpos, support) < support
            near |= level
        gap = min(lat.dx, lat.dz)  # twice the clearance that `packing.relax` asks for

        def clearance(points):  # to the nearest solid (the tank's walls and every body)
            return np.min(
                [-self.shape.signed_distance(points, gap)]
                + [o.signed_distance(points, gap) for o in self.obstacles],
                axis=0,
            )

        depth = eta(fpos[:, 0], fpos[:, 1]) - fpos[:, 2]
        bpos = np.concatenate([w.pos for w in solids])
        bvol = np.concatenate([w.vol for w in solids])
        bdepth = eta(bpos[:, 0], bpos[:, 1]) - bpos[:, 2]
        return packing.relax(
            fpos, fvol, depth, bpos, bvol, bdepth, near, clearance, lat, self.kernel.id,
            self.h, self.dim, level,
        )  # fmt: skip

    def _wall_deficit(self, lat, fpos, fvol, bpos, bside, tank, full_tank) -> np.ndarray:
        """Density offset of the side-wall particles near and above the free surface.

        A boundary particle's continuity equation integrates the change of its fluid kernel sum
        S = Σ_fluid m W, so a wall particle above the surface, started at ρ0, would be
        compressed by the liquid rising past it (S grows from ~0) and block the run-up. Starting
        it at ρ_hydro − (S_full − S), with S_full the sum of a tank full to the brim, makes it
        reach its hydrostatic density exactly when the liquid covers it. S is that of the
        liquid as the shape made it (``fpos``, ``fvol``), before it was packed (`_pack`): S_full
        − S is then the liquid above the surface alone, whereas below it the packed liquid
        stays as it starts, when the full tank's lattice is not packed."""
        from scipy.spatial import cKDTree

        walls = bside != SIDES["bottom"]  # side walls and obstacles
        if not full_tank or not walls.any():
            return np.zeros(len(bpos))
        top = self.shape.bounds()[0][2] + tank.height + 2 * self.h
        full, vfull = self.shape.fluid(lat, lambda x, y: np.full(np.shape(x), top))
        clear = clear_of(self.obstacles, full, 0.5 * min(lat.dx, lat.dz))
        full, vfull = full[clear], vfull[clear]
        radius = SUPPORT * self.h

        def ksum(src, vol, dst):  # Σ_src V W(|dst − src|) at each dst point
            m = cKDTree(dst).sparse_distance_matrix(cKDTree(src), radius, output_type="coo_matrix")
            w = kernel_w_array(self.kernel.id, np.ascontiguousarray(m.data), self.h, self.dim)
            return self.rho0 * np.bincount(m.row, weights=w * vol[m.col], minlength=len(dst))

        d = np.zeros(len(bpos))
        base = self.shape.bounds()[0][2]
        near = walls & (bpos[:, 2] > base + tank.fill_depth - radius - tank.initial_amplitude)
        pts = bpos[near]
        d[near] = ksum(full, vfull, pts) - ksum(fpos, fvol, pts)
        return d

    def _cap_guess(self) -> int:
        r = (self.radius + self.skin) / self.lattice.dx
        lattice_count = math.pi * r * r if self.dim == 2 else 4.0 / 3.0 * math.pi * r**3
        return int(1.5 * lattice_count) + 16

    def _resort(self) -> None:
        """Sort all particle arrays by cell and rebuild the neighbour list."""
        order = self.search.sort_order(self.pos)
        for name in _ARRAYS + _RATES:
            setattr(self, name, gathered(getattr(self, name), order))
        self.search.rebuild(self.pos, self.kind)
        self.pos_sorted[:] = self.pos
        self._positions_changed()
        self.n_rebuilds += 1
        self._stale = False
        self._slot = None
        self._blocks = None

    def _moved(self) -> float:
        """How far any particle has moved since the last sort (bounds the cell-list error).

        Measured once for each set of positions: a step's last check, the probes after it and
        the next step's first check read the same positions, and each measure read all of them
        (4 a step: 0.27 ms of the flowing 3D bench's 25 ms a step on one thread). The solver
        forgets the measure wherever it moves particles in place (`_positions_changed`); a
        new ``pos`` array (`restore_state`, the guard's last good state) and a solver marked
        stale (particles moved from outside) are measured anew."""
        if self._stale or self._moved_of is not self.pos:
            self._moved_by = max_displacement(self.pos, self.pos_sorted)
            self._moved_of = self.pos
        return self._moved_by

    def _positions_changed(self) -> None:
        """``pos`` or ``pos_sorted`` changed in place: `_moved` measures again."""
        self._moved_of = None

    def _reach(self, radius: float) -> float:
        return radius + self._moved()

    def _body(self, t: float) -> np.ndarray:
        body = np.array([0.0, 0.0, -self.g])
        if self._exc is not None:
            body -= self._exc.acceleration_vector(t)
        return body

    def _wall_density(self) -> None:
        """mDBC: every boundary particle's density from its ghost node (`mdbc.ghost_density`)."""
        self.n_mdbc_fallback += ghost_density(
            self.rho, self.mass, self.pos, self.kind, Faces(self.wnormal, self.wdist),
            self._stencil(self.radius), self.search.cells, self.tait, self._body(self.time),
        )  # fmt: skip

    def _stencil(self, radius: float) -> Stencil:
        """The kernel sum over the particles within ``radius`` (`probes.Stencil`)."""
        return Stencil(self.h, radius, self._reach(radius), self.kernel.id, self.dim)

    def _rates(self) -> None:
        if self.mdbc:
            self._wall_density()
        eos.pressures(self.rho, self.kind, self.rho0, self.B, self.gamma, self.p)
        self.n_evaluations += 1
        blocks, buf = self._pair_blocks()
        compute_rates_sym(
            self.pos, self.vel, self.rho, self.p, self.mass, self.kind, self.par, blocks, buf,
            self.acc, self.drho, self.de, self.vsig, self.npair,
        )  # fmt: skip
        if self.wall_terms:
            wall_rates(self.pos, self.vel, self.rho, self.mass, self._wall_pairs, self.par,
                       self.acc, self.de)  # fmt: skip
        if self.mdbc:  # the wall densities are set from the ghosts, not integrated
            self.drho[self.kind != FLUID] = 0.0

    def _pair_blocks(self):
        """(blocks, accumulator) of the symmetric pair loop: the fixed blocks of the current
        neighbour list (made again after each rebuild) and a buffer large enough for them;
        with them the list's fluid–boundary pairs when the scheme has wall terms."""
        if self._blocks is None:
            s = self.search
            self._blocks = pair_blocks(s.nbr, s.count, self.kind)
            if self.wall_terms:
                self._wall_pairs = wall_pairs(s.nbr, s.count, self.kind)
            if self._buf.shape[0] < rate_rows(self._blocks, self.pos.shape[0]):
                self._buf = rate_buffer(self._blocks, self.pos.shape[0], spare=0.25)
        return self._blocks, self._buf

    def _shift(self, dt: float) -> None:
        """Particle shifting after the corrector (`shifting`), into the predictor's scratch."""
        s = self.search
        shift(
            self.pos, self.vel, self.mass, self.rho, self.kind, s.nbr, s.count, self.h,
            self.kernel.id, self.dim, self.shifting, dt, 0.9, self.pos0,
        )  # fmt: skip
        self.pos += self.pos0
        self._positions_changed()

    def _reinitialise(self) -> None:
        s = self.search
        args = (self.pos, self.rho, self.mass, self.kind, s.nbr, s.count, self.h)
        args = (*args, self.kernel.id, self.dim, self.rho_tmp)
        if self.reinit == REINIT["mls"]:
            self.n_reinit_fallback += int(mls_density(*args))
        else:
            shepard_density(*args)
        self.rho[:] = self.rho_tmp
        self.n_reinits += 1

    def _warm_up(self) -> None:
        """Compile (or load from the cache) every kernel on the real data; time it apart."""
        state = self.save_state()
        t0 = time.perf_counter()
        self._step_impl(reinit=True)
        self.sample_pressure(self.pos[:1], self.radius)
        self._surface(np.zeros((1, 2)))
        t1 = time.perf_counter()
        self.restore_state(state)
        self._step_impl(reinit=True)
        t2 = time.perf_counter()
        self.restore_state(state)
        self.compile_time_s = max((t1 - t0) - (t2 - t1), 0.0)

    def _step_impl(self, reinit: bool, dt_max: float = math.inf, land: bool = False) -> float:
        if self._stale or self._moved() > 0.5 * self.skin:  # e.g. walls moved by the coupling
            self._resort()
        if reinit and self.reinit:
            self._reinitialise()
        if not (self.integrator == SYMPLECTIC and self._have_rates):
            self._rates()
        body = self._body(self.time)
        dt = time_step(
            self.acc, self.vsig, self.kind, self.rho, self.h, self.c0, self.rho0, self.gamma,
            body, self.cfl,
        )  # fmt: skip
        self.last_dt_allowed = dt
        if land and dt < dt_max:  # the time left in equal shares: no sliver of a last step
            dt = dt_max / math.ceil(dt_max / dt)
        dt = min(dt, dt_max)
        state = (self.pos, self.vel, self.rho, self.ene, self.pos0, self.vel0, self.rho_n)
        state = (*state, self.ene_n, self.acc, self.drho, self.de, self.kind)
        predictor(*state, body, dt, self.rho0)
        self._positions_changed()
        self._rates()
        self._have_rates = True
        corrector(*state, self._body(self.time + 0.5 * dt), dt, self.rho0)
        self._positions_changed()
        if self.shifting > 0.0:
            self._shift(dt)
        if self.skin <= 0.0 or self._moved() > 0.5 * self.skin:
            self._resort()
        return dt

    # ------------------------------------------------------------------ the runner's interface
    def step(self, dt_max: float = math.inf, land: bool = False) -> float:
        """One step of Δt = min(eq. (12), ``dt_max``) by the scene's integrator; returns the Δt used
        (eq. (12)'s own value is ``last_dt_allowed``). With ``land``, ``dt_max`` is the time
        left to an instant the run must land on (a coupling step): the step is then
        dt_max / ceil(dt_max / Δt12), one of equal shares of what is left, so the last step
        before that instant is never a sliver (which the guard would take for a collapse)."""
        t0 = time.perf_counter()
        reinit = self.n_steps > 0 and self.n_steps % self.reinit_interval == 0
        evals = self.n_evaluations
        dt = self._step_impl(reinit, dt_max, land)
        pairs = 2 * int(self.npair.sum())  # pairs (r < 2h) per rate evaluation, both sides
        self.run_time_s += time.perf_counter() - t0
        self.interactions += (self.n_evaluations - evals) * pairs
        self.time += dt
        self.n_steps += 1
        self.last_dt = dt
        self.min_dt = min(self.min_dt, dt)
        return dt

    def advance(self, t_end: float, before_step=None, callback=None) -> int:
        """Step until ``time == t_end`` exactly, in steps of eq. (12) shortened to equal shares
        of the time left (`step` with ``land``), so as neither to overshoot nor to end on a
        sliver.

        ``before_step(solver)`` runs before every step (the coupling moves the wall particles
        there), ``callback(solver)`` after it. Returns the number of steps taken."""
        n = 0
        tol = 1e-12 * max(1.0, abs(t_end))
        while self.time < t_end - tol:
            if before_step is not None:
                before_step(self)
            left = t_end - self.time
            self.step(dt_max=left, land=True)
            if abs(t_end - self.time) <= tol:
                self.time = t_end  # land on t_end exactly (round-off of the sum of steps)
            n += 1
            if callback is not None:
                callback(self)
        return n

    def work(self) -> tuple[int, int]:
        """The costly parts of the steps so far: (neighbour-list rebuilds, density
        re-initialisations); a step that did either costs several plain ones (`fsi.threads`)."""
        return self.n_rebuilds, self.n_reinits

    def pressure(self) -> np.ndarray:
        """Current particle pressures from eq. (6) (sorted storage order; walls >= 0)."""
        p = np.empty_like(self.rho)
        eos.pressures(self.rho, self.kind, self.rho0, self.B, self.gamma, p)
        return p

    def _surface(self, gauges: np.ndarray) -> np.ndarray:
        out = np.empty(len(gauges))
        src = Sources(self.pos, self.mass / self.rho, self.kind)
        surface_elevation(
            np.ascontiguousarray(gauges, dtype=np.float64), self.ztop, 0.25 * self.lattice.dz,
            src, self._stencil(self.radius), self.search.cells, out,
            max(numba.get_num_threads() // len(gauges), 1),
        )  # fmt: skip
        return out

    def sample_pressure(
        self, points, radius: float | None = None, order: int | None = None, planes=None
    ):
        """Pressure [Pa] at points (M, 3) from the fluid particles within ``radius`` (default
        2h; the kernel is W(·, h) whatever the radius), 0 at dry points: ``order`` 1
        MLS-corrected kernel interpolation with Shepard fallback, 0 Shepard (the
        kernel-weighted average of eq. 27), 2 that average with each particle's pressure
        carried to the point by the body-force gradient (`probes.interpolate` with the body
        force; the coupling's default); ``planes`` (M, 6): each point's sum one-sided, over the
        particles on the positive side of the plane (point, normal) only (`probes.interpolate`)."""
        pts = np.ascontiguousarray(np.atleast_2d(points), dtype=np.float64)
        if self.dim == 2:
            pts = pts.copy()
            pts[:, 1] = 0.0
        out = np.empty(len(pts))
        src = Sources(self.pos, self.mass / self.rho, self.kind)
        p = np.empty_like(self.rho)  # the sums read the fluid particles' pressures only
        eos.fluid_pressures(self.rho, self.kind, self.rho0, self.B, self.gamma, p)
        common = (pts, p, src, self._stencil(float(radius or self.radius)))
        if order == 2:
            body = self._body(self.time)
            interpolate(*common, self.search.cells, 0, self.rho0, body, out, planes)
        else:
            order = self.probe_order if order is None else order
            interpolate(*common, self.search.cells, order, 0.0, np.zeros(3), out, planes)
        return out

    def probe_values(self) -> dict[str, float]:
        """{name: value} of every elevation [m, absolute surface z] and pressure [Pa] probe."""
        vals: dict[str, float] = {}
        elev = [p for p in self._probes if p.kind == "elevation"]
        pres = [p for p in self._probes if p.kind == "pressure"]
        if elev:
            z = self._surface(np.array([[p.position[0], p.position[1]] for p in elev]))
            vals.update({p.name: float(v) for p, v in zip(elev, z, strict=True)})
        if pres:
            pr = self.sample_pressure(np.array([p.position for p in pres]))
            vals.update({p.name: float(v) for p, v in zip(pres, pr, strict=True)})
        loads: dict = {}
        for p in self._probes:
            if p.kind in ("force", "moment"):
                if p.shell not in loads:
                    loads[p.shell] = self.tank_load(p.shell)
                vec = loads[p.shell][0 if p.kind == "force" else 1]
                comp = {"x": 0, "y": 1, "z": 2}.get(p.component)
                vals[p.name] = float(np.linalg.norm(vec) if comp is None else vec[comp])
        return {p.name: vals[p.name] for p in self._probes}

    def tank_load(self, side: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The liquid's resultant force F = Σ f_b [N] and its moment M = Σ (x_b − x_o) × f_b
        [N m] about the centre of the tank's base x_o (a box: (L/2, W/2, 0); a cylinder: its axis at
        z = 0), over the boundary
        particles of ``side`` (None: the whole tank).

        Over the whole tank F_x is the base shear and M_y the overturning moment with the bottom
        pressure included (M' of EN 1998-4 Annex A); over the side walls alone, M_y is the
        moment just above the base (M). [N/m] and [N m/m] in 2D."""
        ids = self.pid[self.kind == 1] if side is None else self.wall_particles(side)
        f = self.wall_forces(ids)
        x, _ = self.wall_positions(ids)
        lo, hi = self.shape.bounds()
        origin = np.array([0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), lo[2]])
        return f.sum(axis=0), np.cross(x - origin, f).sum(axis=0)

    def elevation(self, x: float, y: float = 0.0) -> float:
        """Free-surface elevation [m] on the vertical line (x, y)."""
        return float(self._surface(np.array([[x, y]]))[0])

    def snapshot(self) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """(points (N, 3), fields) in stable id order; 2D points have y = 0.

        Fields: velocity (N, 3), density, pressure, kind (0 fluid, 1 boundary), id."""
        order = self._id_order()
        fields = {
            "velocity": gathered(self.vel, order),
            "density": gathered(self.rho, order),
            "pressure": gathered(self.pressure(), order),
            "kind": gathered(self.kind, order).astype(np.int32),
            "id": gathered(self.pid, order).astype(np.int64),
        }
        if self.energy:
            fields["energy"] = gathered(self.ene, order)
        return gathered(self.pos, order), fields

    def _id_order(self) -> np.ndarray:
        """The slots in stable id order, np.argsort(pid) of the permutation ``pid`` in one
        pass (an argsort was 2.1 of a snapshot's 3.6 ms on the flowing 3D bench)."""
        order = np.empty_like(self.pid)
        order[self.pid] = np.arange(self.pid.size)
        return order

    def fluid_state(self) -> dict[str, np.ndarray]:
        """Fluid particles only, stable order: position, velocity, density, pressure."""
        points, fields = self.snapshot()
        f = fields["kind"] == FLUID
        return {"position": points[f], **{k: v[f] for k, v in fields.items()}}

    def summary(self) -> dict:
        """Run figures: particle counts, neighbours, compile and run time, throughput."""
        fl = self.kind == FLUID
        vmax = float(np.sqrt((self.vel[fl] ** 2).sum(axis=1)).max()) if fl.any() else 0.0
        rt = self.run_time_s
        return {
            "solver": "sph",
            "particles": int(self.pos.shape[0]),
            "n_fluid": self.n_fluid,
            "n_boundary": self.n_boundary,
            "neighbours_per_particle": 2.0 * float(self.npair.mean()),
            "neighbour_list_rebuilds": self.n_rebuilds,
            "compile_time_s": self.compile_time_s,
            "run_time_s": rt,
            "sph_steps": self.n_steps,
            "dt_last_s": self.last_dt,
            "dt_min_s": self.min_dt if self.n_steps else 0.0,
            "ms_per_step": 1e3 * rt / self.n_steps if self.n_steps else 0.0,
            "interactions_per_s": self.interactions / rt if rt > 0 else 0.0,
            "h": self.h,
            "c0": self.c0,
            "kernel": self.kernel.name,
            "max_speed": vmax,
            "mls_fallbacks": self.n_reinit_fallback,
            "wall": "mdbc" if self.mdbc else "dbc",
            "mdbc_fallbacks": self.n_mdbc_fallback,
        }

    # ------------------------------------------------------------------ coupling interface
    def _slots(self, ids) -> np.ndarray:
        if self._slot is None:
            self._slot = np.empty_like(self.pid)
            self._slot[self.pid] = np.arange(self.pid.size)
        return self._slot[np.asarray(ids, dtype=np.int64)]

    def wall_particles(self, side: str) -> np.ndarray:
        """Stable ids of the boundary particles of ``side`` ("bottom", "x-", "x+", "y-", "y+"
        of a box; "wall" the curved or meshed wall of another shape; "obstacle"; or the name
        of a [[wet_part]])."""
        code = SIDES.get(side, self.wet_codes.get(side))
        if code is None:
            known = [*SIDES, *self.wet_codes]
            raise ValueError(f"unknown wall side {side!r}; choose from {known}")
        return np.sort(self.pid[self.side == code])

    def wall_positions(self, ids) -> tuple[np.ndarray, np.ndarray]:
        """(positions, velocities) of the particles with stable ids ``ids``."""
        s = self._slots(ids)
        return self.pos[s].copy(), self.vel[s].copy()

    def wall_force(self, ids) -> np.ndarray:
        """Force [N] (3,) the fluid exerts on the boundary particles with stable ids ``ids``
        (pressure and viscous terms of (4), the reaction of what they exert on the fluid), at
        the current state; [N/m] in 2D."""
        return self.wall_forces(ids).sum(axis=0)

    def wall_forces(self, ids) -> np.ndarray:
        """The same per particle, (M, 3), in the order of ``ids``."""
        s = self._slots(ids)
        if self._stale:
            self._resort()
            s = self._slots(ids)
        return boundary_forces(
            s.astype(np.int64), self.pos, self.vel, self.rho, self.pressure(), self.mass, self.kind,
            self.search.nbr, self.search.count, self.par,
        )  # fmt: skip

    def set_wall_motion(self, indices, positions, velocities, normals=None) -> None:
        """Move the boundary particles with stable ids ``indices`` to ``positions`` (M, 3) with
        ``velocities`` (M, 3); held during the next steps until set again. ``normals`` (M, 3),
        optional: the new unit normals of the wall towards the liquid (mDBC ghost nodes
        x + 2 d n; the distances d to the wall face keep their initial values)."""
        s = self._slots(indices)
        x, v = (np.asarray(a, dtype=np.float64) for a in (positions, velocities))
        x, v = (a if a.shape == (len(s), 3) else np.broadcast_to(a, (len(s), 3)) for a in (x, v))
        # the next step re-sorts only if this moved them by skin/2
        placed = place(s, x, v, self.kind, self.pos, self.vel)
        self._positions_changed()
        if not placed:
            raise ValueError("set_wall_motion moves boundary particles only")
        if normals is not None:
            nrm = np.asarray(normals, dtype=np.float64)
            size = np.sqrt((nrm * nrm).sum(axis=1))
            if nrm.shape != (len(s), 3) or np.any(size <= 0.0):
                raise ValueError("set_wall_motion: normals must be (M, 3) non-zero vectors")
            self.wnormal[s] = nrm / size[:, None]

    def save_state(self) -> dict:
        """A deep copy of everything that evolves, the neighbour table included, so that
        `restore_state` continues bitwise as the run would have (sub-cycling, checkpoints)."""
        st = {name: getattr(self, name).copy() for name in _ARRAYS + _RATES}
        st["have_rates"] = self._have_rates
        st.update(time=self.time, n_steps=self.n_steps, interactions=self.interactions)
        st.update(run_time_s=self.run_time_s, n_reinit_fallback=self.n_reinit_fallback)
        st.update(last_dt=self.last_dt, min_dt=self.min_dt, n_rebuilds=self.n_rebuilds)
        sr = self.search
        st["search"] = {k: getattr(sr, k).copy() for k in ("nbr", "count", "cell", "start")}
        st["pos_sorted"] = self.pos_sorted.copy()
        st["stale"] = self._stale
        return st

    def restore_state(self, state: dict) -> None:
        """Return to a state from `save_state`."""
        st = copy.copy(state)
        for name in _ARRAYS:
            setattr(self, name, st[name].copy())
        self._have_rates = bool(st.get("have_rates", False))
        if self._have_rates:
            for name in _RATES:
                setattr(self, name, st[name].copy())
        for key in ("time", "n_steps", "interactions", "run_time_s", "n_reinit_fallback"):
            setattr(self, key, st[key])
        self.last_dt, self.min_dt = st["last_dt"], st["min_dt"]
        self._slot = None
        self._blocks = None
        if "search" in st:
            for k, v in st["search"].items():
                setattr(self.search, k, v.copy())
            self.pos_sorted[:] = st["pos_sorted"]
            self._positions_changed()
            self.n_rebuilds = st["n_rebuilds"]
            self._stale = st["stale"]
        else:
            self._stale = True
            self._resort()
