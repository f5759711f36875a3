"""Shell meshes with gmsh: rectangular plates, folded (L) panels, tank walls and curved shells.

Curved shells (:func:`cylinder`, :func:`cylindrical_panel`, :func:`hemisphere`) are meshed with
quadratic cells (gmsh ``setOrder(2)``: 9-node quadrilaterals / 6-node triangles whose nodes lie
on the exact surface), so the shell frame of :mod:`fsi.structure.kinematics` follows the
curvature (the director is the geometry normal, of the order the mesh carries). Their edges are
curved (tangent and normal axes -1): every support applies, the hard simple support by the
twist penalty of :meth:`fsi.structure.shell.ShellModel.twist_form` (its in-plane normal taken
from the geometry) instead of the Dirichlet condition of an axis-aligned edge.
``write_msh`` keeps the gmsh model of the last mesh built and writes it to a ``.msh`` file (the
scripts of the top-level ``meshes/`` folder use it).

Every mesh is a surface (2D cells) embedded in 3D (``gdim = 3``), built with the gmsh Python API
as a transfinite (structured) mesh so that the element counts of the scene are met exactly,
recombined into quadrilaterals or left as triangles, and read into DOLFINx with
``dolfinx.io.gmshio.model_to_mesh``. Edges carry gmsh physical groups, so supports are set by
name: a :class:`ShellMesh` holds the DOLFINx mesh, the facet tags, ``edges`` (name -> tag) and,
per edge, its tangent and in-plane normal axis, or -1 where the edge is not axis-aligned (the
hard simply supported condition fixes the rotation about the in-plane edge normal: by a
Dirichlet condition on that axis, else by the twist penalty).

Every cell also gets a reference normal (``normal_ref``): the local frame of a cell
(:mod:`fsi.structure.kinematics`) orients its normal along it, so a pressure has a definite side
(plates: +z; tank walls and the folded L: towards the liquid / inside).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import dolfinx
import dolfinx.io.gmshio
import numpy as np
from mpi4py import MPI

AXES = {"x": 0, "y": 1, "z": 2}


@dataclass
class EdgeInfo:
    """A named boundary edge: gmsh physical tag, tangent axis and in-plane outward normal axis."""

    tag: int
    tangent: int
    normal: int


@dataclass
class ShellMesh:
    """A DOLFINx surface mesh in 3D with named edges and a per-cell reference normal."""

    mesh: dolfinx.mesh.Mesh
    facet_tags: dolfinx.mesh.MeshTags
    cell_tags: dolfinx.mesh.MeshTags
    edges: dict[str, EdgeInfo]
    normal_ref: Callable[[np.ndarray], np.ndarray]  # (N,3) cell midpoints -> (N,3) directions
    e1_ref: Callable[[np.ndarray], np.ndarray]  # preferred in-plane first local direction
    cell: str = "quadrilateral"
    info: dict = field(default_factory=dict)

    def facets(self, name: str) -> np.ndarray:
        """Indices of the facets (lines) of edge ``name``."""
        return self.facet_tags.find(self.edges[name].tag)


def cell_nodes(msh) -> np.ndarray:
    """Geometry node indices of each local cell, shape (num_cells, nodes per cell), in DOLFINx
    vertex order (triangles 0,1,2; quadrilaterals 0,1,2,3 in tensor order; intervals 0,1)."""
    dm = msh.geometry.dofmap
    nc = msh.topology.index_map(msh.topology.dim).size_local
    return dm.array.reshape(-1, len(dm.links(0)))[:nc]


def constant_direction(v) -> Callable[[np.ndarray], np.ndarray]:
    """A reference-direction field (N,3) -> (N,3) that is the unit vector along ``v`` everywhere."""
    v = np.asarray(v, dtype=float) / np.linalg.norm(v)
    return lambda x: np.tile(v, (len(x), 1))


#: unit normal of each tank wall pointing into the tank (towards the liquid)
INWARD = {
    "x-": (1.0, 0.0, 0.0),
    "x+": (-1.0, 0.0, 0.0),
    "y-": (0.0, 1.0, 0.0),
    "y+": (0.0, -1.0, 0.0),
}

_GMSH_READY = False


def _gmsh():
    """The gmsh module, initialised once per process (gmsh 4.8 has no ``isInitialized``)."""
    global _GMSH_READY
    import gmsh

    if not _GMSH_READY:
        gmsh.initialize(readConfigFiles=False)
        _GMSH_READY = True
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.clear()
    return gmsh


def _constrain(gmsh, cell: str, surfaces: list[int]) -> None:
    """Transfinite (structured) surfaces, recombined for quads; then synchronise the model."""
    geo = gmsh.model.geo
    for s in surfaces:
        geo.mesh.setTransfiniteSurface(s)
        if cell == "quadrilateral":
            geo.mesh.setRecombine(2, s)
    geo.synchronize()


_WRITE_TO: list = []  # a path set by write_msh: the next mesh built is also written there


def _finish(gmsh, cell: str, surfaces: list[int], order: int = 1) -> tuple:
    gmsh.model.mesh.generate(2)
    if order > 1:
        gmsh.model.mesh.setOrder(order)
    if _WRITE_TO:
        gmsh.write(str(_WRITE_TO.pop()))
    msh, ct, ft = dolfinx.io.gmshio.model_to_mesh(gmsh.model, MPI.COMM_WORLD, 0, gdim=3)
    gmsh.clear()
    return msh, ct, ft


def write_msh(path, builder, *args, **kw) -> ShellMesh:
    """Build a mesh with ``builder(*args, **kw)`` (a function of this module) and also write
    its gmsh model, physical groups included, to ``path`` (a ``.msh`` file)."""
    _WRITE_TO[:] = [path]
    try:
        return builder(*args, **kw)
    finally:
        _WRITE_TO.clear()


def _check_cell(cell: str) -> None:
    if cell not in ("quadrilateral", "triangle"):
        raise ValueError(f"cell must be 'quadrilateral' or 'triangle', got {cell!r}")


def axis_of(v) -> int:
    """The global axis a vector lies along, −1 where it lies along none."""
    k = int(np.argmax(np.abs(v)))
    return k if np.count_nonzero(np.abs(v) > 1e-12 * np.abs(v[k])) == 1 else -1


def panel(
    origin,
    u_vec,
    v_vec,
    nu: int,
    nv: int,
    cell: str = "quadrilateral",
    edge_names=("v0", "v1", "u0", "u1"),
    normal=None,
) -> ShellMesh:
    """A flat parallelogram panel ``origin + s*u_vec + r*v_vec``, s, r in [0, 1].

    ``nu`` x ``nv`` elements (triangles: each quad split in two). Edges: ``edge_names`` name the
    edges s = 0, s = 1, r = 0, r = 1 in that order. ``normal`` is the reference normal (default
    u_vec x v_vec). An edge along a global axis, in-plane normal along another, records both
    axes (its hard simple support then holds a rotation component by a Dirichlet condition);
    the edges of a panel turned off the axes record −1 (the twist penalty holds it instead,
    ShellModel.twist_form).
    """
    _check_cell(cell)
    o, a, b = (np.asarray(x, dtype=float) for x in (origin, u_vec, v_vec))
    ia, ib = (axis_of(v) for v in (a, b))
    gmsh = _gmsh()
    geo = gmsh.model.geo
    p = [geo.addPoint(*(o + s * a + r * b)) for s, r in ((0, 0), (1, 0), (1, 1), (0, 1))]
    lines = [geo.addLine(p[0], p[1]), geo.addLine(p[1], p[2]), geo.addLine(p[2], p[3])]
    lines.append(geo.addLine(p[3], p[0]))
    loop = geo.addCurveLoop(lines)
    surf = geo.addPlaneSurface([loop])
    for ln, n in zip(lines, (nu, nv, nu, nv), strict=True):
        geo.mesh.setTransfiniteCurve(ln, n + 1)
    _constrain(gmsh, cell, [surf])
    # lines: r=0 (tangent a), s=1 (tangent b), r=1, s=0
    n0, n1, n2, n3 = edge_names
    groups = {n2: (lines[0], ia, ib), n1: (lines[1], ib, ia), n3: (lines[2], ia, ib)}
    groups[n0] = (lines[3], ib, ia)
    edges = {}
    for k, (name, (ln, tan, nrm)) in enumerate(groups.items(), start=1):
        gmsh.model.addPhysicalGroup(1, [ln], k)
        gmsh.model.setPhysicalName(1, k, name)
        edges[name] = EdgeInfo(k, tan, nrm)
    gmsh.model.addPhysicalGroup(2, [surf], 1)
    msh, ct, ft = _finish(gmsh, cell, [surf])
    return ShellMesh(
        msh,
        ft,
        ct,
        edges,
        normal_ref=constant_direction(np.cross(a, b) if normal is None else normal),
        e1_ref=constant_direction(a),
        cell=cell,
        info={"elements": nu * nv * (1 if cell == "quadrilateral" else 2)},
    )


def rectangle(lx: float, ly: float, nx: int, ny: int, cell: str = "quadrilateral") -> ShellMesh:
    """Plate 0<=x<=lx, 0<=y<=ly in the x-y plane; edges "x0", "x1", "y0", "y1"; normal +z."""
    return panel(
        (0, 0, 0), (lx, 0, 0), (0, ly, 0), nx, ny, cell, edge_names=("x0", "x1", "y0", "y1")
    )


def folded(lx: float, ly: float, nx: int, ny: int, cell: str = "quadrilateral") -> ShellMesh:
    """Two lx x ly panels meeting at 90 degrees along the edge x = lx (an L-section of wall).

    Panel 1: 0<=x<=lx, 0<=y<=ly, z = 0. Panel 2 (panel 1 rotated 90 degrees up about the edge
    x = lx): x = lx, 0<=y<=ly, 0<=z<=lx. Conforming at the fold. Edges: "x0" (x = 0, panel 1),
    "z1" (z = lx, panel 2), "y0" and "y1" (both panels). Reference normals point inside the L
    (panel 1: +z, panel 2: -x), so a positive pressure on the inside pushes both panels outward.
    """
    _check_cell(cell)
    gmsh = _gmsh()
    geo = gmsh.model.geo
    pts = [(0, 0, 0), (lx, 0, 0), (lx, ly, 0), (0, ly, 0), (lx, 0, lx), (lx, ly, lx)]
    p = [geo.addPoint(*x) for x in pts]
    l01, l12, l23, l30 = (geo.addLine(p[i], p[j]) for i, j in ((0, 1), (1, 2), (2, 3), (3, 0)))
    l14, l45, l52 = (geo.addLine(p[i], p[j]) for i, j in ((1, 4), (4, 5), (5, 2)))
    s1 = geo.addPlaneSurface([geo.addCurveLoop([l01, l12, l23, l30])])
    s2 = geo.addPlaneSurface([geo.addCurveLoop([l14, l45, l52, -l12])])
    for ln, n in ((l01, nx), (l23, nx), (l14, nx), (l52, nx)):
        geo.mesh.setTransfiniteCurve(ln, n + 1)
    for ln in (l12, l30, l45):
        geo.mesh.setTransfiniteCurve(ln, ny + 1)
    _constrain(gmsh, cell, [s1, s2])
    groups = {"x0": ([l30], 1, 0), "z1": ([l45], 1, 2), "y0": ([l01, l14], -1, 1)}
    groups["y1"] = ([l23, l52], -1, 1)
    groups["fold"] = ([l12], 1, 0)
    edges = {}
    for k, (name, (lns, tan, nrm)) in enumerate(groups.items(), start=1):
        gmsh.model.addPhysicalGroup(1, lns, k)
        gmsh.model.setPhysicalName(1, k, name)
        edges[name] = EdgeInfo(k, tan, nrm)  # tangent -1: mixed (edges y0/y1 tangent x or z)
    gmsh.model.addPhysicalGroup(2, [s1], 1)
    gmsh.model.addPhysicalGroup(2, [s2], 2)
    msh, ct, ft = _finish(gmsh, cell, [s1, s2])
    tol = 1e-9 * lx

    def normal_ref(x):
        out = np.zeros((len(x), 3))
        on2 = x[:, 2] > tol
        out[~on2, 2] = 1.0
        out[on2, 0] = -1.0
        return out

    def e1_ref(x):
        out = np.zeros((len(x), 3))
        on2 = x[:, 2] > tol
        out[~on2, 0] = 1.0
        out[on2, 2] = 1.0
        return out

    return ShellMesh(
        msh,
        ft,
        ct,
        edges,
        normal_ref,
        e1_ref,
        cell,
        {"elements": 2 * nx * ny * (1 if cell == "quadrilateral" else 2)},
    )


def wall_counts(width: float, height: float, elements: int) -> tuple[int, int]:
    """Element counts (n_width, n_height) with n_w*n_h close to ``elements``, cells near square."""
    nw = max(1, round(np.sqrt(elements * width / height)))
    nh = max(1, round(elements / nw))
    return int(nw), int(nh)


def tank_wall(
    side: str,
    length: float,
    width: float,
    height: float,
    elements: int = 160,
    cell: str = "quadrilateral",
    counts: tuple[int, int] | None = None,
    offset: float = 0.0,
) -> ShellMesh:
    """One tank wall (tank 0<=x<=length, 0<=y<=width, 0<=z<=height) as a flat panel.

    ``offset``: the mid-surface lies that far outside the tank's inner face (t/2 for a coupled
    wall, whose wet face is then the inner face).

    ``side`` in "x-", "x+", "y-", "y+". Edges "bottom", "top", "left", "right" (left/right are
    the vertical edges at the lower/upper horizontal coordinate). Reference normal points into
    the tank, so a positive (liquid) pressure pushes the wall outward. ``elements`` is the
    approximate element count (quadrilaterals; the paper uses 160 a wall) unless ``counts``
    = (n_horizontal, n_vertical) is given.
    """
    if side not in INWARD:
        raise ValueError(f"side must be one of x-, x+, y-, y+, got {side!r}")
    span = width if side[0] == "x" else length
    nh_, nv_ = counts if counts is not None else wall_counts(span, height, elements)
    if side[0] == "x":
        origin, u_vec = (0.0 if side == "x-" else length, 0, 0), (0, width, 0)
    else:
        origin, u_vec = (0, 0.0 if side == "y-" else width, 0), (length, 0, 0)
    origin = np.asarray(origin, float) - offset * np.asarray(INWARD[side])
    sm = panel(
        origin,
        u_vec,
        (0, 0, height),
        nh_,
        nv_,
        cell,
        edge_names=("left", "right", "bottom", "top"),
        normal=INWARD[side],
    )
    sm.info.update({"side": side, "counts": (nh_, nv_), "span": span, "height": height})
    return sm


def tank_bottom(
    length: float,
    width: float,
    elements: int = 160,
    cell: str = "quadrilateral",
    offset: float = 0.0,
) -> ShellMesh:
    """The bottom of the tank as a flat panel at z = -offset, normal +z (into the tank).

    Edges "left"/"right" at x = 0 / length, "bottom"/"top" at y = 0 / width."""
    nx, ny = wall_counts(length, width, elements)
    sm = panel(
        (0.0, 0.0, -offset),
        (length, 0, 0),
        (0, width, 0),
        nx,
        ny,
        cell,
        edge_names=("left", "right", "bottom", "top"),
        normal=(0.0, 0.0, 1.0),
    )
    sm.info.update({"side": "bottom", "counts": (nx, ny), "span": length, "height": width})
    return sm


def from_file(path, normal=(0.0, 0.0, 1.0), e1=(1.0, 0.0, 0.0)) -> ShellMesh:
    """Read a gmsh ``.msh`` surface mesh; named 1D physical groups become edges.

    ``normal`` is the reference normal (the pressure side): a vector, or a callable
    (N,3) points -> (N,3) directions for a curved mesh (e.g. ``_radial(-1.0)``, towards the z
    axis: a constant direction would flip half of a cylinder). A mesh of geometric order 2 is
    curved (the director follows its geometry). An edge whose facets all run along
    one global axis, on a flat region whose normal is a global axis, gets its tangent and
    in-plane normal axes (its hard simple support a Dirichlet condition); otherwise they are
    -1 (the hard simple support then the twist penalty of
    :meth:`~fsi.structure.shell.ShellModel.twist_form`).
    """
    global _GMSH_READY
    gmsh = _gmsh()
    try:
        gmsh.open(str(path))
    except Exception:  # gmsh keeps a half-read model that breaks later meshes: start afresh
        gmsh.finalize()
        _GMSH_READY = False
        raise
    groups = {}
    for dim, tag in gmsh.model.getPhysicalGroups(1):
        groups[gmsh.model.getPhysicalName(dim, tag) or f"edge{tag}"] = tag
    msh, ct, ft = dolfinx.io.gmshio.model_to_mesh(gmsh.model, MPI.COMM_WORLD, 0, gdim=3)
    gmsh.clear()
    field = normal if callable(normal) else None
    n = np.array([0.0, 0.0, 1.0]) if field else np.asarray(normal, float) / np.linalg.norm(normal)
    msh.topology.create_connectivity(1, 0)
    f2v = msh.topology.connectivity(1, 0)
    x = msh.geometry.x
    # geometry node of each topology vertex
    msh.topology.create_connectivity(2, 0)
    c2v = msh.topology.connectivity(2, 0)
    v2x = np.zeros(msh.topology.index_map(0).size_local, dtype=np.int64)
    for c in range(msh.topology.index_map(2).size_local):
        v2x[c2v.links(c)] = msh.geometry.dofmap.links(c)[: len(c2v.links(c))]
    edges = {}
    for name, tag in groups.items():
        facets = ft.find(tag)
        tan, nrm = -1, -1
        if len(facets):
            d = np.array([x[v2x[f2v.links(f)[1]]] - x[v2x[f2v.links(f)[0]]] for f in facets])
            d /= np.linalg.norm(d, axis=1)[:, None]
            ax = int(np.argmax(np.abs(d[0])))
            nax = int(np.argmax(np.abs(n)))
            axis_aligned = np.allclose(np.abs(d[:, ax]), 1.0) and np.isclose(abs(n[nax]), 1.0)
            if field is None and axis_aligned and ax != nax:
                tan, nrm = ax, 3 - ax - nax
        edges[name] = EdgeInfo(tag, tan, nrm)
    return ShellMesh(
        msh,
        ft,
        ct,
        edges,
        field or constant_direction(n),
        constant_direction(e1),
        msh.topology.cell_name(),
    )


def line(p0, p1, n: int, end_names=("start", "end"), normal=(1.0, 0.0, 0.0)) -> ShellMesh:
    """A straight interval mesh p0 -> p1 with ``n`` cells, embedded in 3D (a 2D-scene beam).

    The two end vertices are tagged ``end_names`` (1, 2); ``normal`` is the in-plane (x–z)
    reference normal. Built directly with ``dolfinx.mesh.create_mesh`` (no gmsh needed).
    """
    return polyline([p0, p1], n, end_names, normal)


def polyline(points, n: int, end_names=("start", "end"), normal=(1.0, 0.0, 0.0)) -> ShellMesh:
    """A chain of straight segments through ``points`` (``n`` cells each, rigidly joined) for
    a 2D beam: a frame or an arch of chords. Ends tagged ``end_names``; ``normal`` as in
    :func:`line`."""
    import ufl

    pts = [np.asarray(p, float) for p in points]
    s = np.linspace(0.0, 1.0, n + 1)[:-1, None]
    x = np.concatenate([a + s * (b - a) for a, b in zip(pts[:-1], pts[1:], strict=True)])
    x = np.concatenate([x, pts[-1][None]])
    nc = len(x) - 1
    cells = np.stack([np.arange(nc), np.arange(1, nc + 1)], axis=1).astype(np.int64)
    cell = ufl.Cell("interval", geometric_dimension=3)
    domain = ufl.Mesh(ufl.VectorElement("Lagrange", cell, 1, dim=3))
    msh = dolfinx.mesh.create_mesh(MPI.COMM_WORLD, cells, x, domain)
    p0, p1 = pts[0], pts[-1]
    v0 = dolfinx.mesh.locate_entities_boundary(
        msh, 0, lambda y: np.isclose(np.linalg.norm(y.T - p0, axis=1), 0.0)
    )
    v1 = dolfinx.mesh.locate_entities_boundary(
        msh, 0, lambda y: np.isclose(np.linalg.norm(y.T - p1, axis=1), 0.0)
    )
    idx = np.concatenate([v0, v1]).astype(np.int32)
    val = np.concatenate([np.full(len(v0), 1), np.full(len(v1), 2)]).astype(np.int32)
    order = np.argsort(idx)
    ft = dolfinx.mesh.meshtags(msh, 0, idx[order], val[order])
    ncl = msh.topology.index_map(1).size_local
    ct = dolfinx.mesh.meshtags(msh, 1, np.arange(ncl, dtype=np.int32), np.ones(ncl, np.int32))
    edges = {end_names[0]: EdgeInfo(1, -1, -1), end_names[1]: EdgeInfo(2, -1, -1)}
    return ShellMesh(
        msh,
        ft,
        ct,
        edges,
        constant_direction(normal),
        constant_direction(p1 - p0),
        "interval",
        {"elements": nc},
    )


def _radial(sign: float) -> Callable[[np.ndarray], np.ndarray]:
    """Unit radial direction about the z axis (sign -1: towards the axis)."""

    def f(x):
        r = np.array(x, dtype=float)
        r[:, 2] = 0.0
        n = np.linalg.norm(r, axis=1)
        out = np.zeros_like(r)
        ok = n > 1e-12
        out[ok] = sign * r[ok] / n[ok, None]
        out[~ok, 2] = 1.0
        return out

    return f


def _groups(gmsh, named: dict[str, list[int]], surfaces: list[int]) -> dict[str, EdgeInfo]:
    edges = {}
    for k, (name, lines) in enumerate(named.items(), start=1):
        gmsh.model.addPhysicalGroup(1, lines, k)
        gmsh.model.setPhysicalName(1, k, name)
        edges[name] = EdgeInfo(k, -1, -1)
    gmsh.model.addPhysicalGroup(2, surfaces, 1)
    return edges


def _arcs(geo, radius: float, phi0: float, phi1: float, z: float, n: int) -> list[int]:
    """Circle arcs at height z from angle phi0 to phi1 (each at most 90 degrees), with n
    elements in all; returns the arc tags."""
    k = max(1, int(np.ceil((phi1 - phi0) / (np.pi / 2) - 1e-9)))
    if n % k:
        raise ValueError(f"the circumferential element count {n} must be a multiple of {k}")
    c = geo.addPoint(0, 0, z)
    phis = np.linspace(phi0, phi1, k + 1)
    full = np.isclose(phi1 - phi0, 2 * np.pi)
    pts = [
        geo.addPoint(radius * np.cos(a), radius * np.sin(a), z)
        for a in phis[: k if full else k + 1]
    ]
    if full:
        pts.append(pts[0])
    arcs = [geo.addCircleArc(pts[i], c, pts[i + 1]) for i in range(k)]
    for a in arcs:
        geo.mesh.setTransfiniteCurve(a, n // k + 1)
    return arcs


def _curve_at_angle(gmsh, curves, phi: float) -> int:
    """The curve of ``curves`` whose bounding-box centre lies at the polar angle ``phi``."""

    def gap(c):
        x0, y0, _, x1, y1, _ = gmsh.model.getBoundingBox(1, c)
        a = np.arctan2(0.5 * (y0 + y1), 0.5 * (x0 + x1))
        return abs(np.angle(np.exp(1j * (a - phi))))

    return min(curves, key=gap)


def cylindrical_panel(
    radius: float,
    height: float,
    angle: float,
    n_circ: int,
    n_axial: int,
    cell: str = "quadrilateral",
    inward: bool = True,
    grading: float = 1.0,
    start: float | None = None,
    axis: str = "z",
) -> ShellMesh:
    """A cylindrical panel r = radius, 0 <= z <= height, start <= φ <= start + angle (radians,
    angle <= 2π; φ from the x axis; ``start`` default -angle/2), ``n_circ`` x ``n_axial``
    quadratic cells. Edges "bottom", "top", and for a panel (angle < 2π) "side0" (φ = start +
    angle), "side1" (φ = start). Reference normal: towards the axis (``inward``, the liquid
    side of a tank) or outward. ``grading``: the ratio of the top cell height to the bottom
    one (geometric; > 1 refines towards the base, where a clamped tank wall has its bending
    boundary layer). ``axis = "x"``: the panel turned as a roof (:func:`axis_along_x`).
    """
    _check_cell(cell)
    if not 0 < angle <= 2 * np.pi + 1e-12:
        raise ValueError(f"angle must be in (0, 2π], got {angle}")
    full = np.isclose(angle, 2 * np.pi)
    start = -angle / 2 if start is None else start
    gmsh = _gmsh()
    geo = gmsh.model.geo
    arcs = _arcs(geo, radius, start, start + angle, 0.0, n_circ)
    out = geo.extrude([(1, a) for a in arcs], 0, 0, height, *_layers(n_axial, grading))
    # per extruded arc: [top curve, surface, side curve 0, side curve 1]
    tops = [out[4 * i][1] for i in range(len(arcs))]
    surfs = [out[4 * i + 1][1] for i in range(len(arcs))]
    _constrain(gmsh, cell, surfs)
    named = {"bottom": arcs, "top": tops}
    if not full:  # the straight side curves at the two ends of the arcs, found by their angle
        sides = {abs(out[4 * i + j][1]) for i in range(len(arcs)) for j in (2, 3)}
        named["side0"] = [_curve_at_angle(gmsh, sides, start + angle)]
        named["side1"] = [_curve_at_angle(gmsh, sides, start)]
    edges = _groups(gmsh, named, surfs)
    msh, ct, ft = _finish(gmsh, cell, surfs, order=2)
    sm = ShellMesh(
        msh,
        ft,
        ct,
        edges,
        _radial(-1.0 if inward else 1.0),
        constant_direction((0, 0, 1)),
        cell,
        {
            "elements": n_circ * n_axial * (1 if cell == "quadrilateral" else 2),
            "radius": radius,
            "height": height,
            "angle": angle,
            "curved": True,
        },
    )
    if axis == "x":
        return axis_along_x(sm)
    if axis != "z":
        raise ValueError(f"axis must be 'z' or 'x', got {axis!r}")
    return sm


#: the proper rotation (x, y, z) -> (z, -y, x): 180° about (1, 0, 1)/√2
_Z_TO_X = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])


def axis_along_x(sm: ShellMesh) -> ShellMesh:
    """A mesh built about the z axis turned so that its axis is x and its φ = 0 line is on
    top: a point (r cos φ, r sin φ, s) goes to (s, -r sin φ, r cos φ), so a panel becomes a
    roof of span x, φ measured from the crown (z = r), φ > 0 towards y < 0. The
    reference directions turn with it."""
    Q = _Z_TO_X
    x = sm.mesh.geometry.x
    x[:] = x @ Q.T
    normal, e1 = sm.normal_ref, sm.e1_ref
    sm.normal_ref = lambda p: normal(np.asarray(p) @ Q) @ Q.T  # Q is its own inverse
    sm.e1_ref = lambda p: e1(np.asarray(p) @ Q) @ Q.T
    sm.info["axis"] = "x"
    return sm


def _layers(n: int, grading: float) -> tuple:
    """Extrusion layers (numElements, heights, recombine) of n cells graded geometrically."""
    if grading == 1.0:
        return [n], [], True
    q = grading ** (1.0 / max(n - 1, 1))
    z = np.cumsum(q ** np.arange(n))
    return [1] * n, list(z / z[-1]), True


def cylinder(
    radius: float,
    height: float,
    n_circ: int,
    n_axial: int,
    cell: str = "quadrilateral",
    bottom: bool = False,
    roof: bool = False,
    grading: float = 1.0,
) -> ShellMesh:
    """A full cylindrical tank wall r = radius, 0 <= z <= height (axis z), ``n_circ`` (a
    multiple of 4) x ``n_axial`` quadratic cells, reference normal towards the axis (the
    liquid). Edges "bottom" (z = 0) and "top" (z = height). ``bottom`` / ``roof``: a flat plate
    closes z = 0 / z = height (unstructured cells of the wall's size, recombined into
    quadrilaterals; their normals point into the tank); the closed edge is then a fold,
    not a support, and is dropped from the edges. ``grading`` as in :func:`cylindrical_panel`.
    """
    if not (bottom or roof):
        sm = cylindrical_panel(radius, height, 2 * np.pi, n_circ, n_axial, cell, True, grading)
        sm.info["kind"] = "cylinder"
        return sm
    _check_cell(cell)
    gmsh = _gmsh()
    geo = gmsh.model.geo
    arcs = _arcs(geo, radius, 0.0, 2 * np.pi, 0.0, n_circ)
    out = geo.extrude([(1, a) for a in arcs], 0, 0, height, *_layers(n_axial, grading))
    tops = [out[4 * i][1] for i in range(len(arcs))]
    walls = [out[4 * i + 1][1] for i in range(len(arcs))]
    plates = []
    if bottom:
        plates.append(geo.addPlaneSurface([geo.addCurveLoop(arcs)]))
    if roof:
        plates.append(geo.addPlaneSurface([geo.addCurveLoop(tops)]))
    for s_ in walls:
        geo.mesh.setTransfiniteSurface(s_)
    geo.synchronize()
    if cell == "quadrilateral":
        for s_ in walls + plates:
            gmsh.model.mesh.setRecombine(2, s_)
    named = {}
    if not bottom:
        named["bottom"] = arcs
    if not roof:
        named["top"] = tops
    edges = _groups(gmsh, named, walls + plates)
    msh, ct, ft = _finish(gmsh, cell, walls + plates, order=2)
    tol = 1e-6 * radius

    def on_plate(x):  # the flat plates: z = 0 or z = height, inside the rim
        flat = (np.abs(x[:, 2]) < tol) | (np.abs(x[:, 2] - height) < tol)
        return flat & (np.hypot(x[:, 0], x[:, 1]) < radius - tol)

    def normal_ref(x):
        out_ = _radial(-1.0)(x)
        pl = on_plate(x)
        out_[pl] = 0.0
        out_[pl, 2] = np.where(x[pl, 2] < 0.5 * height, 1.0, -1.0)
        return out_

    def e1_ref(x):
        out_ = np.tile([0.0, 0.0, 1.0], (len(x), 1))
        out_[on_plate(x)] = (1.0, 0.0, 0.0)
        return out_

    return ShellMesh(
        msh,
        ft,
        ct,
        edges,
        normal_ref,
        e1_ref,
        msh.topology.cell_name(),
        {"radius": radius, "height": height, "curved": True, "kind": "cylinder"},
    )


def hemisphere(
    radius: float, n: int, cell: str = "quadrilateral", inward: bool = True
) -> ShellMesh:
    """The upper hemisphere |x| = radius, z >= 0, quadratic cells of size about
    π radius / (2 n) (n cells along a meridian; unstructured, recombined for quads). Edge
    "equator" (z = 0). Reference normal towards the centre (``inward``) or outward.
    """
    _check_cell(cell)
    gmsh = _gmsh()
    occ = gmsh.model.occ
    vol = occ.addSphere(0, 0, 0, radius, angle1=0.0)
    occ.synchronize()
    faces = gmsh.model.getBoundary([(3, vol)], oriented=False)
    occ.remove([(3, vol)])
    sphere, disk = None, None
    for dim, tag in faces:
        com = occ.getCenterOfMass(dim, tag)
        if abs(com[2]) < 1e-9 * radius:
            disk = tag
        else:
            sphere = tag
    occ.remove([(2, disk)])
    occ.synchronize()
    eq = [abs(t) for d, t in gmsh.model.getBoundary([(2, sphere)], oriented=False) if d == 1]
    eq = [t for t in eq if abs(occ.getCenterOfMass(1, t)[2]) < 1e-9 * radius]
    h = np.pi * radius / (2 * n)
    if cell == "quadrilateral":  # triangles split into quads (gmsh 4.8's full-quad blossom
        h *= 2  # aborts on a sphere): cells of half the triangle size
        gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 1)
    gmsh.option.setNumber("Mesh.CharacteristicLengthMin", h)
    gmsh.option.setNumber("Mesh.CharacteristicLengthMax", h)
    edges = _groups(gmsh, {"equator": eq}, [sphere])
    try:
        msh, ct, ft = _finish(gmsh, cell, [sphere], order=2)
    finally:
        gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 0)
        gmsh.option.setNumber("Mesh.CharacteristicLengthMin", 0)
        gmsh.option.setNumber("Mesh.CharacteristicLengthMax", 1e22)
    sign = -1.0 if inward else 1.0

    def normal_ref(x):
        return sign * x / np.linalg.norm(x, axis=1)[:, None]

    def e1_ref(x):  # the circumferential direction; +x on the axis (the pole)
        r = np.hypot(x[:, 0], x[:, 1])
        out_ = np.tile([1.0, 0.0, 0.0], (len(x), 1))
        ok = r > 1e-9 * radius
        out_[ok, 0], out_[ok, 1] = -x[ok, 1] / r[ok], x[ok, 0] / r[ok]
        return out_

    return ShellMesh(
        msh,
        ft,
        ct,
        edges,
        normal_ref,
        e1_ref,
        msh.topology.cell_name(),
        {"radius": radius, "curved": True, "kind": "hemisphere"},
    )


#: a disc's inner square: the radius of its corners over the disc's (the O-grid of :func:`disc`)
DISC_CORE = 0.5


def disc_counts(elements: int) -> tuple[int, int]:
    """(n_circ, n_radial) of a :func:`disc` of about ``elements`` cells near square: m = n_circ/4
    cells along each side of the inner square and along each quarter of the rim, n_radial
    across the ring between them, so that a ring cell's radial size is the mean of the square's
    cell size √2 c R/m and the rim's π R/(2m) (c = ``DISC_CORE``); m² + 4 m n_radial cells."""
    c = DISC_CORE
    per = (1.0 - c) / (0.5 * (np.sqrt(2.0) * c + 0.5 * np.pi))  # n_radial / m
    m = max(2, int(round(np.sqrt(elements / (1.0 + 4.0 * per)))))
    return 4 * m, max(1, int(round(per * m)))


