"""Every PETSc solve of the structure has its own options prefix and fails loudly
(:mod:`fsi.structure.linear_solvers`): an unconverged or failed solve raises, naming PETSc's
converged reason. The failures are provoked through the options database (one iteration of
unpreconditioned CG, or of the eigensolver, cannot reach the tolerance) and by a singular
matrix (zero rows: the LU factorisation fails)."""

import contextlib

import pytest
from petsc4py import PETSc

from fsi import guard
from fsi.structure import loads, meshing
from fsi.structure.dynamics import Newmark
from fsi.structure.linear_solvers import LinearSolveError, checked_solve
from fsi.structure.modal import natural_modes
from fsi.structure.newton import NewtonDivergence
from fsi.structure.shell import ShellModel

CLAMPED = {"x0": "clamped"}
ONE_CG_ITERATION = {"ksp_type": "cg", "pc_type": "none", "ksp_max_it": 1, "ksp_rtol": 1e-14}


@contextlib.contextmanager
def options(prefix: str, values: dict):
    """``-<prefix><key> value`` in PETSc's options database for the block."""
    opts = PETSc.Options()
    for k, v in values.items():
        opts[prefix + k] = v
    try:
        yield
    finally:
        for k in values:
            opts.delValue(prefix + k)


def _plate():
    return ShellModel(meshing.rectangle(1.0, 1.0, 2, 2), 210e9, 0.3, 7800.0, 0.01, supports=CLAMPED)


def test_static_solve_takes_its_prefix_and_raises_unconverged():
    m = _plate()
    L = loads.pressure_form(m, 1e3)
    with options("fsi_static_", ONE_CG_ITERATION), pytest.raises(LinearSolveError) as err:
        m.solve_static(L)
    assert "DIVERGED_MAX_IT" in str(err.value) and "fsi_static_" in str(err.value)
    w = m.solve_static(L)  # the options gone, the default LU solves it
    assert w.x.norm() > 0


def test_singular_matrix_names_the_failed_factorisation():
    m = _plate()
    K = m.assemble_matrix("stiffness", diagonal=0.0)  # the clamped rows are zero rows
    b = m.assemble_vector(loads.pressure_form(m, 1e3))
    with pytest.raises(LinearSolveError, match="FAILED"):
        checked_solve(m.solver(K), b, b.duplicate(), "singular")


def test_newmark_step_raises_with_the_reason_and_is_a_newton_divergence():
    m = _plate()
    with options("fsi_newmark_", ONE_CG_ITERATION):
        nm = Newmark(m, 1e-3)
    nm.initialise()
    f = m.assemble_vector(loads.pressure_form(m, 1e3))
    with pytest.raises(LinearSolveError) as err:
        nm.step(f)
    text = str(err.value)
    assert "DIVERGED_MAX_IT" in text and "fsi_newmark_" in text and "t = 0.001" in text
    assert guard.newton_failure(err.value, 1e-3).reason == "newton"  # the run stops (exit 7)


def test_modal_eps_takes_its_prefix_and_raises_unconverged():
    m = _plate()
    with options("fsi_modal_", {"eps_max_it": 1}), pytest.raises(RuntimeError) as err:
        natural_modes(m, 4)
    assert "DIVERGED_ITS" in str(err.value) and "fsi_modal_" in str(err.value)


def test_newton_divergence_names_the_linear_solver_reason():
    sm = meshing.rectangle(1.0, 1.0, 2, 2)
    m = ShellModel(sm, 210e9, 0.3, 7800.0, 0.01, supports=CLAMPED, geometry="nonlinear")
    m.newton_options = {"max_cuts": 1}
    with options("fsi_newton_", ONE_CG_ITERATION), pytest.raises(NewtonDivergence) as err:
        m.solve_static(loads.pressure_form(m, 1e3), steps=1)
    assert "DIVERGED_MAX_IT" in str(err.value) and "fsi_newton_" in str(err.value)


def test_a_step_compiles_no_form_and_reuses_its_vectors(root, monkeypatch):
    """The structure's time step (the paper's walls under a coupling pressure) compiles no form
    and assembles into the vectors of the first step: fem.form is made to fail after it."""
    import dolfinx.fem
    import numpy as np

    from fsi import scene as scenes
    from fsi.structure.solver import ShellSolver

    s = ShellSolver(scenes.load(root / "scenes" / "deformable_tank.toml"))
    for p in s.parts:
        s.apply_pressure(lambda x: 1e4 * np.maximum(4.0 - x[2], 0.0), p.name)
    s.setup_dynamics()
    s.advance(s.time_step)
    s.interface_force(s.parts[0].name)
    vectors = [(id(p._f), id(p._fp)) for p in s.parts]

    def no_compile(*args, **kw):
        raise AssertionError("fem.form called inside a step")

    monkeypatch.setattr(dolfinx.fem, "form", no_compile)
    for _ in range(3):
        s.advance(s.time_step)
        s.interface_force(s.parts[0].name)
    assert [(id(p._f), id(p._fp)) for p in s.parts] == vectors
