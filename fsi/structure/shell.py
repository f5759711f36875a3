"""Reissner–Mindlin shell model on a manifold mesh: spaces, energy forms, supports, point values.

Weak form (linear statics): find (u, θ) in V with the supports such that for all (δu, δθ)

    a((u,θ),(δu,δθ)) = ∫ N(ε):ε(δ) + M(κ):κ(δ) dx + ∫_red Q(γ)·γ(δ) dx + ∫ m_d ε_d(δ) dx
                       (+ k ∫_e (θ·n_e)(δθ·n_e) ds on the hard simply supported edges that are
                       not axis-aligned, :meth:`ShellModel.twist_form`)
                     = L(δu) = ∫ f·δu dx (+ point forces)

6 DOF per node: u (3) and θ (3) in Lagrange P_p (Q_p on quads), p = ``degree`` (2 by default).
Shear locking is treated by the element choice (registry ``ELEMENTS``, chosen by name):

- ``reduced``: the shear energy at a reduced rule, membrane and bending at the full rule
  (selective reduced integration, Hughes, *The Finite Element Method*, §5.8). Quadrilaterals:
  Q_p with p x p Gauss points for shear (Q2: 2x2, the 9-node 'SRI' element). Triangles: P2 with
  a 3-point rule locks (-34 % at t/a = 1e-3, measured) and a 1-point rule is singular, so the
  triangle version is P3 with the degree-3 (6-point) rule for shear: the degree is raised to 3;
- ``mitc``: MITC4 (Q1) / MITC9-type (Q2) assumed covariant transverse shear, tied along
  lines, assembled with anisotropic Gauss rules (:meth:`ShellModel._mitc_shear`);
  quadrilaterals only;
- ``full``: every term at the full rule (locks for thin plates; the reference point of the
  study).

Membrane locking cannot occur on flat cells in linear theory (membrane and bending decouple
within a cell). On curved cells, and under large displacements (a flat cell bent into an arc),
the inextensible bending modes of a quadratic element are polluted by spurious membrane strains
(membrane locking: Stolarski & Belytschko 1982; Hughes, §6.4), so the 'reduced' element then
integrates the membrane (and drilling) energy at the same reduced rule as the shear (Q2: 2x2;
P3: 6 points), the classical cure of the 9-node / 10-node degenerated shells (Zienkiewicz,
Taylor & Too 1971; Hughes §6.4). The 'mitc' element keeps its assumed shear and the full
membrane rule (MITC9 with assumed membrane strains is not implemented).

Geometry: ``geometry = "linear"`` is the linear model (one factorised matrix);
``geometry = "nonlinear"`` uses the total-Lagrangian Naghdi strains of
:class:`~fsi.structure.kinematics.NonlinearKinematics` in the stored energy

    Π(w) = ∫ ½ N(ε):ε + ½ M(κ):κ + ½ m_d ε_d dx + ∫_red ½ Q(γ)·γ dx,                       (S1)

internal force f_int(w; δw) = DΠ(w)[δw] (:meth:`ShellModel.internal_force_form`) and the
consistent tangent D²Π (:meth:`ShellModel.tangent_form`), both by ``ufl.derivative``; static
loads are stepped with :class:`fsi.structure.newton.NewtonSolver`.
"""

from __future__ import annotations

from dataclasses import dataclass

import dolfinx
import dolfinx.fem.petsc
import dolfinx.geometry
import dolfinx.la
import numpy as np
import ufl
from dolfinx import fem
from petsc4py import PETSc

from . import forms  # noqa: F401  (the JIT's wait for a shared compile, forms.COMPILE_WAIT)
from .kinematics import (
    LinearKinematics,
    NonlinearKinematics,
    cell_frames,
    curved_frame_functions,
    frame_functions,
    geometry_degree,
)
from .linear_solvers import checked_solve, direct_solver
from .materials import LinearElastic
from .meshing import cell_nodes
from .supports import Support, SupportError, edge_normal, parse, plane_support

GEOMETRIES = ("linear", "nonlinear")


@dataclass(frozen=True)
class ElementChoice:
    """Quadrature rules (as UFL degrees) for each energy term, given the Lagrange degree p."""

    name: str
    shear: str  # "reduced" | "full" | "mitc"

    def degrees(self, p: int, cell: str = "quadrilateral", curved: bool = False) -> dict[str, int]:
        """Quadrilaterals and intervals: degree 2(p-1) is the p-point Gauss rule (p x p on
        quads); triangles: degree 2p-3 (the 6-point rule for P3). The 'mitc' shear of a quad
        has its own rules (:meth:`ShellModel._mitc_shear`); on an interval (the beam) the
        assumed shear strain tied at the p Gauss points is the reduced rule itself (Bathe,
        *Finite Element Procedures*, 1996, §5.4.1). ``curved`` (curved cells or large
        displacements): the 'reduced' element also takes the reduced membrane rule (membrane
        locking, module docstring)."""
        full = 2 * p
        red = 2 * (p - 1) if cell != "triangle" else 2 * p - 3
        reduced = self.shear == "reduced" or (self.shear == "mitc" and cell == "interval")
        membrane = red if (curved and self.shear == "reduced") else full
        return {"membrane": membrane, "bending": full, "shear": red if reduced else full}

    def min_degree(self, cell: str) -> int:
        """P2 triangles lock with any stable reduced rule (measured): reduced triangles are P3."""
        if self.shear == "mitc" and cell == "triangle":
            raise NotImplementedError("the 'mitc' element is not implemented on triangles")
        return 3 if (cell == "triangle" and self.shear == "reduced") else 1