def _disc_geometry(geo, radius, n_circ, n_radial, grading, z) -> tuple[list[int], list[int]]:
    """The O-grid of :func:`disc` in the gmsh geo kernel: (the rim's four arcs, the five
    transfinite surfaces: the inner square, then the ring patches)."""
    if n_circ % 4 or n_circ < 4:
        raise ValueError(f"a disc needs a multiple of 4 cells around its rim, got {n_circ}")
    m = n_circ // 4
    centre = geo.addPoint(0.0, 0.0, z)
    phis = 0.5 * np.pi * np.arange(4)
    inner = [geo.addPoint(DISC_CORE * radius * np.cos(a), DISC_CORE * radius * np.sin(a), z)
             for a in phis]  # fmt: skip
    outer = [geo.addPoint(radius * np.cos(a), radius * np.sin(a), z) for a in phis]
    sides = [geo.addLine(inner[k], inner[(k + 1) % 4]) for k in range(4)]
    arcs = [geo.addCircleArc(outer[k], centre, outer[(k + 1) % 4]) for k in range(4)]
    spokes = [geo.addLine(inner[k], outer[k]) for k in range(4)]  # from the square outwards
    coef = grading ** (-1.0 / max(n_radial - 1, 1))  # cell sizes shrink towards the rim
    for ln in sides + arcs:
        geo.mesh.setTransfiniteCurve(ln, m + 1)
    for ln in spokes:
        geo.mesh.setTransfiniteCurve(ln, n_radial + 1, "Progression", coef)
    surfs = [geo.addPlaneSurface([geo.addCurveLoop(sides)])]
    for k in range(4):
        loop = [spokes[k], arcs[k], -spokes[(k + 1) % 4], -sides[k]]
        surfs.append(geo.addPlaneSurface([geo.addCurveLoop(loop)]))
    return arcs, surfs


