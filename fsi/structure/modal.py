"""Natural frequencies and mode shapes: K φ = ω² M φ with SLEPc (shift-and-invert, MUMPS LU).

K is assembled with 1 on the diagonal of constrained rows and M with 0 there, so the supports
give infinite eigenvalues that the shift-invert around ``sigma`` (default 0) never returns.
"""

from __future__ import annotations

import numpy as np
from dolfinx import fem
from slepc4py import SLEPc


def natural_modes(model, n_modes: int = 4, sigma: float = 0.0, tol: float = 1e-10):
    """The ``n_modes`` lowest natural frequencies [Hz] and mass-normalised mode Functions."""
    K = model.assemble_matrix(model.stiffness_form(), diagonal=1.0)
    M = model.assemble_matrix(model.mass_form(), diagonal=0.0)
    eps = SLEPc.EPS().create(model.mesh.comm)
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
    eps.solve()
    nconv = eps.getConverged()
    if nconv < n_modes:
        raise RuntimeError(f"SLEPc converged {nconv} of {n_modes} modes")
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
    eps.destroy()
    K.destroy()
    M.destroy()
    return freqs, [p[1] for p in pairs]
