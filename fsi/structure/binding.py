"""Spatial points bound to material points of a part (the coupling's kinematics and load
transfer on the structure's side).

A point x is bound to the material point ξ of the mid-surface found by projecting x along the
reference normal n0 (clipped to the part; to a disc's rim radially, :func:`_feet_on_disc`),
and keeps its signed distance d along n0. On a curved part (a cylindrical tank wall, or the
wall and bottom of a tank as one folded shell) ξ is the nearest point of the mid-surface,
x = ξ + d n0(ξ) with n0(ξ) the mesh's own unit normal there (the cross product of the
geometry's tangent vectors at ξ, oriented like its cell's normal): :func:`project_curved`.
It moves with the fibre through ξ: x = x0 + u(ξ) + ℓ θ(ξ) × n0 for a shell (the fibre
displacement u + ζ θ × e3, :mod:`fsi.structure.kinematics`), x0 + U + ℓ β t0 for a beam
(U + ζ β t, :mod:`fsi.structure.beam`), where the lever ℓ = d inside the part's thickness and
ℓ = ±t/2, the nearer face's, beyond it: the fibre ends at the faces. A tank wall's boundary
particles lie behind its wet face, 0.5–2.5 particle spacings out (they fill the kernel
support), so with the lever d they would carry the wall's rotation multiplied by up to
2.5 dx/t (200 on a 10 mm steel wall at dx = 0.83 m): a tangential motion the wall does not
have, which moves the liquid with the lag of a partitioned step and, loaded back by
d n0 × F, hangs the liquid's inertia on the shell's rotational inertia ρs t³/12 by the lever
d². Measured on the coupled steel cylinder (`fsi.studies.cylinder_flexible`, c0 = 1480 m/s,
R/dx = 6, Δt_s = 2e-5 s, at rest): with the lever d the particle-force coupling diverges
within 1 ms and the pressure coupling's breathing grows ×20 in 10 ms; with ℓ the
particle-force coupling's breathing stays below 0.05 mm, a tenth of the static hoop
deflection, over 0.06 s (the pressure coupling still grows, ×2 in 5 ms: `fsi.coupling.scheme`).
Forces F at the points are, by the virtual work F·δx, the consistent nodal loads f_u = Iᵀ F,
f_θ = Iᵀ (ℓ n0 × F) (beam: f_β = Iᵀ (ℓ t0·F)), I being the interpolation matrix of the binding
(:func:`interpolation_matrix`), so the power they put into the structure is exactly Σ F·v of
the points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Binding:
    """Spatial points bound to material points of a part: their reference positions ``x0``
    (M,3), the material points ξ (M,3) on the mid-surface in cells ``cells``, the signed
    distance ``offset`` (M,) along the reference normal ``normal`` (M,3, towards the liquid)
    and the reference tangent ``tangent`` (M,3; the beam's axis), and the ``lever`` (M,) of the
    fibre point it moves with: the offset clipped to the part's half thickness (module
    docstring). A point beyond an edge keeps its tangential distance from ξ and moves with the
    fibre at ξ."""

    part: str
    x0: np.ndarray
    xi: np.ndarray
    cells: np.ndarray
    offset: np.ndarray
    normal: np.ndarray
    tangent: np.ndarray
    lever: np.ndarray
    matrix: object = None  # the sparse interpolation matrix, built on first use


def bind(part, points, offset=None, patch=None) -> Binding:
    """Bind spatial points (M,3) to material points of a part: each is projected along the
    reference normal n0 onto the mid-surface (clipped to the part, so points beyond an edge
    follow the edge) and keeps its signed distance d along n0 (``offset``: given instead, a
    number or (M,) array); on a curved part onto its nearest point, along the local normal
    (:func:`project_curved`). ``patch`` [m]: each point stands for the square of that side
    about its foot (a segment on a beam) and moves with the patch's mean motion
    (:func:`patch_matrix`)."""
    b = _bind(part, points, offset)
    if patch is not None:
        b.matrix = patch_matrix(part, b, patch)
    return b


#: sample points along each side of a point's patch (:func:`patch_matrix`)
PATCH_SAMPLES = 3


def patch_matrix(part, b: Binding, size: float, k: int = PATCH_SAMPLES):
    """The interpolation matrix of points that stand for the square patches of side ``size``
    about their feet (tangents t1 = ``b.tangent``, t2 = n0 × t1; a segment along t1 on a beam):
    the mean of the matrix rows of the patch's k × k sample points, the centres of its k × k
    sub-squares, each found on the mid-surface again (clipped to the part).

    A force F at a point then loads the wall as the traction F/size² spread over the patch
    (midpoint rule), and the point moves with the patch's mean displacement: the transpose of
    that load, so the power Σ F·v is the same on both sides. Why: the boundary particles of a
    tank wall stand a particle spacing apart, and a thin wall's bending length
    √(R t)/(3(1 − ν²))^¼ (0.17 m for the 10 mm steel cylinder of R = 5 m) can be much smaller:
    loaded at the particles' feet, a fine enough shell mesh dimples under each particle and the
    particles, which read the wall at their feet, see the dimples' compliance, not the wall's.
    Measured on that tank coupled at R/dx = 6 (`fsi.studies.cylinder_flexible`, the wall
    load's free vibration after a base pulse): with the particles at their feet 1.6 % below
    the potential flow's impulsive frequency on 40 x 13 cells and 10 % below on 48 x 16 (whose
    nodes stand 0.33 m apart around), with the patches 2.4 % below on 48 x 16; the mean hoop
    force at z = 2 m at rest 10.6 % and 3.1 % above the membrane p R."""
    import scipy.sparse as sp

    s = ((np.arange(k) + 0.5) / k - 0.5) * size
    t1 = b.tangent
    if part.model.cell == "interval":
        shifts = [a * t1 for a in s]
    else:
        t2 = np.cross(b.normal, t1)
        shifts = [a * t1 + c * t2 for a in s for c in s]
    n, npts = len(shifts), len(b.xi)
    samples = _bind(part, np.concatenate([b.xi + d for d in shifts]), 0.0)  # row q·M + i
    matrix = interpolation_matrix(part, samples)  # rows c·(n M) + q·M + i
    ncomp = matrix.shape[0] // (n * npts)
    rows = np.arange(ncomp * npts)
    comp, i = np.divmod(rows, npts)
    cols = comp[:, None] * n * npts + np.arange(n)[None, :] * npts + i[:, None]
    mean = sp.csr_matrix(
        (np.full(cols.size, 1.0 / n), (np.repeat(rows, n), cols.ravel())),
        shape=(ncomp * npts, ncomp * n * npts),
    )
    return (mean @ matrix).tocsr()


def _bind(part, points, offset=None) -> Binding:
    """:func:`bind` of points at their feet."""
    from .meshing import axis_of

    m = part.model
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    x = m.mesh.geometry.x
    n0 = np.asarray(m.normal_at(x[0]), dtype=float)
    if m.cell != "interval":
        nc = m.mesh.topology.index_map(m.mesh.topology.dim).size_local
        normals = np.array([m.normal_at(c) for c in x[:: max(1, len(x) // 50)]])
        if nc and np.abs(normals @ n0).min() < 1.0 - 1e-9:
            return _bind_curved(part, pts, offset)
    d = (pts - x[0]) @ n0
    xi = pts - d[:, None] * n0
    if axis_of(n0) >= 0:  # a part along the axes: its bounding box holds it
        xi = np.clip(xi, x.min(axis=0), x.max(axis=0))
    else:  # a rectangle turned off the axes (an inclined plate): clipped in its own frame
        t = np.asarray(m.sm.e1_ref(x[:1])[0], float)
        frame = np.array([t, np.cross(n0, t)])
        q, qx = (xi - x[0]) @ frame.T, (x - x[0]) @ frame.T
        xi = xi + (np.clip(q, qx.min(axis=0), qx.max(axis=0)) - q) @ frame
    cells = _feet_on_disc(m, xi) if m.sm.info.get("kind") == "disc" else m._cells_at(xi)
    if any(len(c) == 0 for c in cells):
        raise ValueError(f"part {part.name!r}: a bound point found no cell")
    off = d if offset is None else np.broadcast_to(np.asarray(offset, float), d.shape).copy()
    return Binding(
        part.name,
        xi + off[:, None] * n0 + (pts - d[:, None] * n0 - xi),
        xi,
        np.array([c[0] for c in cells], dtype=np.int32),
        off,
        np.tile(n0, (len(xi), 1)),
        np.tile(np.asarray(m.sm.e1_ref(x[:1])[0], float), (len(xi), 1)),
        fibre_lever(part, off),
    )


def _feet_on_disc(m, xi) -> list[np.ndarray]:
    """The cells of the feet ξ (M,3) on a disc (:func:`fsi.structure.meshing.disc`), ξ moved
    in place: a foot beyond the rim is pulled radially onto it; one that then lies in no cell
    (between a rim arc and the hull of its quadratic cell's nodes, the cell search's test) is
    pulled further in to the circle inscribed in the rim's polygon of n vertices, R cos(π/n)
    (a shift of R (1 − cos(π/n)) at most: 0.3 % of R at n = 40)."""
    R, n = m.sm.info["radius"], m.sm.info["rim_cells"]

    def pull(rows, r_max):  # the disc is centred on the z axis
        r = np.hypot(xi[rows, 0], xi[rows, 1])
        xi[rows, :2] *= np.minimum(1.0, r_max / np.where(r > 0, r, 1.0))[:, None]

    pull(slice(None), R)
    cells = m._cells_at(xi)
    lost = np.array([i for i, c in enumerate(cells) if len(c) == 0], dtype=np.int64)
    if len(lost):
        pull(lost, R * np.cos(np.pi / n) * (1.0 - 1e-9))
        for i, c in zip(lost, m._cells_at(xi[lost]), strict=True):
            cells[i] = c
    return cells


def fibre_lever(part, offset: np.ndarray) -> np.ndarray:
    """The lever ℓ of points at signed distances ``offset`` from the mid-surface: the offset
    within ±t/2, the nearer face's ±t/2 beyond (module docstring)."""
    t = part.model.mat.t
    half = 0.5 * float(getattr(t, "value", t))
    return np.clip(offset, -half, half)


