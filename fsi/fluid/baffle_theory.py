"""Linear sloshing frequencies of a 2D rectangular tank with a bottom-mounted vertical baffle.

An estimate independent of the SPH solver, to compare the baffled tank's free oscillation with.

Model (inviscid, irrotational, incompressible, linear: small motion about the liquid at rest)
----------------------------------------------------------------------------------------
The liquid region Ω is the rectangle (0, L) × (0, H) (length L, still depth H) less the baffle
(L/2 − s/2, L/2 + s/2) × (0, b) standing on the floor at mid-length (height b < H, thickness
s). With the velocity potential φ e^{iωt} (v = ∇φ) and the free surface η = −(iω/g) φ at z = H,

    ∇²φ = 0 in Ω,     ∂φ/∂n = 0 on the walls, the floor and the baffle,                 (1)
    ∂φ/∂z = (ω²/g) φ  on the free surface z = H                                        (2)

(Lamb 1932, §257; Ibrahim 2005, Liquid Sloshing Dynamics, ch. 1). Its weak form, for every test
function v, is ∫_Ω ∇φ·∇v dA = λ ∫_Γ φ v dx with λ = ω²/g and Γ the free surface, i.e. the
generalised eigenproblem

    K φ = λ M_s φ,    K = ∫_Ω ∇φ·∇v,    M_s = ∫_Γ φ v                                  (3)

whose M_s lives on the surface degrees of freedom only. With φ split into interior (i) and
surface (s) values, the interior rows give φ_i = −K_ii⁻¹ K_is φ_s, and (3) condenses to the
small dense, symmetric problem

    (K_ss − K_si K_ii⁻¹ K_is) φ_s = λ M_ss φ_s                                         (4)

(the Dirichlet-to-Neumann operator of Ω on Γ), solved with `scipy.linalg.eigh`. Its first
eigenvalue is λ = 0 (φ constant, no motion); the others give f_n = √(g λ_n) / 2π.

Discretisation: Lagrange P2 on triangles of a structured mesh whose lines pass through the
baffle's faces and top (x = L/2 ± s/2, z = b), the baffle's cells removed. The baffle's top
corners are re-entrant (270°: φ ~ r^(2/3)), so the eigenvalues converge as h^(4/3) rather
than h^4; `sloshing_modes` takes the cell size ``h``.

Without the baffle (b = 0) the problem has the classical solution φ = cos(k_n x) cosh(k_n z),
ω_n² = g k_n tanh(k_n H), k_n = nπ/L (`fsi.fluid.linear_theory.sloshing_frequency`), the
check of this module. For a baffle of zero thickness at mid-length the even modes (n = 2, 4, …)
keep that solution exactly (their horizontal velocity vanishes on x = L/2), so only the odd
modes, whose liquid flows across the middle, are lowered by the baffle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BaffledTank:
    """The 2D liquid region: length L [m], still depth H [m], baffle height b [m] (0: none)
    and thickness s [m], the baffle centred at x = L/2 on the floor."""

    length: float
    depth: float
    baffle_height: float = 0.0
    baffle_thickness: float = 0.0


def _breaks(points, h: float) -> np.ndarray:
    """Grid coordinates through every point of ``points`` (sorted), each interval cut into
    ceil(length/h) equal cells."""
    out = [points[0]]
    for a, b in zip(points[:-1], points[1:], strict=True):
        n = max(1, math.ceil((b - a) / h - 1e-9))
        out.extend(np.linspace(a, b, n + 1)[1:])
    return np.asarray(out)


def liquid_mesh(tank: BaffledTank, h: float):
    """A DOLFINx triangle mesh of the liquid region (module docstring): a structured grid of
    cell size about ``h`` through the baffle's faces and top, each rectangle split into two
    triangles, the rectangles inside the baffle left out."""
    import ufl
    from dolfinx.mesh import create_mesh
    from mpi4py import MPI

    L, H, b, s = tank.length, tank.depth, tank.baffle_height, tank.baffle_thickness
    baffle = b > 0.0 and s > 0.0
    if baffle and not (0.0 < b < H and 0.0 < s < L):
        raise ValueError(f"the baffle (b = {b}, s = {s}) must lie inside the liquid (H = {H})")
    xs = _breaks([0.0, 0.5 * (L - s), 0.5 * (L + s), L] if baffle else [0.0, L], h)
    zs = _breaks([0.0, b, H] if baffle else [0.0, H], h)
    nx, nz = len(xs), len(zs)
    X, Z = np.meshgrid(xs, zs, indexing="ij")
    nodes = np.column_stack([X.ravel(), Z.ravel()])
    i, k = np.meshgrid(np.arange(nx - 1), np.arange(nz - 1), indexing="ij")
    i, k = i.ravel(), k.ravel()
    xc, zc = 0.5 * (xs[i] + xs[i + 1]), 0.5 * (zs[k] + zs[k + 1])
    keep = ~((np.abs(xc - 0.5 * L) < 0.5 * s) & (zc < b)) if baffle else np.ones(len(i), bool)
    i, k = i[keep], k[keep]
    n00, n10 = i * nz + k, (i + 1) * nz + k
    n01, n11 = n00 + 1, n10 + 1
    cells = np.vstack([np.column_stack([n00, n10, n11]), np.column_stack([n00, n11, n01])])
    used = np.unique(cells)
    renumber = np.full(len(nodes), -1, dtype=np.int64)
    renumber[used] = np.arange(len(used))
    domain = ufl.Mesh(ufl.VectorElement("Lagrange", "triangle", 1))
    return create_mesh(MPI.COMM_SELF, renumber[cells], nodes[used], domain)


def _csr(A):
    """A PETSc matrix as a SciPy CSR matrix."""
    from scipy.sparse import csr_matrix

    indptr, indices, data = A.getValuesCSR()
    return csr_matrix((data, indices, indptr), shape=A.getSize())


def surface_eigenproblem(tank: BaffledTank, h: float, degree: int = 2):
    """The condensed problem (4): the dense matrices (S, M_ss) on the free-surface degrees of
    freedom and those degrees' x coordinates."""
    import ufl
    from dolfinx import fem, mesh
    from dolfinx.fem.petsc import assemble_matrix
    from scipy.sparse.linalg import splu

    H = tank.depth
    msh = liquid_mesh(tank, h)
    V = fem.FunctionSpace(msh, ("Lagrange", degree))
    fdim = msh.topology.dim - 1
    top = mesh.locate_entities_boundary(msh, fdim, lambda x: np.isclose(x[1], H))
    tags = mesh.meshtags(msh, fdim, top, np.full(len(top), 1, dtype=np.int32))
    ds = ufl.Measure("ds", domain=msh, subdomain_data=tags)
    u, v = ufl.TrialFunction(V), ufl.TestFunction(V)
    K = assemble_matrix(fem.form(ufl.inner(ufl.grad(u), ufl.grad(v)) * ufl.dx))
    M = assemble_matrix(fem.form(u * v * ds(1)))
    K.assemble()
    M.assemble()
    K, M = _csr(K), _csr(M)
    surf = fem.locate_dofs_topological(V, fdim, top)
    inner = np.setdiff1d(np.arange(V.dofmap.index_map.size_local), surf)
    Kii = K[inner][:, inner].tocsc()
    Kis = K[inner][:, surf].toarray()
    S = K[surf][:, surf].toarray() - K[surf][:, inner] @ splu(Kii).solve(Kis)
    x = V.tabulate_dof_coordinates()[surf, 0]
    return 0.5 * (S + S.T), M[surf][:, surf].toarray(), x


def sloshing_modes(tank: BaffledTank, h: float = 0.01, modes: int = 4, g: float = 9.81):
    """The ``modes`` lowest sloshing modes of (4): frequencies f_n [Hz] (n = 1, 2, …; the
    λ = 0 solution left out), the surface points' x [m] (sorted) and the surface elevation of
    each mode there (columns, scaled to η = 1 at x = 0)."""
    from scipy.linalg import eigh

    S, M, x = surface_eigenproblem(tank, h)
    lam, vec = eigh(S, M, subset_by_index=[0, modes])
    order = np.argsort(x)
    shapes = vec[order, 1:] / vec[order[0], 1:]
    return np.sqrt(g * np.clip(lam[1:], 0.0, None)) / (2.0 * math.pi), x[order], shapes