def disc(
    radius: float,
    n_circ: int,
    n_radial: int,
    cell: str = "quadrilateral",
    grading: float = 1.0,
    z: float = 0.0,
) -> ShellMesh:
    """A flat disc r <= radius in the plane z = ``z`` (the bottom of a cylindrical tank), normal
    +z (into the tank), edge "rim" (r = radius).

    A structured O-grid of quadratic cells (gmsh ``setOrder(2)``: the rim's nodes lie on the
    circle): an inner square with its corners at r = ``DISC_CORE``·radius on the x and y axes,
    m x m cells (m = n_circ / 4, ``n_circ`` a multiple of 4), and four ring patches of m x
    ``n_radial`` cells between its sides and the rim's quarter arcs. ``grading``: the radial
    size of the ring's innermost cell over its outermost one (geometric; > 1 refines towards
    the rim, where a clamped plate's moment peaks). Triangles: each quadrilateral split in two.
    """
    _check_cell(cell)
    gmsh = _gmsh()
    arcs, surfs = _disc_geometry(gmsh.model.geo, radius, n_circ, n_radial, grading, z)
    _constrain(gmsh, cell, surfs)
    edges = _groups(gmsh, {"rim": arcs}, surfs)
    msh, ct, ft = _finish(gmsh, cell, surfs, order=2)
    m = n_circ // 4
    return ShellMesh(
        msh,
        ft,
        ct,
        edges,
        constant_direction((0.0, 0.0, 1.0)),
        constant_direction((1.0, 0.0, 0.0)),
        cell,
        {
            "elements": (m * m + 4 * m * n_radial) * (1 if cell == "quadrilateral" else 2),
            "radius": radius,
            "rim_cells": n_circ,
            "kind": "disc",
        },
    )