ELEMENTS = {
    "reduced": ElementChoice("reduced", "reduced"),
    "full": ElementChoice("full", "full"),
    "mitc": ElementChoice("mitc", "mitc"),
}


def gauss_01(n: int) -> tuple[np.ndarray, np.ndarray]:
    """n-point Gauss–Legendre rule on [0, 1]."""
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


def tensor_rule(n0: int, n1: int) -> dict:
    """UFL metadata of an anisotropic n0 x n1 Gauss rule on the reference square."""
    x0, w0 = gauss_01(n0)
    x1, w1 = gauss_01(n1)
    # tuples, not arrays: UFL hashes metadata (str() of an array is not a safe signature)
    pts = tuple((float(a), float(b)) for a in x0 for b in x1)
    wts = tuple(float(wa * wb) for wa in w0 for wb in w1)
    return {"quadrature_rule": "custom", "quadrature_points": pts, "quadrature_weights": wts}


def cell_size(msh) -> float:
    """Mean cell size: the longer of the edges 0-1 and 0-2 of each cell, averaged."""
    x, nodes = msh.geometry.x, cell_nodes(msh)
    a = np.linalg.norm(x[nodes[:, 1]] - x[nodes[:, 0]], axis=1)
    b = np.linalg.norm(x[nodes[:, 2]] - x[nodes[:, 0]], axis=1)
    return float(np.mean(np.maximum(a, b)))


def check_rectangular(msh, tol: float = 1e-8) -> None:
    """Raise unless every quadrilateral is a rectangle: edges 0-1 and 0-2 orthogonal and
    x3 = x1 + x2 - x0. The 'mitc' shear form leaves out the J₀·J₁ cross terms of a skewed cell.
    """
    x, n = msh.geometry.x, cell_nodes(msh)
    a, b = x[n[:, 1]] - x[n[:, 0]], x[n[:, 2]] - x[n[:, 0]]
    la, lb = np.linalg.norm(a, axis=1), np.linalg.norm(b, axis=1)
    skew = np.abs(np.sum(a * b, axis=1)) / (la * lb)
    off = np.linalg.norm(x[n[:, 3]] - x[n[:, 1]] - b, axis=1) / lb
    if max(skew.max(), off.max()) > tol:
        raise NotImplementedError(
            "the 'mitc' element needs rectangular cells (its skewed-cell cross terms are not "
            f"implemented): worst cos(angle) {skew.max():.1e}, non-parallelogram {off.max():.1e}"
        )


def vertex_mean(f0: fem.Function, V1: fem.FunctionSpace) -> fem.Function:
    """The P1 (vector) Function whose value at a vertex is the mean of the DG0 (vector)
    Function ``f0`` over the cells around it (serial)."""
    bs = V1.dofmap.index_map_bs
    nc = f0.function_space.mesh.topology.index_map(2).size_local
    vals = f0.x.array.reshape(-1, bs)[f0.function_space.dofmap.list.array[:nc]]  # (nc, bs)
    nodes = V1.dofmap.list.array.reshape(nc, -1)  # P1 dof blocks of each cell
    g = fem.Function(V1, name=f0.name)
    out = g.x.array.reshape(-1, bs)
    count = np.zeros(len(out))
    np.add.at(out, nodes, np.repeat(vals[:, None, :], nodes.shape[1], axis=1))
    np.add.at(count, nodes, 1.0)
    out /= count[:, None]
    return g