def _bind_curved(part, pts, offset) -> Binding:
    """:func:`bind` on a curved part: ξ the nearest point of the mid-surface, n0 its normal
    there, d = (x − ξ)·n0 (``offset`` given: instead); a point whose foot lies beyond an edge
    keeps its tangential remainder x − ξ − d n0, as on a flat part."""
    m = part.model
    xi, cells, n0 = project_curved(m, pts)
    d = np.sum((pts - xi) * n0, axis=1)
    off = d if offset is None else np.broadcast_to(np.asarray(offset, float), d.shape).copy()
    e1 = np.asarray(m.sm.e1_ref(xi), float)
    e1 = e1 - np.sum(e1 * n0, axis=1)[:, None] * n0
    size = np.linalg.norm(e1, axis=1)
    fold = size < 1e-6  # at a fold the reference direction at ξ may be the other cell's normal
    if fold.any():
        from .kinematics import cell_frames

        e1[fold] = cell_frames(m.sm)[0][cells[fold]]
        e1[fold] -= np.sum(e1[fold] * n0[fold], axis=1)[:, None] * n0[fold]
        size[fold] = np.linalg.norm(e1[fold], axis=1)
    e1 /= size[:, None]
    rest = pts - xi - d[:, None] * n0
    lever = fibre_lever(part, off)
    return Binding(part.name, xi + off[:, None] * n0 + rest, xi, cells, off, n0, e1, lever)


