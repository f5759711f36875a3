"""Local frame and Reissner–Mindlin / Naghdi shell strain measures on a manifold mesh.

Frames. Flat cells (a mesh of geometric degree 1: plates, folded plates, tank walls): each cell
gets an orthonormal frame (e1, e2, e3), e3 the normal, stored in DG0 vector Functions, computed
from the cell vertices with NumPy. Curved cells (a mesh of geometric degree k ≥ 2, e.g. the
quadratic gmsh cylinders of :mod:`fsi.structure.meshing`): the director e3 is the normal of
the mesh geometry J₀ × J₁/|J₀ × J₁| (J = ∂x/∂X) at the nodes of a DG_k vector space, averaged
at each node over the cells that meet there smoothly (within ``FOLD_ANGLE_DEG``; at a fold,
e.g. a wall on its bottom plate, each side keeps its own), and normalised at the quadrature
points; its gradient (the curvature of the mid-surface) is available to the forms, and
e1 = (r - (r·e3) e3)/|…|, e2 = e3 × e1 are UFL expressions of e3 and a CG1 reference direction
r (``ShellMesh.e1_ref``), an orthonormal frame at every quadrature point. A Jacobian-built
frame is never differentiated inside a form: that crashes ffcx 0.5 (``IndexError ...
get_ffcx_table_values``, shared notes); the Jacobian is only interpolated. Either way the
normal is oriented by the mesh's reference direction (the pressure side).

Unknowns: mid-surface displacement u (3 global components) and rotation vector θ (3 global
components). A fibre at distance ζ from the mid-surface moves by u + ζ θ × e3, so with the
tangent projector P = [e1 e2] (3x2):

    ε = sym(Pᵀ ∇u P)                                  membrane strain
    β = Pᵀ (θ × e3)                                   fibre rotation (local, 2 components)
    κ = sym(Pᵀ ∇(θ × e3) P) + sym(Pᵀ (∇u)ᵀ ∇e3 P)     bending strain (change of curvature)
    γ = Pᵀ (∇u)ᵀ e3 + β                               transverse shear strain (∇w + β)
    ε_d = θ·e3 − ½ (e2·∇u e1 − e1·∇u e2)              drilling strain (in-plane rotation)

∇ is the tangential gradient UFL gives on a manifold; the second bending term vanishes on flat
cells (∇e3 = 0) and is the curved-shell coupling of the linearised Naghdi model.

Large displacements (:class:`NonlinearKinematics`, total Lagrangian, Naghdi / degenerated shell
with a finite rotation of the director; Simo & Fox 1989, Comput. Methods Appl. Mech. Eng. 72,
eqs. 4.4–4.6; Hale et al. 2018, "Simple and extensible plate and shell finite element models",
§4). The mid-surface moves to φ = X + u, its tangent map on the frame is F P = P + ∇u P, the
director turns to d = Λ(θ) e3 with Λ(θ) the rotation of the rotation vector θ (Rodrigues,
:func:`rotate`), and

    ε = ½ ((FP)ᵀ FP − I)                              Green–Lagrange membrane strain
    κ = sym((FP)ᵀ ∇d P) − sym(Pᵀ ∇e3 P)               bending strain
    γ = (FP)ᵀ d − Pᵀ e3                               transverse shear strain
    ε_d = ½ ((Λ e1)·(FP) e₂ − (Λ e2)·(FP) e₁)          drilling strain

(e₁, e₂ the columns of the 2x2 identity). Each is zero at u = θ = 0 and its derivative there
is the linear measure above, so the linear model is the tangent of this one at rest.
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem

from .meshing import cell_nodes


def cell_frames(shell_mesh) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per-cell (e1, e2, e3, midpoint) arrays, shape (num_cells, 3) each."""
    msh = shell_mesh.mesh
    xv = msh.geometry.x[cell_nodes(msh)]  # (nc, nn, 3)
    # DOLFINx vertex order: triangles 0,1,2; quads 0,1,2,3 tensor order (0-1 and 0-2 edges)
    a = xv[:, 1] - xv[:, 0]
    b = xv[:, 2] - xv[:, 0]
    n = np.cross(a, b)
    n /= np.linalg.norm(n, axis=1)[:, None]
    nverts = 3 if msh.topology.cell_name() == "triangle" else 4
    mid = xv[:, :nverts].mean(axis=1)
    ref = shell_mesh.normal_ref(mid)
    n *= np.where(np.sum(n * ref, axis=1) < 0, -1.0, 1.0)[:, None]
    r = shell_mesh.e1_ref(mid)
    e1 = r - np.sum(r * n, axis=1)[:, None] * n
    bad = np.linalg.norm(e1, axis=1) < 1e-6
    if bad.any():  # reference direction normal to the cell: use the first cell edge
        e1[bad] = a[bad] - np.sum(a[bad] * n[bad], axis=1)[:, None] * n[bad]
    e1 /= np.linalg.norm(e1, axis=1)[:, None]
    e2 = np.cross(n, e1)
    return e1, e2, n, mid


