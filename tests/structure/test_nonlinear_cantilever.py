"""Large displacements of cantilever strips: the roll-up under an end moment and the dead
end shear against the elastica, for the geometrically exact beam and for the
total-Lagrangian Naghdi shell (a strip of quadratic cells, ν = 0 so the strip is a beam)."""

from __future__ import annotations

import numpy as np
import pytest
import ufl

from fsi.structure import meshing
from fsi.structure.analytic_nonlinear import elastica_tip, end_moment_tip
from fsi.structure.beam import BeamModel
from fsi.structure.loads import zero_load
from fsi.structure.newton import convergence_orders
from fsi.structure.shell import ShellModel

E, T, B = 1.2e6, 0.1, 1.0
EI = E * T**3 / 12 * B


def test_elastica_reference_reproduces_the_published_values():
    # Mattiasson 1981, Table 1: at P L²/EI = 4, -u = 3.2894, w = 6.6996 for L = 10
    mu, w = elastica_tip(10.0, EI, 4.0)
    assert abs(mu - 3.2894) < 1e-4 and abs(w - 6.6996) < 1e-4, (mu, w)


def _tip_error(got, exact) -> float:
    """|tip position error| / |exact tip displacement| (the tests hold it to 1 %)."""
    return float(np.hypot(got[0] - exact[0], got[1] - exact[1]) / np.hypot(*exact))


def _beam(L, n):
    sm = meshing.line((0, 0, 0), (L, 0, 0), n, ("x0", "x1"), normal=(0, 0, 1))
    return BeamModel(
        sm, E, 0.0, 1.0, T, element="reduced", supports={"x0": "clamped"}, geometry="nonlinear"
    )


def _strip(L, n):
    sm = meshing.rectangle(L, B, n, 1, "quadrilateral")
    m = ShellModel(
        sm, E, 0.0, 1.0, T, element="reduced", supports={"x0": "clamped"}, geometry="nonlinear"
    )
    ds = ufl.ds(domain=m.mesh, subdomain_data=sm.facet_tags, subdomain_id=sm.edges["x1"].tag)
    return m, ds


def _run(model, L, lam_targets, increment, load=None, point_loads=()):
    solver, w = model.newton(load if load is not None else zero_load(model), point_loads)
    out = []

    def record(lam, w, rec):
        u = model.deflection(w, np.array([[L, 0.5 * B if model.cell != "interval" else 0, 0]]))
        out.append((lam, -u[0, 0], u[0, 2], rec))

    records = solver.solve(lam_targets, increment, callback=record)
    return out, records


@pytest.mark.parametrize("kind", ["beam", "shell"])
def test_end_moment_rolls_the_strip_into_a_circle(kind):
    # exact: -u = L - sin θ/κ, w = (1 - cos θ)/κ, θ = 2π M/M_max, κ = θ/L (a circle arc)
    L = 12.0
    Mmax = 2 * np.pi * EI / L
    if kind == "beam":
        m = _beam(L, 16)
        dof = m.nearest_dof((L, 0, 0), 0, sub=1)
        # β > 0 turns the normal z towards +x: the strip curls up (w > 0) under -β
        out, recs = _run(m, L, [0.25, 0.5, 0.75, 1.0], 0.125, point_loads=[(dof, -Mmax)])
    else:
        m, ds = _strip(L, 16)
        _, dth = ufl.split(ufl.TestFunction(m.V))
        # a fibre moves by ζ θ × e3: θ_y < 0 tilts it towards -x, the strip curls up
        out, recs = _run(m, L, [0.25, 0.5, 0.75, 1.0], 0.05, load=-(Mmax / B) * dth[1] * ds)
    for lam, mu, w, _ in out:
        exact = end_moment_tip(L, EI, lam * Mmax)
        err = _tip_error((mu, w), exact)
        assert err < 0.01, f"{kind} M/Mmax = {lam}: tip ({mu:.4f}, {w:.4f}) vs {exact}: {err:.2%}"
    its = [r.iterations for r in recs]
    print(f"{kind}: Newton iterations per increment {its}")
    assert max(its) <= 15, its
    assert max(convergence_orders(recs[-1].residuals)) > 1.5, recs[-1].residuals


@pytest.mark.parametrize("kind", ["beam", "shell"])
def test_dead_end_shear_follows_the_elastica(kind):
    # reference: the inextensible elastica, solved in fsi.structure.analytic_nonlinear; the
    # model is extensible and shear-deformable, but P/EA ~ 3e-5: within 1 %
    L, P = 10.0, 4.0
    if kind == "beam":
        m = _beam(L, 10)
        dz = m.nearest_dof((L, 0, 0), 1)
        out, _ = _run(m, L, [0.25, 0.5, 0.75, 1.0], 0.25, point_loads=[(dz, P)])
    else:
        m, ds = _strip(L, 12)
        du, _ = ufl.split(ufl.TestFunction(m.V))
        out, _ = _run(m, L, [0.25, 0.5, 0.75, 1.0], 0.125, load=(P / B) * du[2] * ds)
    for lam, mu, w, _ in out:
        ref = elastica_tip(L, EI, lam * P)
        assert abs(mu - ref[0]) < 0.01 * ref[0] and abs(w - ref[1]) < 0.01 * ref[1], (
            f"{kind} P = {lam * P}: tip (-u, w) = ({mu:.4f}, {w:.4f}), elastica {ref}"
        )


@pytest.mark.parametrize("geometry", ["linear", "nonlinear"])
def test_l_frame_of_a_polyline_under_a_small_tip_load(geometry):
    # a rigid-jointed L frame (meshing.polyline): leg 1 along x (clamped at the origin), leg 2
    # up z; horizontal tip load P. Virtual work (Euler-Bernoulli + axial): u_x = P b³/(3EI)
    # + P a b²/EI + P a/EA; transverse shear adds O((t/b)²) = 1e-4. Small load: both models.
    a = b = 1.0
    t, P = 0.01, 1.0e-4  # u/b ~ 1e-3: the second-order terms of the nonlinear model < 1e-3
    sm = meshing.polyline([(0, 0, 0), (a, 0, 0), (a, 0, b)], 8, ("x0", "tip"), normal=(0, 0, 1))
    m = BeamModel(sm, E, 0.0, 1.0, t, supports={"x0": "clamped"}, geometry=geometry)
    dx = m.nearest_dof((a, 0, b), 0)
    w = m.solve_static(zero_load(m), [(dx, P)])
    EI_, EA = E * t**3 / 12, E * t
    exact = P * b**3 / (3 * EI_) + P * a * b**2 / EI_ + P * a / EA
    assert abs(w.x.array[dx] / exact - 1) < 1e-3, (w.x.array[dx], exact)
