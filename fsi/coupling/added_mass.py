"""Wet natural frequencies of flexible tank walls: linear potential-flow added mass.

An estimate independent of the SPH–shell coupling, to compare its wet-wall frequency with.

Model (inviscid, irrotational, linear: small motion about the fluid at rest)
--------------------------------------------------------------------------
Fluid box Ω = (0, L) × (0, B) × (0, H): L between the walls x = 0 and x = L (sides "x-", "x+"),
B the width, H the water depth. Velocity potential φ (v = ∇φ), linearised Bernoulli
p = −ρ_f ∂φ/∂t. For a time-harmonic motion at ω:

    ∇²φ + κ²φ = 0 in Ω,      κ = ω/c   (κ = 0: incompressible; c the sound speed)      (1)
    φ = 0                  on the free surface z = H   (the high-frequency limit, below)  (2)
    ∂φ/∂n = s(y, z)        on the wet part (z < H) of a flexible wall; 0 on rigid faces   (3)

s = u·n is the wall displacement along the fluid's outward normal n (−x at x = 0, +x at x = L).
With the wall displacement u = Σ_j q_j Ψ_j in dry modes Ψ_j (mass-normalised: Ψᵢᵀ M Ψⱼ = δᵢⱼ,
Ψᵢᵀ K Ψⱼ = ω_j² δᵢⱼ) and φ_j the solution of (1)–(3) for s_j = Ψ_j·n, the pressure is
p = −ρ_f Σ_j φ_j q̈_j and its generalised force on mode i is −Σ_j M_a,ij q̈_j with

    M_a,ij = ρ_f ∫_Γ φ_j s_i dA = ρ_f ∫_Ω (∇φ_i·∇φ_j − κ² φ_i φ_j) dV                  (4)

(symmetric, and positive definite for κ below the first acoustic mode of the box). The wet
modes solve the small generalised eigenproblem

    diag(ω_j²) q = ω² (I + M_a(ω/c)) q                                                 (5)

in k dry modes per wall, both walls together (2k unknowns: the walls couple through the
fluid). For finite c the added mass depends on ω, and (5) is solved for each wet mode by a
fixed-point iteration on ω (:func:`wet_modes` with ``sound_speed``).

Free surface. The linearised condition is ω²φ = g ∂φ/∂z on z = H. The impulsive field of a
wall mode varies over the vertical wavenumber λ₁ = π/(2H) (0.39 1/m here), so the condition is
φ(1 − gλ/ω²) ≈ 0: the relative error of (2) is about gλ₁/ω², 2.4 % in λ₁ at 2 Hz. The part
of the field that (2) leaves out, the gravity waves, lives within a surface layer of depth
g/ω² (6 cm at 2 Hz) and responds at the wall frequency far above the first sloshing mode
(0.39 Hz here) with a mass-controlled, small amplitude. :func:`robin_wavenumbers` gives the
vertical wavenumbers of the ω²φ = g φ_z condition, to size the effect.

Two independent solutions of (1)–(4):

- :class:`FluidBox`: finite elements (DOLFINx, Lagrange Q_p on a hexahedral box mesh), the
  weak form ∫ ∇φ·∇v − κ² φ v dV = ∫_Γ s v dA with φ = 0 on z = H, and (4) as ρ_f bᵢᵀ φ_j;
- :class:`SeriesFluid`, :func:`series_added_mass`: separation of variables in the box
  (derived here). With
  Y_m = cos(mπy/B) and Z_n = cos(λ_n z), λ_n = (2n − 1)π/(2H), which satisfy the rigid side,
  bottom and free-surface conditions, the wall data are expanded as s₀ = Σ a_mn Y_m Z_n (x = 0)
  and s_L = Σ b_mn Y_m Z_n (x = L), and φ = Σ Y_m Z_n X_mn(x) with X'' = k_mn² X,
  k_mn² = (mπ/B)² + λ_n² − κ²:

      X_mn = [b cosh(k x) + a cosh(k (L − x))] / (k sinh(k L))                           (6)
      M_a = ρ_f Σ_mn N_mn [coth(kL)/k (a aᵀ + b bᵀ) + csch(kL)/k (a bᵀ + b aᵀ)]          (7)

  with N_mn = ∫∫ Y_m² Z_n² dy dz = B H/2 (m = 0) or B H/4 (m > 0). A rigid wall at x = 0
  moving by 1 (a_0n = −(2/H)(−1)^(n+1)/λ_n, b = 0) gives the finite-tank Westergaard series

      m_a = ρ_f B Σ_n 2 coth(λ_n L)/(H λ_n³)                                            (8)

  whose L → ∞ limit is 14ζ(3)/π³ ρ_f B H² = 0.5428 ρ_f B H², Westergaard's (1933)
  incompressible added mass of a rigid vertical dam face (:func:`rigid_wall_added_mass`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

WALL_X = {"x-": 0, "x+": 1}  # wall sides this module handles: x = 0 and x = L
ZETA3 = 1.2020569031595942  # Apéry's constant ζ(3)


# ---- dry wall modes ------------------------------------------------------------------------
@dataclass
class WallModes:
    """The k lowest dry modes of one flexible wall (x = 0 or x = L of the box).

    ``freqs`` [Hz]; ``modes`` the mass-normalised mixed (u, θ) Functions of ``model``;
    ``sign`` turns u_x into s = u·n (n the fluid's outward normal: −1 at x = 0, +1 at x = L).
    """

    side: str
    x: float
    model: object
    freqs: np.ndarray
    modes: list
    sign: float = field(init=False)

    def __post_init__(self):
        self.sign = -1.0 if self.side == "x-" else 1.0
        self._ux = [m.sub(0).collapse() for m in self.modes]

    @property
    def k(self) -> int:
        return len(self.modes)

    def ux(self, yz: np.ndarray) -> np.ndarray:
        """u_x of every mode at wall points (y, z), shape (npts, k)."""
        import dolfinx.geometry

        yz = np.atleast_2d(np.asarray(yz, dtype=float))
        pts = np.column_stack([np.full(len(yz), self.x), yz])
        msh = self.model.mesh
        tree = dolfinx.geometry.BoundingBoxTree(msh, msh.topology.dim)
        cand = dolfinx.geometry.compute_collisions(tree, pts)
        hit = dolfinx.geometry.compute_colliding_cells(msh, cand, pts)
        cells = np.empty(len(pts), dtype=np.int32)
        for i in range(len(pts)):
            links = hit.links(i)
            if len(links) == 0:
                raise ValueError(f"point {pts[i]} is not on the {self.side} wall")
            cells[i] = links[0]
        return np.column_stack([f.eval(pts, cells).reshape(len(pts), 3)[:, 0] for f in self._ux])

    def normal_shapes(self, yz: np.ndarray) -> np.ndarray:
        """s_j = Ψ_j·n at wall points (y, z), shape (npts, k)."""
        return self.sign * self.ux(yz)


def dry_wall_modes(
    side: str,
    length: float,
    width: float,
    height: float,
    thickness: float,
    E: float,
    nu: float,
    rho: float,
    supports: dict,
    k: int,
    counts: tuple[int, int] | None = None,
    elements: int = 160,
) -> WallModes:
    """The ``k`` lowest dry modes of tank wall ``side`` ("x-" or "x+") with the landed shell
    model (Q2 reduced-integration Reissner–Mindlin, :mod:`fsi.structure.shell`)."""
    from fsi.structure import meshing
    from fsi.structure.modal import natural_modes
    from fsi.structure.shell import ShellModel

    if side not in WALL_X:
        raise ValueError(f"side must be one of {sorted(WALL_X)} (walls normal to x), got {side!r}")
    sm = meshing.tank_wall(side, length, width, height, elements=elements, counts=counts)
    model = ShellModel(sm, E, nu, rho, thickness, supports=supports)
    freqs, modes = natural_modes(model, k)
    return WallModes(side, 0.0 if side == "x-" else length, model, freqs, modes)


# ---- fluid: finite elements ----------------------------------------------------------------
class FluidBox:
    """The potential problem (1)–(3) on the box (0, L) × (0, B) × (0, H) in DOLFINx.

    ``cells`` = (n_x, n_y, n_z) hexahedra, Lagrange ``degree``; the wall data s are Lagrange
    functions whose values at the wall-face dofs are the shell modes' s_j there.
    """

    def __init__(self, length, width, depth, cells, degree: int = 2):
        import dolfinx
        import ufl
        from dolfinx import fem
        from mpi4py import MPI

        self.L, self.B, self.H = float(length), float(width), float(depth)
        self.cells = tuple(int(c) for c in cells)
        msh = dolfinx.mesh.create_box(
            MPI.COMM_WORLD,
            [np.zeros(3), np.array([self.L, self.B, self.H])],
            list(self.cells),
            dolfinx.mesh.CellType.hexahedron,
        )
        self.mesh = msh
        self.V = fem.FunctionSpace(msh, ("Lagrange", degree))
        tol = 1e-9 * max(self.L, self.B, self.H)
        fdim = msh.topology.dim - 1
        faces = [
            dolfinx.mesh.locate_entities_boundary(msh, fdim, lambda x: np.abs(x[0]) < tol),
            dolfinx.mesh.locate_entities_boundary(msh, fdim, lambda x: np.abs(x[0] - self.L) < tol),
        ]
        idx = np.concatenate(faces).astype(np.int32)
        val = np.concatenate([np.full(len(f), i + 1, dtype=np.int32) for i, f in enumerate(faces)])
        order = np.argsort(idx)
        tags = dolfinx.mesh.meshtags(msh, fdim, idx[order], val[order])
        self.ds = ufl.Measure("ds", domain=msh, subdomain_data=tags)
        top = dolfinx.mesh.locate_entities_boundary(
            msh, fdim, lambda x: np.abs(x[2] - self.H) < tol
        )
        dofs = fem.locate_dofs_topological(self.V, fdim, top)
        self.bcs = [fem.dirichletbc(0.0, dofs, self.V)]
        X = self.V.tabulate_dof_coordinates()
        self.wall_dofs = [np.flatnonzero(np.abs(X[:, 0] - x) < tol) for x in (0.0, self.L)]
        self.wall_yz = [X[d][:, 1:] for d in self.wall_dofs]

    @property
    def num_dofs(self) -> int:
        return self.V.dofmap.index_map.size_global

    def load_vectors(self, walls: list[WallModes]) -> list:
        """b_j = ∫_Γ s_j v dA for every mode of every wall (in order): PETSc vectors."""
        import dolfinx.fem.petsc
        import ufl
        from dolfinx import fem

        v = ufl.TestFunction(self.V)
        out = []
        for w in walls:
            face = WALL_X[w.side]
            s = w.normal_shapes(self.wall_yz[face])
            for j in range(w.k):
                g = fem.Function(self.V)
                g.x.array[self.wall_dofs[face]] = s[:, j]
                b = dolfinx.fem.petsc.assemble_vector(fem.form(g * v * self.ds(face + 1)))
                dolfinx.fem.petsc.set_bc(b, self.bcs)
                out.append(b)
        return out

    def added_mass(self, loads: list, rho: float, kappa: float = 0.0) -> np.ndarray:
        """Eq. (4): M_a,ij = ρ_f bᵢᵀ φ_j with (K − κ² M_f) φ_j = b_j, one LU factorisation."""
        import dolfinx.fem.petsc
        import ufl
        from dolfinx import fem

        from fsi.structure.linear_solvers import checked_solve, direct_solver

        u, v = ufl.TrialFunction(self.V), ufl.TestFunction(self.V)
        a = (ufl.inner(ufl.grad(u), ufl.grad(v)) - kappa**2 * u * v) * ufl.dx
        A = dolfinx.fem.petsc.assemble_matrix(fem.form(a), bcs=self.bcs)
        A.assemble()
        ksp = direct_solver(A, "fsi_added_mass_")
        phi = A.createVecRight()
        n = len(loads)
        Ma = np.zeros((n, n))
        for j, b in enumerate(loads):
            checked_solve(ksp, b, phi, f"added mass (Laplace problem, κ = {kappa:g} 1/m)")
            for i, bi in enumerate(loads):
                Ma[i, j] = rho * bi.dot(phi)
        ksp.destroy()
        A.destroy()
        phi.destroy()
        return 0.5 * (Ma + Ma.T)  # symmetric to round-off; symmetrised


# ---- fluid: separation of variables --------------------------------------------------------
class SeriesFluid:
    """Eq. (7) for a list of walls: each wall's data s_j sampled once on composite q-point
    Gauss grids over its wet part (breakpoints at the shell cell edges, where the shell field
    stops being one polynomial), projected on ``m_terms`` x ``n_terms`` products Y_m Z_n."""

    def __init__(self, walls, length, width, depth, rho, m_terms=40, n_terms=40, q=12):
        self.walls = walls
        self.L, self.B, self.H, self.rho = length, width, depth, rho
        self.m_terms, self.n_terms = m_terms, n_terms
        self.samples, self._default = [], None
        for w in walls:
            x = w.model.mesh.geometry.x
            ys = np.unique(np.round(x[:, 1], 9))
            zs = np.unique(np.round(np.append(x[:, 2][x[:, 2] < depth], depth), 9))
            gy, wy = _composite_gauss(ys, q)
            gz, wz = _composite_gauss(zs, q)
            Y, Z = np.meshgrid(gy, gz, indexing="ij")
            s = w.normal_shapes(np.column_stack([Y.ravel(), Z.ravel()]))
            self.samples.append((gy, wy, gz, wz, s.reshape(len(gy), len(gz), w.k)))

    def coefficients(self, lam=None) -> tuple[np.ndarray, np.ndarray]:
        """(a, b): the coefficients of every mode of every wall on x = 0 and on x = L,
        shape (Σk, m_terms, n_terms) each; a_mn = ∫∫ s Y_m Z_n dy dz / N_mn (those of the
        default λ_n are kept: they do not depend on κ)."""
        if lam is None:
            if self._default is None:
                self._default = self.coefficients(vertical_wavenumbers(self.H, self.n_terms))
            return self._default
        m = np.arange(self.m_terms)
        norms = _norms(self.B, self.H, self.m_terms, lam)
        a, b = [], []
        for w, (gy, wy, gz, wz, s) in zip(self.walls, self.samples, strict=True):
            Ym = np.cos(np.outer(gy, m * np.pi / self.B)) * wy[:, None]
            Zn = np.cos(np.outer(gz, lam)) * wz[:, None]
            c = np.einsum("ym,zn,yzk->kmn", Ym, Zn, s, optimize=True) / norms[None]
            a.append(c if w.side == "x-" else np.zeros_like(c))
            b.append(c if w.side == "x+" else np.zeros_like(c))
        return np.concatenate(a), np.concatenate(b)

    def added_mass(self, kappa: float = 0.0, lam=None) -> np.ndarray:
        a, b = self.coefficients(lam)
        return series_added_mass(a, b, self.L, self.B, self.H, self.rho, kappa, lam)


def vertical_wavenumbers(depth: float, n_terms: int) -> np.ndarray:
    """λ_n = (2n − 1)π/(2H): cos(λ_n z) has Z'(0) = 0 (bottom) and Z(H) = 0 (eq. 2)."""
    return (2 * np.arange(1, n_terms + 1) - 1) * np.pi / (2 * depth)


def _composite_gauss(breaks: np.ndarray, q: int) -> tuple[np.ndarray, np.ndarray]:
    r, w = np.polynomial.legendre.leggauss(q)
    a, b = breaks[:-1, None], breaks[1:, None]
    return (0.5 * (a + b) + 0.5 * (b - a) * r).ravel(), (0.5 * (b - a) * w).ravel()


def _norms(width, depth, m_terms, lam) -> np.ndarray:
    """N_mn = ∫∫ Y_m² Z_n² dy dz over (0, B) × (0, H)."""
    ny = np.where(np.arange(m_terms) == 0, width, width / 2)
    nz = depth / 2 + np.sin(2 * lam * depth) / (4 * lam)
    return np.outer(ny, nz)


def _wavenumbers(width, depth, m_terms, lam, kappa) -> np.ndarray:
    m = np.arange(m_terms)[:, None]
    k2 = (m * np.pi / width) ** 2 + lam[None, :] ** 2 - kappa**2
    if np.any(k2 <= 0):
        raise ValueError(
            f"κ = {kappa:.4g} 1/m is at or above the first acoustic mode of the box "
            f"(λ₁ = {lam[0]:.4g} 1/m): the added mass is not positive there"
        )
    return np.sqrt(k2)


def series_added_mass(
    a: np.ndarray,
    b: np.ndarray,
    length,
    width,
    depth,
    rho,
    kappa: float = 0.0,
    lam: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. (7): the added-mass matrix of wall data with coefficients a (x = 0) and b (x = L),
    each of shape (n_modes, m_terms, n_terms) (zeros where a mode does not touch that wall),
    computed with the same ``lam`` as the coefficients."""
    _, mt, nt = a.shape
    lam = vertical_wavenumbers(depth, nt) if lam is None else lam
    k = _wavenumbers(width, depth, mt, lam, kappa)
    kl = k * length
    e = np.exp(-2 * kl)
    coth = (1 + e) / (1 - e) / k
    csch = 2 * np.exp(-kl) / (1 - e) / k
    w1 = _norms(width, depth, mt, lam) * coth
    w2 = _norms(width, depth, mt, lam) * csch
    Ma = np.einsum("imn,jmn,mn->ij", a, a, w1, optimize=True) + np.einsum(
        "imn,jmn,mn->ij", b, b, w1, optimize=True
    )
    Ma += np.einsum("imn,jmn,mn->ij", a, b, w2, optimize=True) + np.einsum(
        "imn,jmn,mn->ij", b, a, w2, optimize=True
    )
    return rho * Ma


def rigid_wall_added_mass(length, width, depth, rho, terms: int = 2000, kappa: float = 0.0):
    """Eq. (8): added mass [kg] of the wet part of the rigid wall x = 0 translating along x,
    the wall x = L and the other faces fixed; φ = 0 on z = H. ``length`` = inf gives
    Westergaard's semi-infinite reservoir, 14ζ(3)/π³ ρ B H² (Westergaard 1933, Trans. ASCE
    98:418–433, incompressible limit)."""
    lam = vertical_wavenumbers(depth, terms)
    k2 = lam**2 - kappa**2
    if k2[0] <= 0:
        raise ValueError(f"κ = {kappa:.4g} 1/m is at or above the first acoustic mode")
    k = np.sqrt(k2)
    coth = 1.0 if np.isinf(length) else 1.0 / np.tanh(k * length)
    return float(rho * width * np.sum(2 * coth / (depth * lam**2 * k)))


def robin_wavenumbers(depth: float, nu: float, n_terms: int) -> np.ndarray:
    """Vertical wavenumbers of cos(λz) under the gravity free-surface condition ω²φ = g φ_z
    at z = H (ν = ω²/g): the roots of λ tan(λH) = −ν in ((n − ½)π/H, nπ/H); ν → ∞ gives the
    λ_n = (2n − 1)π/(2H) of (2)."""
    from scipy.optimize import brentq

    out = []
    for n in range(1, n_terms + 1):
        lo, hi = (n - 0.5) * np.pi / depth, n * np.pi / depth
        eps = 1e-12 * hi
        out.append(brentq(lambda x: x * np.tan(x * depth) + nu, lo + eps, hi - eps))
    return np.array(out)


# ---- wet modes -----------------------------------------------------------------------------
@dataclass
class WetModes:
    """Wet frequencies [Hz] and their modal vectors (columns of ``q``, in the dry basis)."""

    freqs: np.ndarray
    q: np.ndarray
    iterations: list = field(default_factory=list)


def solve_wet(omega2_dry: np.ndarray, Ma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (5) at fixed M_a: frequencies [Hz] ascending and vectors q (M-orthonormal)."""
    from scipy.linalg import eigh

    lam, q = eigh(np.diag(omega2_dry), np.eye(len(omega2_dry)) + Ma)
    return np.sqrt(lam) / (2 * np.pi), q


def wet_modes(
    omega2_dry: np.ndarray,
    Ma0: np.ndarray,
    n_modes: int,
    added_mass=None,
    rtol: float = 1e-9,
    max_it: int = 50,
) -> WetModes:
    """The ``n_modes`` lowest wet modes of eq. (5).

    ``Ma0``: the frequency-independent (incompressible, φ = 0) added mass, the answer when
    ``added_mass`` is None and the start otherwise. ``added_mass(ω)``: M_a at the circular
    frequency ω (e.g. κ = ω/c for a compressible fluid); each mode p then solves the fixed
    point f = F_p(f), F_p the p-th frequency of (5) with M_a(2πf), by secant steps on
    F_p(f) − f from the ``Ma0`` value, to |Δf/f| < rtol (``iterations``: the M_a evaluations).
    """
    f0, q0 = solve_wet(omega2_dry, Ma0)
    if added_mass is None:
        return WetModes(f0[:n_modes], q0[:, :n_modes], [0] * n_modes)
    freqs, vecs, its = [], [], []
    for p in range(n_modes):

        def F(f, p=p):
            fp, qp = solve_wet(omega2_dry, added_mass(2 * np.pi * f))
            return fp[p], qp[:, p]

        x0, x1 = f0[p], F(f0[p])[0]
        g0, it = x1 - x0, 1
        while abs(x1 - x0) > rtol * abs(x1):
            if it >= max_it:
                raise RuntimeError(f"wet mode {p + 1}: no fixed point in {max_it} iterations")
            y = F(x1)[0]
            g1 = y - x1
            x0, x1 = x1, (x1 - g1 * (x1 - x0) / (g1 - g0)) if g1 != g0 else y
            g0, it = g1, it + 1
        freqs.append(x1)
        vecs.append(F(x1)[1])
        its.append(it)
    return WetModes(np.array(freqs), np.column_stack(vecs), its)


def wall_displacement(walls: list[WallModes], q: np.ndarray, yz) -> list[np.ndarray]:
    """u_x on each wall at points (y, z) of the wet mode with dry-basis vector q."""
    out, i = [], 0
    for w in walls:
        out.append(w.ux(yz) @ q[i : i + w.k])
        i += w.k
    return out