def cell_vectors(msh, vectors: np.ndarray, name: str | None = None) -> fem.Function:
    """A DG0 3-vector Function holding one vector per local cell (``vectors``: (num_cells, 3))."""
    V0 = fem.VectorFunctionSpace(msh, ("DG", 0), dim=3)
    f = fem.Function(V0, name=name)
    f.x.array.reshape(-1, 3)[V0.dofmap.list.array[: len(vectors)]] = vectors
    f.x.scatter_forward()
    return f


def frame_functions(shell_mesh):
    """(e1, e2, e3) as DG0 vector Functions (one frame per cell)."""
    e = cell_frames(shell_mesh)[:3]
    return tuple(cell_vectors(shell_mesh.mesh, v, f"e{k + 1}") for k, v in enumerate(e))


def geometry_degree(msh) -> int:
    """Polynomial degree of the mesh geometry (1: flat cells; 2: quadratic, curved cells)."""
    return msh.ufl_domain().ufl_coordinate_element().degree()


#: cells whose normals meet at a node at more than this angle form a fold (a junction): their
#: directors stay apart there (a tank wall on its bottom plate), smooth neighbours are averaged
FOLD_ANGLE_DEG = 20.0


def curved_frame_functions(shell_mesh):
    """(e1, e2, e3) of curved cells (module docstring): e3 in DG_k (k = geometric degree) at
    each node the mean of the oriented geometry normals of the cells around it that meet at
    less than ``FOLD_ANGLE_DEG`` (so continuous where the shell is smooth, broken at folds),
    normalised at the quadrature points; e1, e2 UFL expressions (an orthonormal frame at
    every quadrature point)."""
    msh = shell_mesh.mesh
    k = geometry_degree(msh)
    V = fem.VectorFunctionSpace(msh, ("Lagrange", k), dim=3)
    Vd = fem.VectorFunctionSpace(msh, ("DG", k), dim=3)
    J = ufl.Jacobian(msh)
    a0, a1 = (ufl.as_vector([J[i, j] for i in range(3)]) for j in (0, 1))
    n = ufl.cross(a0, a1)
    nd = fem.Function(Vd, name="e3")
    nd.interpolate(fem.Expression(n / ufl.sqrt(ufl.dot(n, n)), Vd.element.interpolation_points()))
    N = nd.x.array.reshape(-1, 3)
    nc = msh.topology.index_map(2).size_local
    dg_cells = Vd.dofmap.list.array.reshape(nc, -1)
    # orient each cell as a whole by the reference direction at its centre (a node on a fold
    # can have a reference direction in the cell's plane)
    Xd = Vd.tabulate_dof_coordinates()
    centre = Xd[dg_cells].mean(axis=1)
    sign = np.where(np.sum(N[dg_cells].mean(axis=1) * shell_mesh.normal_ref(centre), 1) < 0, -1, 1)
    N[dg_cells.ravel()] *= np.repeat(sign, dg_cells.shape[1])[:, None]
    # the cell normals meet at a shared node with a jump of O(h^k): take the mean of the
    # smooth neighbours there (keeping one cell's value, as a CG interpolation does, biases the
    # director cell by cell: measured, a spurious 20 % lateral sway of a pressurised cylinder)
    g = V.dofmap.list.array.reshape(nc, -1).ravel()  # node of each (cell, local node)
    i = dg_cells.ravel()  # its DG dof
    order = np.argsort(g, kind="stable")
    g, i = g[order], i[order]
    starts = np.flatnonzero(np.r_[True, g[1:] != g[:-1]])
    ends = np.r_[starts[1:], len(g)]
    cos_fold = np.cos(np.radians(FOLD_ANGLE_DEG))
    out = N.copy()
    for s0, s1 in zip(starts, ends, strict=True):
        if s1 - s0 < 2:
            continue
        Ns = N[i[s0:s1]]
        near = (Ns @ Ns.T) > cos_fold  # which neighbours each cell averages with
        m = near.astype(float) @ Ns
        out[i[s0:s1]] = m / np.linalg.norm(m, axis=1)[:, None]
    nd.x.array[:] = out.reshape(-1)
    # unit at the quadrature points too: an interpolated unit field is shorter between the
    # nodes (by O(h^(k+1))), which made PᵀP ≠ I, a spurious membrane prestress ½(PᵀP − I) of
    # the nonlinear model at rest (measured: 14x the hoop displacement of a cylinder)
    e3 = nd / ufl.sqrt(ufl.dot(nd, nd))
    V1 = fem.VectorFunctionSpace(msh, ("Lagrange", 1), dim=3)
    r = fem.Function(V1, name="e1_ref")
    r.x.array[:] = shell_mesh.e1_ref(V1.tabulate_dof_coordinates()).reshape(-1)
    t = r - ufl.dot(r, e3) * e3
    e1 = t / ufl.sqrt(ufl.dot(t, t))
    return e1, ufl.cross(e3, e1), e3