def tank_shell(
    radius: float,
    height: float,
    n_circ: int,
    n_radial: int,
    n_axial: int,
    cell: str = "quadrilateral",
    grading_bottom: float = 1.0,
    grading_wall: float = 1.0,
    z: float = 0.0,
) -> ShellMesh:
    """A cylindrical tank's side wall and flat bottom as one folded shell: the :func:`disc`
    r <= radius in the plane z = ``z`` and the cylinder r = radius from z up to ``height``
    (``n_circ`` x ``n_axial`` cells, ``grading_wall`` as in :func:`cylindrical_panel`), the
    wall extruded from the disc's rim, so the two share the nodes of the junction ring. Edges
    "ring" (the junction, a fold) and "top". Reference normals into the tank: +z on the bottom,
    towards the axis on the wall; e1: x on the bottom, z on the wall."""
    _check_cell(cell)
    gmsh = _gmsh()
    geo = gmsh.model.geo
    arcs, plate = _disc_geometry(geo, radius, n_circ, n_radial, grading_bottom, z)
    out = geo.extrude([(1, a) for a in arcs], 0, 0, height - z, *_layers(n_axial, grading_wall))
    tops = [out[4 * i][1] for i in range(len(arcs))]
    walls = [out[4 * i + 1][1] for i in range(len(arcs))]
    _constrain(gmsh, cell, plate + walls)
    edges = _groups(gmsh, {"ring": arcs, "top": tops}, plate + walls)
    msh, ct, ft = _finish(gmsh, cell, plate + walls, order=2)
    tol = 1e-6 * radius

    def on_bottom(x):  # the disc: its plane, inside the ring
        return (np.abs(x[:, 2] - z) < tol) & (np.hypot(x[:, 0], x[:, 1]) < radius - tol)

    def normal_ref(x):
        out_ = _radial(-1.0)(x)
        b = on_bottom(x)
        out_[b] = (0.0, 0.0, 1.0)
        return out_

    def e1_ref(x):
        out_ = np.tile([0.0, 0.0, 1.0], (len(x), 1))
        out_[on_bottom(x)] = (1.0, 0.0, 0.0)
        return out_

    m = n_circ // 4
    per = 1 if cell == "quadrilateral" else 2
    return ShellMesh(
        msh,
        ft,
        ct,
        edges,
        normal_ref,
        e1_ref,
        cell,
        {
            "elements": (m * m + 4 * m * n_radial + n_circ * n_axial) * per,
            "radius": radius,
            "height": height,
            "rim_cells": n_circ,
            "curved": True,
            "kind": "tank_shell",
        },
    )
