"""A structure that cannot carry its load: the plastic initial static state under load
stepping, where the walls yield, and the elastic first-yield estimate of ``fsi check``.

Initial static state (:func:`plastic_initial_state`). The liquid at rest is applied in
``structure.numerics.load_steps`` increments λ = 1/n, 2/n, ..., 1 (the static Newton of
:func:`fsi.structure.plastic_shell.solve_static`, which halves an increment that does not
converge). A wall that cannot carry the hydrostatic load ends it one of two ways: Newton fails
at every halving (:class:`~fsi.structure.newton.NewtonDivergence`), or λ stalls below a
requested factor at the collapse plateau, the increments accepted getting ever smaller (the
mechanism's load–deflection curve is flat there). The second is caught by a bound on the
increments accepted in one requested step, ``STALL_INCREMENTS``: a load step of a structure
that carries its load needs a few, at most about 17 after the 8 cuts in a row the solver
allows. Either way :class:`StaticCollapse` is raised, a divergence of the run with the load
factor reached, the part and where it yields (:func:`yielding`); the part's plastic section
keeps the last converged increment (its Newton iterate ``plastic.w`` and the committed
history), which the runner writes as the last good state.

First yield (:func:`first_yield`). The elastic wall under the hydrostatic pressure ρ g (H − z)
of the liquid at rest (a linear static solve of the part as the run builds it, the fluid's
pressure replaced by its value at rest), its peak von Mises stress at the two faces
σ = N/t ± 6 M/t² (Kirchhoff's plate stresses from the resultants of each cell, e.g. Timoshenko
& Woinowsky-Krieger, *Theory of Plates and Shells*, eq. 10.2), against the yield stress σ_y
(the Hill coefficients are not used: the estimate is for isotropic yielding). The resultants
are the cells' (DG0, at the cell midpoints), so the peak at a clamped edge is that of the
first cell's midpoint: an underestimate on a coarse wall mesh (a cantilever strip of 12 cells
under 0.3 m of water: 0.78 of the stress at the clamp). A peak above
σ_y means the hydrostatic initial state is beyond first yield: the wall starts plastic, and
may not carry the liquid at all.
"""

from __future__ import annotations

import numpy as np

from fsi.guard import Diverged

# accepted increments in one requested load step beyond which λ stalls: a step cut back 8 times
# in a row is back at its nominal size after about 16 (the solver doubles it after two easy ones)
STALL_INCREMENTS = 24


class StaticCollapse(Diverged):
    """The initial static state failed (reason "newton"); ``part``: the part that failed, its
    plastic section holding the last converged increment."""


def _collapse(part, lam: float, steps: int, message: str) -> StaticCollapse:
    where = yielding(part)
    err = StaticCollapse(
        "newton",
        f"structure: the wall {part.name!r} cannot carry the liquid at rest: the initial "
        f"static state reached λ = {lam:.4g} of the hydrostatic load (load_steps = {steps}), "
        f"largest equivalent plastic strain {where['max_equivalent_plastic_strain']:.3g} at "
        f"{_fmt(where['position'])} ({100 * where['yielded_fraction']:.0f} % of the wall "
        f"yielded). {message}",
        phase="initial static state",
        part=part.name,
        load_factor=float(lam),
        load_steps=int(steps),
        yielding=where,
        time=0.0,
        step=0,
        last_good_time=0.0,
    )
    err.part = part
    return err


def _fmt(x) -> str:
    return "(" + ", ".join(f"{v:.3g}" for v in x) + ") m"


def plastic_initial_state(part, scene, L, pts):
    """The plastic static state of ``part`` under its load λ (``L``, ``pts``) stepped to 1
    (module docstring); :class:`StaticCollapse` when it cannot be carried."""
    from .newton import NewtonDivergence
    from .plastic_shell import solve_static

    steps = scene.structure.load_steps
    lams = np.linspace(0.0, 1.0, steps + 1)[1:]
    reached = {"lam": 0.0, "since": 0}
    plastic = part.plastic
    commit = plastic.commit

    def counted_commit():
        commit()
        reached["since"] += 1
        if reached["since"] > STALL_INCREMENTS:
            raise NewtonDivergence(
                f"λ stalls: {STALL_INCREMENTS} increments accepted above λ = "
                f"{reached['lam']:.4g} without reaching the next load step"
            )

    def keep(lam, w, record):
        reached["lam"], reached["since"] = lam, 0

    plastic.commit = counted_commit
    try:
        w0, _, solver = solve_static(part.model, plastic, L, lams, pts, callback=keep)
    except NewtonDivergence as err:
        raise _collapse(part, reached["lam"], steps, str(err)) from None
    finally:
        del plastic.commit  # the class's method again
    solver.destroy()
    return w0


