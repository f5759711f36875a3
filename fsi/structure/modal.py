"""Natural frequencies and mode shapes: K φ = ω² M φ with SLEPc (shift-and-invert, MUMPS LU).

K is assembled with 1 on the diagonal of constrained rows and M with 0 there, so the supports
give infinite eigenvalues that the shift-invert around ``sigma`` (default 0) never returns.

PETSc: the EPS has the options prefix ``fsi_modal_`` (``-fsi_modal_eps_tol``,
``-fsi_modal_eps_nev`` ...; its shift-invert LU ``-fsi_modal_st_ksp_type`` ...,
:mod:`fsi.structure.linear_solvers`); fewer converged modes than asked raise with the EPS's
converged reason.
"""

from __future__ import annotations

import numpy as np
from dolfinx import fem
from petsc4py import PETSc
from slepc4py import SLEPc

from .linear_solvers import KSP_REASONS, LinearSolveError, check_eps

PREFIX = "fsi_modal_"


def natural_modes(model, n_modes: int = 4, sigma: float = 0.0, tol: float = 1e-10):
    """The ``n_modes`` lowest natural frequencies [Hz] and mass-normalised mode Functions."""
    K = model.assemble_matrix("stiffness", diagonal=1.0)
    M = model.assemble_matrix("mass", diagonal=0.0)
    eps = SLEPc.EPS().create(model.mesh.comm)
    eps.setOptionsPrefix(PREFIX)
    eps.setOperators(K, M)
    eps.setProblemType(SLEPc.EPS.ProblemType.GHEP)
    eps.setDimensions(n_modes, max(2 * n_modes + 1, n_modes + 8))
    eps.setTolerances(tol, 200)
    st = eps.getST()
    st.setType(SLEPc.ST.Type.SINVERT)
    st.setShift(sigma)
    ksp = st.getKSP()
    ksp.setType("preonly")
    ksp.getPC().setType("lu")
    ksp.getPC().setFactorSolverType("mumps")
    eps.setTarget(sigma)
    eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_MAGNITUDE)
    eps.setFromOptions()
    try:
        eps.solve()
        nconv = check_eps(eps, n_modes)
    except PETSc.Error as e:  # e.g. a failed factorisation of the shift-invert operator
        reason = KSP_REASONS.get(ksp.getConvergedReason(), ksp.getConvergedReason())
        raise LinearSolveError(
            f"eigensolve (prefix {PREFIX!r}): PETSc error {e.ierr} in the shift-invert "
            f"solve, {reason}"
        ) from e
    pairs = []
    for i in range(nconv):
        lam = eps.getEigenvalue(i).real
        f = fem.Function(model.V, name=f"mode_{i + 1}")
        eps.getEigenvector(i, f.vector)
        f.x.scatter_forward()
        pairs.append((lam, f))
    pairs.sort(key=lambda p: p[0])
    pairs = pairs[:n_modes]
    freqs = np.sqrt(np.maximum([p[0] for p in pairs], 0.0)) / (2 * np.pi)
    for o in (eps, K, M):
        o.destroy()
    return freqs, [p[1] for p in pairs]