def rotate(theta, v):
    """Λ(θ) v, the rotation of v by the rotation vector θ (Rodrigues' formula),

        Λ v = v + (sin a / a) θ × v + ((1 − cos a)/a²) θ × (θ × v),   a = |θ|,

    with the Taylor series of both coefficients (to s⁴, s = a², error < a¹⁰/10⁷) for a < 0.1:
    the closed forms lose accuracy in their second derivatives as a → 0 (round-off ~1e-16/a⁴,
    which spoils the quadratic convergence of Newton near θ = 0 with a switch at a = 1e-3)."""
    s = ufl.dot(theta, theta)
    a = ufl.sqrt(s)
    small = ufl.lt(s, 1e-2)
    c1 = ufl.conditional(
        small, 1 - s / 6 * (1 - s / 20 * (1 - s / 42 * (1 - s / 72))), ufl.sin(a) / a
    )
    c2 = ufl.conditional(
        small, 0.5 * (1 - s / 12 * (1 - s / 30 * (1 - s / 56 * (1 - s / 90)))), (1 - ufl.cos(a)) / s
    )
    return v + c1 * ufl.cross(theta, v) + c2 * ufl.cross(theta, ufl.cross(theta, v))


class LinearKinematics:
    """Linear strain measures (ε, κ, γ, ε_d) of the shell in the local frame; ``curved``: the
    director e3 varies (curved cells), so its gradient enters the bending strain."""

    def __init__(self, e1, e2, e3, curved: bool = False):
        self.e1, self.e2, self.e3 = e1, e2, e3
        self.curved = curved
        self.P = ufl.as_matrix([[e1[i], e2[i]] for i in range(3)])

    def membrane(self, u, theta):
        return ufl.sym(self.P.T * ufl.grad(u) * self.P)

    def fibre_rotation(self, theta):
        return self.P.T * ufl.cross(theta, self.e3)

    def bending(self, u, theta):
        P = self.P
        k = ufl.sym(P.T * ufl.grad(ufl.cross(theta, self.e3)) * P)
        if self.curved:
            k = k + ufl.sym(P.T * ufl.grad(u).T * ufl.grad(self.e3) * P)
        return k

    def shear(self, u, theta):
        return self.P.T * (ufl.grad(u).T * self.e3) + self.fibre_rotation(theta)

    def drilling(self, u, theta):
        g = ufl.grad(u)
        omega = 0.5 * (ufl.dot(self.e2, g * self.e1) - ufl.dot(self.e1, g * self.e2))
        return ufl.dot(theta, self.e3) - omega

    def deflection(self, u):
        return ufl.dot(u, self.e3)


class NonlinearKinematics(LinearKinematics):
    """Green–Lagrange strains of the Naghdi shell with a finite director rotation (module
    docstring); arguments are the (u, θ) parts of a Function, the tangent is their derivative.
    The linear measures of the base class stay available (the tangent at rest)."""

    def stretch(self, u):
        """FP = P + ∇u P: the deformed tangent vectors of the local frame (3x2)."""
        return self.P + ufl.grad(u) * self.P

    def director(self, theta):
        return rotate(theta, self.e3)

    def ref_curvature(self):
        if self.curved:
            return ufl.sym(self.P.T * ufl.grad(self.e3) * self.P)
        return ufl.as_matrix([[0.0, 0.0], [0.0, 0.0]])

    def membrane_nl(self, u, theta):
        FP = self.stretch(u)
        return 0.5 * (FP.T * FP - ufl.Identity(2))

    def bending_nl(self, u, theta):
        FP = self.stretch(u)
        return ufl.sym(FP.T * ufl.grad(self.director(theta)) * self.P) - self.ref_curvature()

    def shear_nl(self, u, theta):
        return self.stretch(u).T * self.director(theta) - self.P.T * self.e3

    def drilling_nl(self, u, theta):
        FP = self.stretch(u)
        a1, a2 = (ufl.as_vector([FP[i, j] for i in range(3)]) for j in (0, 1))
        return 0.5 * (ufl.dot(rotate(theta, self.e1), a2) - ufl.dot(rotate(theta, self.e2), a1))