def yielding(part) -> dict:
    """Where the plastic part yields (its committed history): the largest equivalent plastic
    strain ε̄p over the quadrature and thickness points, its position, the share of the
    mid-surface points that yielded at some layer, and the bounding box of the points whose
    ε̄p exceeds a tenth of the largest."""
    import ufl
    from dolfinx import fem

    pl = part.plastic
    eb = pl.section.eb_n.max(axis=1)  # (cell, point) rows: the largest over the thickness
    x = fem.Expression(ufl.SpatialCoordinate(pl.model.mesh), pl._pts).eval(pl.cells)
    x = x.reshape(len(pl.cells), pl.n_qp, -1).reshape(-1, x.shape[1] // pl.n_qp)
    x = np.pad(x, ((0, 0), (0, 3 - x.shape[1])))
    k = int(np.argmax(eb))
    out = {
        "max_equivalent_plastic_strain": float(eb[k]),
        "position": [float(v) for v in x[k]],
        "yielded_fraction": float(np.mean(eb > 0)),
    }
    if eb[k] > 0:
        zone = x[eb > 0.1 * eb[k]]
        out["region"] = {"min": zone.min(axis=0).tolist(), "max": zone.max(axis=0).tolist()}
    return out


def first_yield(scene) -> list[dict]:
    """The elastic first-yield estimate (module docstring) of every plastic [[wall]]: its
    peak von Mises stress at rest, where, and the yield stress."""
    from . import loads as loads_mod
    from . import parts as ps

    if scene.fluid is None or scene.tank is None:
        return []
    element = ps.element_name(scene)
    out = []
    joined = ps.joined(scene)  # a cylinder tank's wall and bottom: one shell, named "wall"
    for w in scene.walls:
        sy = w.material.yield_stress
        if sy is None or (joined and w.side == "bottom"):
            continue
        if joined and w.side == "wall":
            bottom = next(b for b in scene.walls if b.side == "bottom")
            part = ps.tank_shell_part(w, bottom, scene, element, fake_fluid=True)
        else:
            build = ps.beam_wall_part if scene.dimension == 2 else ps.wall_part
            part = build(w, scene, element, fake_fluid=True)
        L, pts = loads_mod.load_terms(part.model, part.loads)
        sol = part.model.solve_static(L, pts)
        peak, where = _peak_von_mises(part.model, sol, w.thickness)
        out.append(
            {"wall": w.side, "peak_stress": peak, "position": where, "yield_stress": float(sy)}
        )
    return out


def _peak_von_mises(model, w, t: float) -> tuple[float, list]:
    """max over the cells and the two faces of the plane-stress von Mises stress of
    σ = N/t ± 6 M/t². The beam of a 2D scene is a wide strip in cylindrical bending (ε22 = 0,
    :mod:`fsi.structure.beam`), so σ22 = ν σ11 there and its von Mises stress is
    |σ11| √(1 − ν + ν²), as its plastic section (:mod:`fsi.structure.layered`) and the
    responses (:mod:`fsi.responses`) take it."""
    r = model.resultants(w)  # DG0: one value (block) a cell, in the order of the dofmap
    mesh = model.mesh
    mid = mesh.geometry.x[mesh.geometry.dofmap.array.reshape(-1, _vertices(mesh))].mean(axis=1)

    def per_cell(f):
        bs = f.function_space.dofmap.index_map_bs
        return f.x.array.reshape(-1, bs)[f.function_space.dofmap.list.array]

    if "axial_force" in r:  # a beam: N, M per unit width
        N, M = per_cell(r["axial_force"])[:, 0], per_cell(r["bending_moment"])[:, 0]
        nu = float(model.mat.nu.value)
        s = np.maximum(np.abs(N / t + 6 * M / t**2), np.abs(N / t - 6 * M / t**2))
        s *= np.sqrt(1.0 - nu + nu * nu)
    else:
        N, M = per_cell(r["membrane_forces"]), per_cell(r["bending_moments"])
        s = np.zeros(len(N))
        for sign in (1.0, -1.0):
            sig = N / t + sign * 6 * M / t**2
            a, b, c = sig[:, 0], sig[:, 1], sig[:, 2]
            s = np.maximum(s, np.sqrt(a**2 + b**2 - a * b + 3 * c**2))
    k = int(np.argmax(s))
    return float(s[k]), [float(v) for v in mid[k]]


def _vertices(mesh) -> int:
    return mesh.geometry.dofmap.offsets[1] - mesh.geometry.dofmap.offsets[0]
