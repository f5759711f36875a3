"""Timoshenko beam in the x–z plane: the 2D-scene degeneration of the shell model.

A wall of a 2D tank is a strip of unit width in cylindrical bending: an interval mesh in the
x–z plane (embedded in 3D, y = 0), unknowns U = (u_x, u_z) and the fibre rotation β (3 DOF a
node). With the cell tangent t and normal n (both in the x–z plane; n towards the liquid) a
fibre point at distance ζ moves by U + ζ β t, so (the shell's strains restricted to one
direction, ' = d/ds):

    ε = t·U'   (axial),   κ = β'   (bending),   γ = n·U' + β   (shear);
    N = E t/(1-ν²) ε,  M = D κ,  Q = k_s G t γ,  D = E t³/(12(1-ν²))  (per unit width).

Element: P2 for U and β with the shear at the 2-point Gauss rule (reduced, locking-free; full:
3 points). Supports at the two ends: clamped (U = 0, β = 0), simply supported (U = 0), free.
Same interface as :class:`~fsi.structure.shell.ShellModel`, so loads, modes and Newmark are
shared. Loads: pressure along -n (``loads.pressure_form``), self-weight along -z.
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem
from petsc4py import PETSc

from .materials import LinearElastic
from .shell import ELEMENTS, ShellModel


def _dg0_vector(shell_mesh, vectors):
    msh = shell_mesh.mesh
    V0 = fem.VectorFunctionSpace(msh, ("DG", 0), dim=3)
    f = fem.Function(V0)
    nc = vectors.shape[0]
    dofs = V0.dofmap.list.array.reshape(-1, 1)[:nc, 0]
    f.x.array.reshape(-1, 3)[dofs] = vectors
    return f


class BeamModel(ShellModel):
    """Linear Timoshenko beam on an interval mesh in the x–z plane (see module docstring)."""

    components = {"x": 0, "z": 1}

    def __init__(
        self,
        shell_mesh,
        E: float,
        nu: float,
        rho: float,
        t: float,
        degree: int = 2,
        element: str = "reduced",
        supports: dict[str, str] | None = None,
        material_cls=LinearElastic,
    ):
        if element not in ELEMENTS:
            raise ValueError(f"element must be one of {sorted(ELEMENTS)}, got {element!r}")
        self.sm = shell_mesh
        self.mesh = msh = shell_mesh.mesh
        self.element = ELEMENTS[element]
        self.cell = "interval"
        self.degree = degree
        cell = msh.ufl_cell()
        self.V = fem.FunctionSpace(
            msh,
            ufl.MixedElement(
                [
                    ufl.VectorElement("Lagrange", cell, degree, dim=2),
                    ufl.FiniteElement("Lagrange", cell, degree),
                ]
            ),
        )
        # frame: e1 = tangent (3D), e3 = normal (3D); 2-vectors (x, z) for U
        x = msh.geometry.x
        dm = msh.geometry.dofmap
        nc = msh.topology.index_map(1).size_local
        nodes = dm.array.reshape(-1, len(dm.links(0)))[:nc]
        tan = x[nodes[:, 1]] - x[nodes[:, 0]]
        tan /= np.linalg.norm(tan, axis=1)[:, None]
        ref = shell_mesh.normal_ref(0.5 * (x[nodes[:, 0]] + x[nodes[:, 1]]))
        nrm = np.cross(np.array([0.0, 1.0, 0.0]), tan)  # in-plane normal (x-z)
        nrm *= np.where(np.sum(nrm * ref, axis=1) < 0, -1.0, 1.0)[:, None]
        self.t3 = _dg0_vector(shell_mesh, tan)
        self.n3 = _dg0_vector(shell_mesh, nrm)
        self.e1 = self.t3
        self.t2 = ufl.as_vector([self.t3[0], self.t3[2]])
        self.e3 = ufl.as_vector([self.n3[0], self.n3[2]])  # the pressure direction (2-vector)
        self.h = float(np.mean(np.linalg.norm(x[nodes[:, 1]] - x[nodes[:, 0]], axis=1)))
        self.mat = material_cls.create(msh, E, nu, rho, t, self.h)
        full = 2 * degree
        red = 2 * (degree - 1) if self.element.shear == "reduced" else full
        md = {"membrane": full, "bending": full, "shear": max(red, 0)}
        self.dx = {k: ufl.dx(domain=msh, metadata={"quadrature_degree": v}) for k, v in md.items()}
        self.dx_load = ufl.dx(domain=msh, metadata={"quadrature_degree": 2 * degree})
        self.supports = dict(supports or {})
        self.bcs = self.make_bcs(self.supports)

    def d_ds(self, f):
        """Derivative along the beam axis of a scalar or a 2-vector (x, z) field."""
        if len(f.ufl_shape) == 0:
            return ufl.dot(ufl.grad(f), self.t3)
        return ufl.as_vector([ufl.dot(ufl.grad(f[i]), self.t3) for i in range(2)])

    def strains(self, w):
        U, beta = ufl.split(w) if not isinstance(w, tuple) else w
        dU = self.d_ds(U)
        return ufl.dot(self.t2, dU), self.d_ds(beta), ufl.dot(self.e3, dU) + beta

    def stresses(self, w):
        eps, kap, gam = self.strains(w)
        m = self.mat
        c = m.E / (1 - m.nu**2)
        return m.t * c * eps, m.t**3 / 12 * c * kap, m.k_s * m.G * m.t * gam

    def stiffness_form(self):
        w, v = ufl.TrialFunction(self.V), ufl.TestFunction(self.V)
        N, M, Q = self.stresses(w)
        e, k, g = self.strains(v)
        dx = self.dx
        return N * e * dx["membrane"] + M * k * dx["bending"] + Q * g * dx["shear"]

    def mass_form(self):
        U, b = ufl.split(ufl.TrialFunction(self.V))
        dU, db = ufl.split(ufl.TestFunction(self.V))
        m = self.mat
        return (m.rho * m.t * ufl.dot(U, dU) + m.rho * m.t**3 / 12 * b * db) * self.dx_load

    def traction_form(self, f):
        """∫ f·δU dx for a 3-vector traction f (its x and z components act)."""
        dU, _ = ufl.split(ufl.TestFunction(self.V))
        return (f[0] * dU[0] + f[2] * dU[1]) * self.dx_load

    def _fix_scalar(self, facets):
        Vb = self.V.sub(1)
        dofs = fem.locate_dofs_topological(Vb, 0, facets)
        return [fem.dirichletbc(PETSc.ScalarType(0), dofs, Vb)]

    def make_bcs(self, supports):
        bcs = []
        for name, cond in supports.items():
            if name not in self.sm.edges:
                raise ValueError(f"support on unknown end {name!r}; ends: {sorted(self.sm.edges)}")
            if cond == "free":
                continue
            facets = self.sm.facets(name)
            for i in range(2):
                Vi = self.V.sub(0).sub(i)
                dofs = fem.locate_dofs_topological(Vi, 0, facets)
                bcs.append(fem.dirichletbc(PETSc.ScalarType(0), dofs, Vi))
            if cond == "clamped":
                bcs += self._fix_scalar(facets)
        return bcs

    def normal_at(self, point) -> np.ndarray:
        """The 3D unit normal of the cell nearest ``point``."""
        x = self.mesh.geometry.x
        dm = self.mesh.geometry.dofmap
        nc = self.mesh.topology.index_map(1).size_local
        mid = np.array([x[dm.links(c)].mean(axis=0) for c in range(nc)])
        c = int(np.argmin(np.linalg.norm(mid - np.asarray(point, float), axis=1)))
        V0dofs = self.n3.function_space.dofmap.cell_dofs(c)[0]
        return self.n3.x.array.reshape(-1, 3)[V0dofs].copy()

    def output_functions(self, w) -> list:
        """P1 displacement (u_x, 0, u_z), P1 rotation β, DG0 resultants, for XDMF."""
        V1 = fem.VectorFunctionSpace(self.mesh, ("Lagrange", 1), dim=3)
        U = ufl.split(w)[0]
        u3 = self.interpolate(ufl.as_vector([U[0], 0.0 * U[0], U[1]]), V1)
        u3.name = "displacement"
        b = self.interpolate(w.sub(1), fem.FunctionSpace(self.mesh, ("Lagrange", 1)))
        b.name = "rotation"
        return [u3, b, *self.resultants(w).values()]

    def nearest_dof(self, point, component: int, sub: int = 0) -> int:
        Vs, dmap = (self.V.sub(0).sub(component) if sub == 0 else self.V.sub(1)).collapse()
        X = Vs.tabulate_dof_coordinates()
        i = int(np.argmin(np.linalg.norm(X - np.asarray(point, float), axis=1)))
        return int(np.asarray(dmap)[i])

    def deflection(self, w, points) -> np.ndarray:
        """Displacement (u_x, 0, u_z) at points (M,3)."""
        U = self.evaluate(w.sub(0).collapse(), points)
        return np.stack([U[:, 0], 0 * U[:, 0], U[:, 1]], axis=1)

    def resultants(self, w, family: str = "DG", degree: int = 0) -> dict:
        """N (axial), M (bending), Q (shear) per unit width as scalar Functions."""
        N, M, Q = self.stresses(w)
        W = fem.FunctionSpace(self.mesh, (family, degree))
        out = {}
        for name, S in (("axial_force", N), ("bending_moment", M), ("shear_force", Q)):
            out[name] = self.interpolate(S, W)
            out[name].name = name
        return out