class ShellModel:
    """Linear Reissner–Mindlin shell on a :class:`fsi.structure.meshing.ShellMesh`.

    Parameters: ``E`` [Pa], ``nu``, ``rho`` [kg/m3], ``t`` [m]; ``degree`` of the Lagrange
    spaces; ``element`` name in ``ELEMENTS``; ``supports`` edge name -> condition (a named
    kind or a table of :mod:`~fsi.structure.supports`; edges not named are free);
    ``point_supports`` tables with a ``position`` (the node there) and the same condition
    keys; ``geometry`` in ``GEOMETRIES``.
    """

    def __init__(
        self,
        shell_mesh,
        E: float,
        nu: float,
        rho: float,
        t: float,
        degree: int = 2,
        element: str = "reduced",
        supports: dict | None = None,
        material_cls=LinearElastic,
        kinematics_cls=None,
        geometry: str = "linear",
        point_supports=(),
    ):
        if element not in ELEMENTS:
            raise ValueError(f"element must be one of {sorted(ELEMENTS)}, got {element!r}")
        if geometry not in GEOMETRIES:
            raise ValueError(f"geometry must be one of {GEOMETRIES}, got {geometry!r}")
        self.geometry = geometry
        self.nonlinear = geometry == "nonlinear"
        self._forms: dict[str, fem.FormMetaClass] = {}  # compiled once (:meth:`form`)
        if kinematics_cls is None:
            kinematics_cls = NonlinearKinematics if self.nonlinear else LinearKinematics
        self.sm = shell_mesh
        self.mesh = msh = shell_mesh.mesh
        self.element = ELEMENTS[element]
        self.cell = msh.topology.cell_name()
        self.degree = max(degree, self.element.min_degree(self.cell))
        if self.element.shear == "mitc" and self.cell == "quadrilateral":
            check_rectangular(msh)
        self.V = self.function_space()
        self.h = self.make_frame(kinematics_cls)
        self.mat = material_cls.create(msh, E, nu, rho, t, self.h)
        self.curved = self.cell != "interval" and geometry_degree(msh) > 1
        q = self.element.degrees(self.degree, self.cell, self.curved or self.nonlinear)
        self.dx = {k: ufl.dx(domain=msh, metadata={"quadrature_degree": v}) for k, v in q.items()}
        self.dx_load = ufl.dx(domain=msh, metadata={"quadrature_degree": 2 * self.degree})
        self.supports = dict(supports or {})
        self.point_supports = tuple(point_supports or ())
        for name, cond in self.supports.items():
            try:
                parse(cond)
            except SupportError as err:
                raise ValueError(f"support {name!r}: {err}") from None
            if name not in self.sm.edges:
                raise ValueError(
                    f"support on unknown edge {name!r}; edges: {sorted(self.sm.edges)}"
                )
        self.bcs = self.make_bcs(self.supports) + self.make_point_bcs(self.point_supports)
        #: edges whose hard simple support is the twist penalty (:meth:`twist_form`), and
        #: their nodal normals (:meth:`edge_normal_field`, built once)
        self.twist_edges = self.penalised_edges(self.supports)
        self._edge_normals: dict[str, fem.Function] = {}
        #: the plastic section of the model (a PlasticShell registers itself): its equivalent
        #: plastic strain joins the output fields
        self.plastic = None

    def function_space(self) -> fem.FunctionSpace:
        """Mixed space of u (3 components) and θ (3 components), both Lagrange P_p."""
        ve = ufl.VectorElement("Lagrange", self.mesh.ufl_cell(), self.degree, dim=3)
        return fem.FunctionSpace(self.mesh, ufl.MixedElement([ve, ve]))

    def make_frame(self, kinematics_cls) -> float:
        """Set the frame (e1, e2, e3) (per cell on flat cells, from the geometry on curved
        ones, :mod:`~fsi.structure.kinematics`) and the kinematics; return the mean cell size."""
        curved = geometry_degree(self.mesh) > 1
        if curved:
            self.e1, self.e2, self.e3 = curved_frame_functions(self.sm)
        else:
            self.e1, self.e2, self.e3 = frame_functions(self.sm)
        self.kin = kinematics_cls(self.e1, self.e2, self.e3, curved=curved)
        return cell_size(self.mesh)

    #: displacement component index of a global axis name
    components = {"x": 0, "y": 1, "z": 2}

    # ---- forms -------------------------------------------------------------------------
    def strains(self, w):
        """Generalised strains (ε, κ, γ, ε_d) of a mixed (trial, test or Function) argument;
        of a Function under nonlinear geometry, the Green–Lagrange ones."""
        if self.nonlinear and isinstance(w, fem.Function):
            return self.strains_nl(w)
        u, th = ufl.split(w) if not isinstance(w, tuple) else w
        k = self.kin
        return (k.membrane(u, th), k.bending(u, th), k.shear(u, th), k.drilling(u, th))

    def stresses(self, w):
        """Stress resultants (N, M, Q, m_d) of a mixed argument."""
        e, kap, g, d = self.strains(w)
        m = self.mat
        return m.membrane(e), m.bending(kap), m.shear(g), m.drilling(d)

    def stiffness_form(self):
        w, v = ufl.TrialFunction(self.V), ufl.TestFunction(self.V)
        N, M, Q, md = self.stresses(w)
        e, kap, g, d = self.strains(v)
        dx = self.dx
        a = ufl.inner(N, e) * dx["membrane"] + ufl.inner(M, kap) * dx["bending"]
        a = a + md * d * dx["bending"]  # drilling at the full rule: no spurious modes
        a = self.with_twist(a, w, v)
        if self.element.shear == "mitc":
            return a + self._mitc_shear(w, v)
        return a + ufl.inner(Q, g) * dx["shear"]

    def _mitc_shear(self, w, v):
        """MITC4 / MITC9-type assumed transverse shear on (rectangular) quadrilaterals.

        The covariant shear components γ_ξ = γ·J₀ and γ_η = γ·J₁ (J = ∂x/∂X, X in [0,1]²) are
        tied along lines: MITC4 ties γ_ξ at the edge midpoints ξ = ½ and interpolates it
        linearly in η, which on a Q1 cell equals γ_ξ(½, η) itself; MITC9 ties γ_ξ at the
        2 x 3 Gauss points (Bucalem & Bathe 1993). Either way the assumed-strain shear energy
        of a rectangular cell is exactly ∫ γ_ξ²/|J₀|² evaluated with a p x (p+1) Gauss rule
        plus ∫ γ_η²/|J₁|² with (p+1) x p, which is how it is assembled here. Cross terms of a
        skewed cell (J₀·J₁ ≠ 0) are not included, so the constructor refuses non-rectangular
        cells (:func:`check_rectangular`); the generated meshes are rectangular.
        """
        p = self.degree
        J = ufl.Jacobian(self.mesh)
        J0 = ufl.as_vector([J[i, 0] for i in range(3)])
        J1 = ufl.as_vector([J[i, 1] for i in range(3)])
        P = self.kin.P
        gw = P * self.strains(w)[2]
        gv = P * self.strains(v)[2]
        c = self.mat.k_s * self.mat.G * self.mat.t
        dxa = ufl.dx(domain=self.mesh, metadata=tensor_rule(p, p + 1))
        dxb = ufl.dx(domain=self.mesh, metadata=tensor_rule(p + 1, p))
        return (
            c * ufl.dot(gw, J0) * ufl.dot(gv, J0) / ufl.dot(J0, J0) * dxa
            + c * ufl.dot(gw, J1) * ufl.dot(gv, J1) / ufl.dot(J1, J1) * dxb
        )

    def mass_form(self):
        """Consistent mass with rotary inertia: ∫ ρt u·δu + ρt³/12 θ·δθ dx."""
        u, th = ufl.split(ufl.TrialFunction(self.V))
        du, dth = ufl.split(ufl.TestFunction(self.V))
        m = self.mat
        return (
            m.rho * m.t * ufl.dot(u, du) + m.rho * m.t**3 / 12 * ufl.dot(th, dth)
        ) * self.dx_load

    # ---- large displacements (geometry = "nonlinear") ------------------------------------
    def strains_nl(self, w):
        """Green–Lagrange generalised strains (ε, κ, γ, ε_d) of a Function w."""
        u, th = ufl.split(w)
        k = self.kin
        return (
            k.membrane_nl(u, th),
            k.bending_nl(u, th),
            k.shear_nl(u, th),
            k.drilling_nl(u, th),
        )

    def energy(self, w):
        """Stored energy (S1) of the Function w (UFL form)."""
        e, kap, g, d = self.strains_nl(w)
        m, dx = self.mat, self.dx
        pi = (
            0.5 * ufl.inner(m.membrane(e), e) * dx["membrane"]
            + 0.5 * m.drilling(d) * d * dx["bending"]  # full rule (reduced: spurious modes)
            + 0.5 * ufl.inner(m.bending(kap), kap) * dx["bending"]
            + 0.5 * ufl.inner(m.shear(g), g) * dx["shear"]
        )
        return self.with_twist(pi, w)

    def internal_force_form(self, w):
        """f_int(w; δw) = DΠ(w)[δw] (a linear form in the test function)."""
        if self.element.shear == "mitc" and self.nonlinear:
            raise NotImplementedError("geometry = 'nonlinear' needs element 'reduced' or 'full'")
        return ufl.derivative(self.energy(w), w, ufl.TestFunction(self.V))

    def tangent_form(self, w):
        """Consistent tangent D²Π(w) (bilinear form)."""
        return ufl.derivative(self.internal_force_form(w), w, ufl.TrialFunction(self.V))

    def point_load_vector(self, point_loads) -> PETSc.Vec | None:
        """The (dof, value) point loads as a vector with the supports zeroed (None if none)."""
        if not point_loads:
            return None
        return self.assemble_vector(self.zero_form(), point_loads)

    def zero_form(self):
        v = ufl.TestFunction(self.V)
        return fem.Constant(self.mesh, PETSc.ScalarType(0.0)) * v[0] * self.dx_load

    def newton(self, L, point_loads=(), w=None, prefix="fsi_newton_", **kw):
        """A :class:`~fsi.structure.newton.NewtonSolver` for f_int(w) = λ (L + point loads),
        its load factor a Constant starting at 0. Returns (solver, w)."""
        from .newton import NewtonSolver

        w = w if w is not None else self.function("static")
        lam = fem.Constant(self.mesh, PETSc.ScalarType(0.0))
        F = self.internal_force_form(w) - lam * L
        f_pt = self.point_load_vector(point_loads)
        s = NewtonSolver(
            F, w, self.bcs, lam, J=self.tangent_form(w), point_loads=f_pt, prefix=prefix, **kw
        )
        return s, w

    def traction_form(self, f):
        """∫ f·δu dx for a (3-vector) UFL traction f [N/m²]."""
        du, _ = ufl.split(ufl.TestFunction(self.V))
        return ufl.dot(f, du) * self.dx_load

    # ---- supports (:mod:`~fsi.structure.supports`) ----------------------------------------
    #: the mixed sub-space of a displacement and of a rotation component, by global axis
    def _subspace(self, sub: int, axis: int):
        return self.V.sub(sub).sub(axis)

    def _fix(self, entities, sub: int, comps, dim: int | None = None) -> list:
        """u (sub 0) or θ (sub 1) components ``comps`` held at zero on mesh ``entities`` of
        dimension ``dim`` (default: the facets)."""
        dim = self.mesh.topology.dim - 1 if dim is None else dim
        self.mesh.topology.create_connectivity(dim, self.mesh.topology.dim)
        out = []
        for i in comps:
            Vi = self._subspace(sub, i)
            if Vi is None:  # a component the model does not carry (the beam's u_y, θ_x, θ_z)
                continue
            dofs = fem.locate_dofs_topological(Vi, dim, entities)
            out.append(fem.dirichletbc(PETSc.ScalarType(0), dofs, Vi))
        return out

    def _edge_points(self, name: str) -> np.ndarray:
        """Coordinates of the geometry nodes on edge ``name``."""
        fdim = self.mesh.topology.dim - 1
        self.mesh.topology.create_connectivity(fdim, 0)
        c = self.mesh.topology.connectivity(fdim, 0)
        verts = np.unique(np.concatenate([c.links(f) for f in self.sm.facets(name)]))
        return dolfinx.mesh.compute_midpoints(self.mesh, 0, verts.astype(np.int32))

    def _edge_normal_axis(self, name: str) -> int:
        """The global axis normal to the plane of edge ``name`` (a diaphragm or symmetry plane
        given without its normal, :func:`~fsi.structure.supports.edge_normal`)."""
        pts = self._edge_points(name)
        mid = pts[len(pts) // 2]
        return edge_normal(pts, self.normal_at(mid), name)

    def resolve_support(self, name: str, cond) -> Support:
        """The held components of edge ``name`` (a plane kind's normal found from the edge)."""
        spec = parse(cond)
        if spec.plane is not None:
            try:
                spec = plane_support(spec.plane, self._edge_normal_axis(name))
            except SupportError as err:
                raise ValueError(f"support {name!r}: {err}") from None
        return spec

    def make_bcs(self, supports: dict) -> list:
        """Dirichlet conditions per named edge (:mod:`~fsi.structure.supports`): the held
        components of u and θ, and for the hard simple support of an axis-aligned edge the
        rotation about its in-plane normal axis, θ·n_e = 0 (the edge does not twist). The hard
        support of any other edge holds θ·n_e by the twist penalty (:meth:`twist_form`)."""
        self.mesh.topology.create_connectivity(self.mesh.topology.dim - 1, 0)
        bcs = []
        for name, cond in supports.items():
            spec = self.resolve_support(name, cond)
            if not spec.holds_anything:
                continue
            facets = self.sm.facets(name)
            rot = set(spec.rotation)
            if spec.hard and self.sm.edges[name].normal >= 0:
                rot.add(self.sm.edges[name].normal)
            bcs += self._fix(facets, 0, spec.u)
            bcs += self._fix(facets, 1, sorted(rot))
        return bcs

    #: β of the twist penalty k = β D / h (:meth:`twist_form`)
    TWIST_PENALTY = 1.0e4

    def penalised_edges(self, supports: dict) -> tuple[str, ...]:
        """The edges whose hard simple support is not axis-aligned (tangent and normal axes
        -1: curved, slanted): their θ·n_e = 0 is the twist penalty. Each must be a boundary
        of the shell (every facet on one cell): the penalty is an exterior-facet integral, and
        at a fold (two cells on a facet) the in-plane normal of the support is not defined."""
        out = []
        for name, cond in supports.items():
            if not self.resolve_support(name, cond).hard or self.sm.edges[name].normal >= 0:
                continue
            tdim = self.mesh.topology.dim
            self.mesh.topology.create_connectivity(tdim - 1, tdim)
            f2c = self.mesh.topology.connectivity(tdim - 1, tdim)
            if any(len(f2c.links(f)) != 1 for f in self.sm.facets(name)):
                raise ValueError(
                    f"support {name!r}: the hard simple support needs a boundary edge of the "
                    "shell; this edge is a fold (its facets join two cells): give "
                    "'soft_simply_supported' or 'clamped'"
                )
            out.append(name)
        return tuple(out)

    def twist_form(self, w, v=None):
        """The hard simple support of a curved (or slanted) edge e as a penalty on its twist:
        the energy ½ k ∫_e (θ·n_e)² ds (``v`` None, ``w`` a Function) or its bilinear form
        k ∫_e (θ_w·n_e)(θ_v·n_e) ds, summed over the edges; None when no edge needs it.

        Why a penalty: DOLFINx 0.5 has no multi-point constraint, and θ·n_e with n_e turning
        along the edge mixes the global rotation dofs of each node, which a Dirichlet
        condition (one global component) cannot hold. Nitsche's method would add the twisting
        moment M_nt and its adjoint on the edge, a different expression for every section
        (elastic, layered plastic) and for large rotations; the penalty is one quadratic energy
        that the linear stiffness, the Newton residual and tangent (by ``ufl.derivative``), the
        plastic section's elastic rest and the Newmark energy all take alike.

        One condition a node: the rule is the p + 1 Gauss–Lobatto points of each facet (its
        P_p nodes) and n_e the nodal field of :meth:`edge_normal_field`, so the penalty holds
        θ_i·n_i = 0 at each edge node i, as the Dirichlet condition of an axis-aligned edge does.
        With the geometry's FacetNormal at Gauss points instead, the P_p rotation is
        over-constrained on a curved edge (more conditions than nodes; at the vertices the two
        facets' normals differ slightly) and the support locks towards a clamp as k grows:
        −0.2 % at β = 1e6 and −15 % at 1e8 on the disc below, where the nodal form moves by
        1e-6 from β = 1e4 to 1e8.

        k = β D / h (D = E t³/(12(1 − ν²)), h the mean cell size, β = ``TWIST_PENALTY``). The
        twist left at the nodes is the reaction twisting moment (~ q a²) over k, i.e.
        ~ h / (β a) of the rotations elsewhere (θ ~ q a³/D): measured 8.5e-6 of max |θ| on the
        rim of a disc (a/t = 50, 256 cells, h/a ≈ 0.06) under q₁ (r/a) cos φ, against 1.5e-2 for
        the soft support, and the deflection within 1e-6 of its β → ∞ limit
        (test_curved_hard_support). Conditioning: there the penalised rows' diagonal (1.3e9)
        is 200 times the other rotation rows' (6.9e6) and below the membrane rows' (2.6e10),
        so the range of the diagonal does not widen, and MUMPS solves as accurately up to
        β = 1e8 (the deflection moves by 1e-6 from β = 1e4).
        """
        if not self.twist_edges:
            return None
        m = self.mat
        k = self.TWIST_PENALTY * m.E * m.t**3 / (12 * (1 - m.nu**2)) / m.h
        th_w = self._rotation(w)
        th_v = None if v is None else self._rotation(v)
        out = 0
        for name in self.twist_edges:
            n, ds = self.edge_normal_field(name), self._edge_ds(name)
            n = n / ufl.sqrt(ufl.dot(n, n))
            tw = ufl.dot(th_w, n)
            out = out + (0.5 * k * tw**2 if v is None else k * tw * ufl.dot(th_v, n)) * ds
        return out

    def _edge_ds(self, name: str):
        """ds on edge ``name`` at the p + 1 Gauss–Lobatto points of each facet (its P_p nodes:
        the constraint is held node by node, :meth:`twist_form`)."""
        return ufl.ds(
            domain=self.mesh,
            subdomain_data=self.sm.facet_tags,
            subdomain_id=self.sm.edges[name].tag,
            metadata={"quadrature_rule": "GLL", "quadrature_degree": 2 * self.degree - 1},
        )

    def edge_normal_field(self, name: str) -> fem.Function:
        """The in-plane unit normal n_e of edge ``name`` at its nodes, a P_p vector Function
        (zero off the edge): at each node the mean of the geometry's FacetNormal of the facets
        that meet there, weighted by their Gauss–Lobatto weights (assembled as
        ∫_e n·δv ds at the nodal points), then normalised; one normal per node, so the
        constraint θ·n_e = 0 is one condition a node, as a multi-point constraint would be."""
        cache = self._edge_normals
        if name not in cache:
            Vt, _ = self.V.sub(1).collapse()
            form = fem.form(
                ufl.dot(ufl.FacetNormal(self.mesh), ufl.TestFunction(Vt)) * self._edge_ds(name)
            )
            b = fem.assemble_vector(form)
            b.scatter_reverse(dolfinx.la.ScatterMode.add)
            n = fem.Function(Vt, name=f"normal_{name}")
            vals = b.array.reshape(-1, 3)
            size = np.linalg.norm(vals, axis=1)
            on = size > 1e-12 * size.max()
            n.x.array.reshape(-1, 3)[on] = vals[on] / size[on, None]
            n.x.scatter_forward()
            cache[name] = n
        return cache[name]

    def with_twist(self, form, w, v=None):
        """``form`` plus the twist penalty (:meth:`twist_form`) of the hard curved edges."""
        pen = self.twist_form(w, v)
        return form if pen is None else form + pen

    @staticmethod
    def _rotation(w):
        """θ of a mixed argument (trial, test, Function) or of a (u, θ) tuple."""
        return w[1] if isinstance(w, tuple) else ufl.split(w)[1]

    def make_point_bcs(self, point_supports) -> list:
        """Dirichlet conditions at single nodes: each table's ``position`` must be a mesh vertex
        (within 1 % of the mean cell size), its other keys a condition of
        :func:`~fsi.structure.supports.parse` (a plane kind with its normal)."""
        if not point_supports:
            return []
        msh = self.mesh
        nv = msh.topology.index_map(0).size_local
        xv = dolfinx.mesh.compute_midpoints(msh, 0, np.arange(nv, dtype=np.int32))
        bcs = []
        for k, table in enumerate(point_supports):
            cond = {key: v for key, v in table.items() if key != "position"}
            try:
                spec = parse(cond, point=True)
            except SupportError as err:
                raise ValueError(f"point support {k}: {err}") from None
            p = np.asarray(table["position"], float)
            d = np.linalg.norm(xv - p, axis=1)
            v = int(np.argmin(d))
            if d[v] > 0.01 * self.h:
                raise ValueError(
                    f"point support {k}: no mesh node at {list(p)} (the nearest is "
                    f"{list(np.round(xv[v], 6))}, {d[v]:.3g} m away)"
                )
            ent = np.array([v], dtype=np.int32)
            bcs += self._fix(ent, 0, spec.u, dim=0) + self._fix(ent, 1, spec.rotation, dim=0)
        return bcs

    # ---- assembly and solves -----------------------------------------------------------
    def form(self, name: str) -> fem.FormMetaClass:
        """The compiled form ``name`` ("stiffness" or "mass"), compiled once per model."""
        f = self._forms.get(name)
        if f is None:
            ufl_form = {"stiffness": self.stiffness_form, "mass": self.mass_form}[name]()
            f = self._forms[name] = fem.form(ufl_form)
        return f

    @staticmethod
    def _compiled(form) -> fem.FormMetaClass:
        return form if isinstance(form, fem.FormMetaClass) else fem.form(form)

    def assemble_matrix(self, form, diagonal: float = 1.0, bcs=None) -> PETSc.Mat:
        """The matrix of ``form`` (a name of :meth:`form`, a compiled or a UFL form) with the
        supports' rows and columns replaced by ``diagonal`` (``bcs`` default: the supports)."""
        form = self.form(form) if isinstance(form, str) else self._compiled(form)
        bcs = self.bcs if bcs is None else bcs
        A = dolfinx.fem.petsc.assemble_matrix(form, bcs=bcs, diagonal=diagonal)
        A.assemble()
        return A

    def assemble_vector(self, form, point_loads=()) -> PETSc.Vec:
        """Load vector with point loads added and the (homogeneous) supports applied."""
        b = dolfinx.fem.petsc.assemble_vector(self._compiled(form))
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        for dof, value in point_loads:
            b.setValue(dof, value, addv=PETSc.InsertMode.ADD_VALUES)
        b.assemble()
        dolfinx.fem.petsc.set_bc(b, self.bcs)
        return b

    def solver(self, A: PETSc.Mat, prefix: str = "fsi_static_") -> PETSc.KSP:
        """A direct (LU, MUMPS) solver with the options prefix ``prefix``
        (:mod:`fsi.structure.linear_solvers`); the factorisation is kept for repeated solves."""
        return direct_solver(A, prefix)

    def function(self, name: str = "w") -> fem.Function:
        return fem.Function(self.V, name=name)

    def solve_static(self, L, point_loads=(), steps: int = 10) -> fem.Function:
        """Static solve; returns the mixed Function (u, θ). Linear: K w = f (KSP prefix
        ``fsi_static_``; a failed solve raises with its reason). Nonlinear: Newton on
        f_int(w) = λ f with λ = 1/steps, 2/steps, ..., 1 (cut back on divergence); the
        records of the increments are kept in ``self.newton_records``."""
        if self.nonlinear:
            s, w = self.newton(L, point_loads, **getattr(self, "newton_options", {}))
            self.newton_records = s.solve(np.linspace(0, 1, steps + 1)[1:], 1.0 / steps)
            s.destroy()
            return w
        K = self.assemble_matrix("stiffness")
        b = self.assemble_vector(L, point_loads)
        w = self.function("static")
        ksp = self.solver(K)
        try:
            checked_solve(ksp, b, w.vector, "linear statics")
        finally:
            ksp.destroy()
            K.destroy()
            b.destroy()
        w.x.scatter_forward()
        return w

    # ---- post-processing ---------------------------------------------------------------
    def num_dofs(self) -> int:
        im = self.V.dofmap.index_map
        return im.size_global * self.V.dofmap.index_map_bs

    def translation(self, direction: str) -> fem.Function:
        """A mixed Function holding a unit rigid translation along ``direction`` (θ = 0)."""
        f = fem.Function(self.V)
        Vu, dmap = self.V.sub(0).sub(self.components[direction]).collapse()
        f.x.array[np.asarray(dmap)] = 1.0
        return f

    def nearest_dof(self, point, component: int, sub: int = 0) -> int:
        """Mixed-space dof of ``component`` of u (sub 0) or θ (sub 1) at the node nearest point."""
        Vs, dmap = self.V.sub(sub).sub(component).collapse()
        X = Vs.tabulate_dof_coordinates()
        i = int(np.argmin(np.linalg.norm(X - np.asarray(point, float), axis=1)))
        return int(np.asarray(dmap)[i])

    def _cells_at(self, points: np.ndarray) -> list[np.ndarray]:
        """For each point, every cell that contains it (all cells around a vertex or an edge)."""
        msh = self.mesh
        tree = dolfinx.geometry.BoundingBoxTree(msh, msh.topology.dim, padding=1e-8 * self.h)
        cand = dolfinx.geometry.compute_collisions(tree, points)
        x, dm = msh.geometry.x, msh.geometry.dofmap
        out = []
        for i, p in enumerate(points):
            cs = [
                c
                for c in cand.links(i)
                if np.linalg.norm(dolfinx.geometry.compute_distance_gjk(p, x[dm.links(c)]))
                < 1e-8 * self.h
            ]
            out.append(np.array(cs, dtype=np.int32))
        return out

    def evaluate(self, f: fem.Function, points) -> np.ndarray:
        """Values of Function ``f`` at points (M,3), averaged over the cells touching a point."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        cells = self._cells_at(points)
        out = []
        for i, p in enumerate(points):
            cs = cells[i]
            if len(cs) == 0:
                raise ValueError(f"point {p} is not on the shell mesh")
            vals = [np.atleast_1d(f.eval(p[None, :], np.array([c], dtype=np.int32))) for c in cs]
            out.append(np.mean(vals, axis=0))
        return np.array(out)

    def interpolate(self, expr, space) -> fem.Function:
        f = fem.Function(space)
        f.interpolate(fem.Expression(expr, space.element.interpolation_points()))
        return f

    def resultants(self, w: fem.Function, family: str = "DG", degree: int = 0) -> dict:
        """Stress resultants in the local cell frame (e1, e2; e3 the normal, see
        :mod:`~fsi.structure.kinematics`) as Functions with 3 components each:
        N = (N11, N22, N12) [N/m], M = (M11, M22, M12) [N m/m], Q = (Q1, Q2, 0) [N/m]."""
        N, M, Q, _ = self.stresses(w)
        W = fem.VectorFunctionSpace(self.mesh, (family, degree), dim=3)
        out = {}
        for name, S in (("membrane_forces", N), ("bending_moments", M)):
            out[name] = self.interpolate(ufl.as_vector([S[0, 0], S[1, 1], S[0, 1]]), W)
        out["shear_forces"] = self.interpolate(ufl.as_vector([Q[0], Q[1], 0 * Q[0]]), W)
        for k, f in out.items():
            f.name = k
        return out

    def normal_at(self, point) -> np.ndarray:
        """The unit normal e3 of the cell nearest ``point``."""
        _, _, n, mid = cell_frames(self.sm)
        c = int(np.argmin(np.linalg.norm(mid - np.asarray(point, float), axis=1)))
        return n[c]

    def output_functions(self, w) -> list:
        """P1 displacement and rotation, and the stress resultants of ``w``, for XDMF; with a
        plastic section, its equivalent plastic strain (P1, committed state:
        :meth:`~fsi.structure.plastic_shell.PlasticShell.equivalent_plastic_strain`).

        DOLFINx 0.5 writes a vector DG0 Function on this mesh as node data, taking one
        arbitrary cell's value at each vertex. So each resultant is written as a P1 field:
        at a vertex, the mean of its DG0 (cell) values over the cells around that vertex."""
        V1 = fem.VectorFunctionSpace(self.mesh, ("Lagrange", 1), dim=3)
        u1 = fem.Function(V1, name="displacement")
        th1 = fem.Function(V1, name="rotation")
        u1.interpolate(w.sub(0))
        th1.interpolate(w.sub(1))
        means = [vertex_mean(f, V1) for f in self.resultants(w).values()]
        if self.plastic is not None:
            means.append(self.plastic.equivalent_plastic_strain())
        if not self.curved:
            return [u1, th1, *means, self.e1, self.e2, self.e3]
        frame = [self.interpolate(e, V1) for e in (self.e1, self.e2, self.e3)]
        for k, f in enumerate(frame):
            f.name = f"e{k + 1}"
        return [u1, th1, *means, *frame]

    def deflection(self, w: fem.Function, points) -> np.ndarray:
        """Displacement vectors u at points (M,3)."""
        return self.evaluate(w.sub(0).collapse(), points)