#: nearest cells (by centre) searched for each point's foot on a curved part
CANDIDATES = 8


def project_curved(model, points) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(ξ (M,3), cell (M,), unit normal n0 (M,3)) of each point's foot on the curved mid-surface.

    Among the nearest cells by centre, the one whose foot is closest (the nearer centre on a
    tie): the point is first moved onto the cell's chord plane along the plane's normal,
    pulled back to reference coordinates X (the least-squares Newton of the curved cell, which
    does not converge from a kernel support away), clipped to the reference cell, pushed
    forward to q = x(X), and moved again along the normal at q, twice (the orthogonal foot to
    O(h²·|d|/R²)). n0 = ∂x/∂X1 × ∂x/∂X2 at X (central differences of the push-forward), turned
    like the cell's normal. The (point, candidate cell) pairs are taken cell by
    cell, all the points of a cell in one pull-back and push-forward."""
    from scipy.spatial import cKDTree

    from .kinematics import cell_frames
    from .meshing import cell_nodes

    msh, sm = model.mesh, model.sm
    cmap, x = msh.geometry.cmap, msh.geometry.x
    nodes = cell_nodes(msh)
    tri = msh.topology.cell_name() == "triangle"
    _, _, n_cell, centre = cell_frames(sm)
    points = np.asarray(points, dtype=float)
    m, k = len(points), min(CANDIDATES, len(nodes))
    _, near = cKDTree(centre).query(points, k=k)
    near = np.asarray(near).reshape(m, k)
    feet = np.empty((m, k, 3))
    normals = np.empty((m, k, 3))
    dist = np.full((m, k), np.inf)
    flat = near.ravel()
    order = np.argsort(flat, kind="stable")
    cuts = np.flatnonzero(np.diff(flat[order])) + 1
    for pairs in np.split(order, cuts):
        c = flat[pairs[0]]
        p = points[pairs // k]
        q, n, ok = _feet_or_none(cmap, x[nodes[c]], n_cell[c], centre[c], p, tri)
        feet.reshape(-1, 3)[pairs[ok]], normals.reshape(-1, 3)[pairs[ok]] = q[ok], n[ok]
        dist.reshape(-1)[pairs[ok]] = np.linalg.norm(p[ok] - q[ok], axis=1)
    best = np.argmin(dist, axis=1)  # the first of equal distances: the nearer centre
    rows = np.arange(m)
    if not np.all(np.isfinite(dist[rows, best])):
        bad = points[~np.isfinite(dist[rows, best])][0]
        raise ValueError(f"the point {bad.tolist()} found no foot on the curved part")
    xi, n0 = feet[rows, best], normals[rows, best]
    cells = near[rows, best].astype(np.int32)
    # turned like the cell's own normal (oriented by the mesh's reference normal at its centre,
    # `cell_frames`): at a fold the reference normal at ξ may be the other cell's
    n0 *= np.where(np.sum(n0 * n_cell[cells], axis=1) < 0, -1.0, 1.0)[:, None]
    return xi, cells, n0


def _feet_or_none(cmap, g, n, centre, p, triangle: bool):
    """(q, normals, ok) of :func:`_feet` for the points p (N,3) of one cell; ok False where
    the pull-back does not converge (a far cell, whose foot is not that point's). DOLFINx's
    pull-back raises for the whole batch when one point fails and treats each point on its
    own, so the batch is halved until the points that fail stand alone: about 2 log2 N calls
    for a failing point instead of N, and the same feet to the bit."""
    q, nq, ok = np.empty_like(p), np.empty_like(p), np.ones(len(p), dtype=bool)
    try:
        q[:], nq[:] = _feet(cmap, g, n, centre, p, triangle)
    except RuntimeError:
        if len(p) == 1:
            ok[0] = False
        else:
            half = len(p) // 2
            for part in (slice(0, half), slice(half, None)):
                q[part], nq[part], ok[part] = _feet_or_none(cmap, g, n, centre, p[part], triangle)
    return q, nq, ok


def _feet(cmap, g, n, centre, p, triangle: bool) -> tuple[np.ndarray, np.ndarray]:
    """(feet q (N,3), unit normals there (N,3)) of the points p (N,3) on the cell with
    geometry nodes ``g``, chord-plane normal ``n`` and centre ``centre``
    (:func:`project_curved`)."""
    target = p - ((p - centre) @ n)[:, None] * n
    for _ in range(3):
        X = _clip_reference(cmap.pull_back(target, g), triangle)
        q, nq = _foot(cmap, X, g)
        target = p - np.sum((p - q) * nq, axis=1)[:, None] * nq
    return q, nq


def _foot(cmap, X, g, eps: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """(x(X) (N,3), the unit normals there (N,3)) of the cell with geometry nodes ``g``;
    X (N,2)."""
    t = [cmap.push_forward(X + eps * e, g) - cmap.push_forward(X - eps * e, g) for e in np.eye(2)]
    n = np.cross(t[0], t[1])
    return cmap.push_forward(X, g), n / np.linalg.norm(n, axis=1)[:, None]


def _clip_reference(X: np.ndarray, triangle: bool) -> np.ndarray:
    """Reference coordinates (N,2) clipped to the unit square, or to the unit triangle (onto
    its hypotenuse when beyond it)."""
    X = np.clip(X, 0.0, 1.0)
    if triangle:
        s = X.sum(axis=1)
        over = s > 1.0
        Y = np.clip(X[over] - 0.5 * (s[over] - 1.0)[:, None], 0.0, 1.0)
        X[over] = Y / np.maximum(Y.sum(axis=1), 1.0)[:, None]
    return X


def surface_state(part, binding: Binding, state) -> tuple[np.ndarray, np.ndarray | None]:
    """Positions and velocities (M,3) of the bound points for the (d, v) mixed-space arrays
    ``state`` of the part; v None: the positions only (velocities None)."""
    u_d, r_d = _eval_fields(part, state[0], binding)
    u_v, r_v = (None, None) if state[1] is None else _eval_fields(part, state[1], binding)
    d, n0, t0 = binding.lever[:, None], binding.normal, binding.tangent
    if part.model.cell == "interval":  # beam in the x-z plane: U = (u_x, u_z), β scalar

        def plane(u):
            full = np.zeros((len(u), 3))
            full[:, 0], full[:, 2] = u[:, 0], u[:, 1]
            return full

        b = r_d[:, :1]
        if part.model.nonlinear:  # the section turned by β exactly: d (n_β − n0), (B1)
            c, s = np.cos(b), np.sin(b)
            x = binding.x0 + plane(u_d) + d * ((c - 1.0) * n0 + s * t0)
            return x, None if u_v is None else plane(u_v) + d * r_v[:, :1] * (c * t0 - s * n0)
        x = binding.x0 + plane(u_d) + d * b * t0
        return x, None if u_v is None else plane(u_v) + d * r_v[:, :1] * t0
    x = binding.x0 + u_d + d * np.cross(r_d, n0)
    return x, None if u_v is None else u_v + d * np.cross(r_v, n0)


def point_loads(part, binding: Binding, forces) -> tuple[np.ndarray, np.ndarray]:
    """(the consistent nodal loads (mixed-space array) of the forces (M,3) [N] at the bound
    points, their resultant (3,))."""
    if binding.matrix is None:
        binding.matrix = interpolation_matrix(part, binding)
    F = np.asarray(forces, dtype=float)
    d = binding.lever
    if part.model.cell == "interval":
        g = [F[:, 0], F[:, 2], d * np.sum(binding.tangent * F, axis=1)]
    else:
        mom = d[:, None] * np.cross(binding.normal, F)
        g = [F[:, 0], F[:, 1], F[:, 2], mom[:, 0], mom[:, 1], mom[:, 2]]
    return binding.matrix.T @ np.concatenate(g), F.sum(axis=0)


def _eval_fields(part, array: np.ndarray, b: Binding):
    """(u, rotation) at the bound points from a mixed-space array: one sparse product with the
    binding's interpolation matrix."""
    if b.matrix is None:
        b.matrix = interpolation_matrix(part, b)
    vals = (b.matrix @ array).reshape(-1, len(b.xi)).T  # (M, n_u + n_rot)
    nu = len(part.model.components)
    return vals[:, :nu], vals[:, nu:]


def interpolation_matrix(part, b: Binding):
    """The sparse matrix I ((n_u + n_rot)·M × N) with I @ w = every displacement and rotation
    component at the M bound points, for a mixed-space array w of N dofs.

    Built once per binding (DOLFINx 0.5 has no point interpolation matrix): each point is
    pulled back to the reference coordinates X of its cell (cell by cell, all of a cell's
    points in one call), and the basis functions of the collapsed scalar subspaces are
    tabulated there by basix, the element DOLFINx itself builds for the space (the same
    interpolation points; Lagrange without dof transformations, so the tabulated order is the
    cell's dof order). A coupling step then costs one sparse product, not 2(n_u + n_rot)
    `Function.eval` calls."""
    import scipy.sparse as sp

    from .meshing import cell_nodes

    m = part.model
    msh = m.mesh
    npts = len(b.xi)
    gnodes = cell_nodes(msh)
    X = np.empty((npts, msh.topology.dim))
    order = np.argsort(b.cells, kind="stable")
    for ix in np.split(order, np.flatnonzero(np.diff(b.cells[order])) + 1):
        X[ix] = msh.geometry.cmap.pull_back(b.xi[ix], msh.geometry.x[gnodes[b.cells[ix[0]]]])
    subs = [(0, c) for c in range(len(m.components))]
    rot = m.V.sub(1)
    nrot = rot.num_sub_spaces
    subs += [(1, c) for c in range(nrot)] if nrot else [(1, None)]
    rows, cols, vals = [], [], []
    for k, (a, c) in enumerate(subs):
        Vs, smap = (m.V.sub(a) if c is None else m.V.sub(a).sub(c)).collapse()
        phi = _basis(Vs).tabulate(0, X)[0, :, :, 0]  # (M, dofs of a cell)
        dofs = np.asarray(smap)[Vs.dofmap.list.array.reshape(-1, phi.shape[1])[b.cells]]
        keep = phi != 0.0
        rows.append(np.broadcast_to(k * npts + np.arange(npts)[:, None], phi.shape)[keep])
        cols.append(dofs[keep])
        vals.append(phi[keep])
    n = m.V.dofmap.index_map.size_local * m.V.dofmap.index_map_bs
    return sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
        shape=(len(subs) * npts, n),
    )


def _basis(Vs):
    """The basix element of the scalar Lagrange space ``Vs``, checked to be DOLFINx's own."""
    import basix

    e = Vs.ufl_element()
    cell = getattr(basix.CellType, Vs.mesh.topology.cell_name())
    el = basix.create_element(
        basix.ElementFamily.P, cell, e.degree(), basix.LagrangeVariant.gll_warped
    )
    if Vs.element.needs_dof_transformations or not np.allclose(
        el.points, Vs.element.interpolation_points(), rtol=0.0, atol=1e-14
    ):
        raise ValueError(f"the binding tabulates Lagrange elements only, not {e}")
    return el
