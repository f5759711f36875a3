"""Local frame and linear Reissner–Mindlin shell strain measures on a manifold mesh.

Each cell of a surface mesh in 3D gets an orthonormal frame (e1, e2, e3), e3 the normal, stored
in DG0 vector Functions. The frame is computed from the cell vertices with NumPy, not from
``ufl.Jacobian``: differentiating a Jacobian-built frame inside a form crashes ffcx 0.5
(``IndexError ... get_ffcx_table_values``, shared notes), and a numeric frame also lets the
normal be oriented by the mesh's reference direction (pressure side). Flat cells only (plates,
folded plates, tank walls); a curved shell would need a CG1 frame.

Unknowns: mid-surface displacement u (3 global components) and rotation vector θ (3 global
components). A fibre at distance ζ from the mid-surface moves by u + ζ θ × e3, so with the
tangent projector P = [e1 e2] (3x2):

    ε = sym(Pᵀ ∇u P)                         membrane strain
    β = Pᵀ (θ × e3)                          fibre rotation (local, 2 components)
    κ = sym(Pᵀ ∇(θ × e3) P)                  bending strain (curvature)
    γ = Pᵀ (∇u)ᵀ e3 + β                      transverse shear strain (∇w + β)
    ε_d = θ·e3 − ½ (e2·∇u e1 − e1·∇u e2)     drilling strain (in-plane rotation mismatch)

∇ is the tangential gradient UFL gives on a manifold. (Linear kinematics; a nonlinear issue
replaces this module's functions by Green–Lagrange ones with the same signatures.)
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


class LinearKinematics:
    """Linear strain measures (ε, κ, γ, ε_d) of the shell in the cell frame."""

    def __init__(self, e1, e2, e3):
        self.e1, self.e2, self.e3 = e1, e2, e3
        self.P = ufl.as_matrix([[e1[i], e2[i]] for i in range(3)])

    def membrane(self, u, theta):
        return ufl.sym(self.P.T * ufl.grad(u) * self.P)

    def fibre_rotation(self, theta):
        return self.P.T * ufl.cross(theta, self.e3)

    def bending(self, u, theta):
        return ufl.sym(self.P.T * ufl.grad(ufl.cross(theta, self.e3)) * self.P)

    def shear(self, u, theta):
        return self.P.T * (ufl.grad(u).T * self.e3) + self.fibre_rotation(theta)

    def drilling(self, u, theta):
        g = ufl.grad(u)
        omega = 0.5 * (ufl.dot(self.e2, g * self.e1) - ufl.dot(self.e1, g * self.e2))
        return ufl.dot(theta, self.e3) - omega

    def deflection(self, u):
        return ufl.dot(u, self.e3)
