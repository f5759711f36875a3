"""The PETSc solves of the structure: each with its own options prefix, each checked.

Every linear solve is a direct LU (``preonly``) KSP made with :func:`direct_solver`, MUMPS
except the held Newmark matrix of a nonlinear or plastic model (PETSc's own LU, whose
triangular solves are faster on these systems: :mod:`fsi.structure.dynamics`); its
options prefix lets a user change it from the PETSc options database (command line,
``PETSC_OPTIONS`` or ``petsc4py.PETSc.Options()``), e.g. ``-fsi_newmark_ksp_type gmres
-fsi_newmark_pc_type ilu``. The prefixes:

====================  ============================================================  ==========
prefix                solve                                                         module
====================  ============================================================  ==========
``fsi_static_``       linear statics K w = f                                        shell
``fsi_newton_``       nonlinear statics, the Newton tangent J Δw = R                newton
``fsi_plastic_``      plastic statics, the Newton tangent                           plastic_shell
``fsi_newmark_``      Newmark step, J Δd = R (factorised once when linear)          dynamics
``fsi_newmark_mass_`` Newmark start, M a0 = f0 − C v0 − f_int(d0)                   dynamics
``fsi_modal_``        SLEPc EPS of K φ = ω² M φ (its shift-invert KSP:              modal
                      ``fsi_modal_st_``)
``fsi_added_mass_``   the Laplace problem of the wet-mode reference (coupling)      added_mass
====================  ============================================================  ==========

:func:`checked_solve` raises :class:`LinearSolveError` naming the KSP's converged reason
(``DIVERGED_ITS``, ``DIVERGED_PC_FAILED`` for a failed factorisation, …) when a solve fails,
and :func:`check_eps` the EPS's reason when fewer eigenpairs than asked converged: nothing
fails silently.
"""

from __future__ import annotations

from petsc4py import PETSc


def _names(enum) -> dict[int, str]:
    return {
        getattr(enum, k): k
        for k in dir(enum)
        if not k.startswith("_") and isinstance(getattr(enum, k), int)
    }


#: KSP converged reasons by value (for error messages)
KSP_REASONS = _names(PETSc.KSP.ConvergedReason)


class LinearSolveError(RuntimeError):
    """A linear solve failed (PETSc KSP converged reason < 0, or a PETSc error inside it)."""


def direct_solver(A: PETSc.Mat, prefix: str, factor: str = "mumps") -> PETSc.KSP:
    """LU (``factor``: the factorisation package, MUMPS unless said otherwise) with its own
    options prefix (options ``-<prefix>ksp_type``, ``-<prefix>pc_factor_mat_solver_type`` etc.
    apply)."""
    ksp = PETSc.KSP().create(A.getComm())
    ksp.setOptionsPrefix(prefix)
    ksp.setOperators(A)
    ksp.setType("preonly")
    pc = ksp.getPC()
    pc.setType("lu")
    pc.setFactorSolverType(factor)
    ksp.setFromOptions()
    return ksp


def checked_solve(ksp: PETSc.KSP, b: PETSc.Vec, x: PETSc.Vec, what: str = "") -> None:
    """ksp.solve(b, x); raise :class:`LinearSolveError` with the reason if it failed (a PETSc
    error inside the solve, e.g. a MUMPS factorisation failure, included). ``what`` starts the
    message (e.g. "Newmark Newton step at t = 0.1")."""
    head = f"{what}: " if what else ""
    try:
        ksp.solve(b, x)
    except PETSc.Error as e:
        r = ksp.getConvergedReason()
        raise LinearSolveError(
            f"{head}linear solve (prefix {ksp.getOptionsPrefix()!r}) failed: PETSc error "
            f"{e.ierr}, {KSP_REASONS.get(r, r)} ({r}); singular matrix?"
        ) from e
    r = ksp.getConvergedReason()
    if r < 0:
        raise LinearSolveError(
            f"{head}linear solve (prefix {ksp.getOptionsPrefix()!r}) did not converge: "
            f"{KSP_REASONS.get(r, r)} ({r})"
        )


def check_eps(eps, wanted: int) -> int:
    """The number of converged eigenpairs of a solved SLEPc EPS; raise :class:`RuntimeError`
    with the EPS's converged reason if fewer than ``wanted``."""
    from slepc4py import SLEPc

    nconv = eps.getConverged()
    if nconv < wanted:
        r = eps.getConvergedReason()
        name = _names(SLEPc.EPS.ConvergedReason).get(r, r)
        raise RuntimeError(
            f"eigensolve (prefix {eps.getOptionsPrefix()!r}): {nconv} of {wanted} modes "
            f"converged, {name} ({r}) after {eps.getIterationNumber()} iterations"
        )
    return nconv
