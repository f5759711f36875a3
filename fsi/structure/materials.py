"""Constitutive laws of the shell: stress resultants from generalised strains.

Linear elastic, isotropic, plane stress (Reissner–Mindlin shell; e.g. Oñate, *Structural
Analysis with the FEM*, vol. 2, ch. 6 and 8):

    N = t  C(ε)            membrane forces        [N/m]
    M = t³/12 C(κ)         bending moments        [N m/m]
    Q = k_s G t γ          transverse shear force [N/m],  k_s = 5/6
    C(e) = E/(1-ν²) [(1-ν) e + ν tr(e) I]   (plane stress),  G = E/(2(1+ν))

plus the drilling stress m_d = k_d ε_d with k_d = E t³/h² (h: cell size), a penalty that only
stabilises the in-plane rotation (Hughes–Brezzi-type drilling strain, see
:func:`fsi.structure.kinematics.drilling_strain`).

A material is an object with ``membrane(ε)``, ``bending(κ)``, ``shear(γ)``, ``drilling(ε_d)``
returning UFL expressions, so a plastic or nonlinear law can replace it
(`fsi.structure.plastic_shell` does).
"""

from __future__ import annotations

from dataclasses import dataclass

import ufl
from dolfinx import fem
from petsc4py import PETSc

SHEAR_CORRECTION = 5.0 / 6.0


@dataclass
class LinearElastic:
    """Isotropic linear elastic plane-stress shell material.

    ``E``, ``nu``, ``rho``, ``t`` are DOLFINx Constants (changing ``t.value`` needs no new
    compilation: the thickness sweep reuses one compiled form). ``h`` is the cell size used by
    the drilling penalty.
    """

    E: fem.Constant
    nu: fem.Constant
    rho: fem.Constant
    t: fem.Constant
    h: fem.Constant
    k_s: float = SHEAR_CORRECTION
    drilling_factor: float = 1.0

    @classmethod
    def create(cls, mesh, E, nu, rho, t, h, **kw):
        c = lambda v: fem.Constant(mesh, PETSc.ScalarType(v))  # noqa: E731
        return cls(c(E), c(nu), c(rho), c(t), c(h), **kw)

    @property
    def G(self):
        return self.E / 2 / (1 + self.nu)

    def plane_stress(self, e):
        return (
            self.E / (1 - self.nu**2) * ((1 - self.nu) * e + self.nu * ufl.tr(e) * ufl.Identity(2))
        )

    def membrane(self, eps):
        return self.t * self.plane_stress(eps)

    def bending(self, kappa):
        return self.t**3 / 12 * self.plane_stress(kappa)

    def shear(self, gamma):
        return self.k_s * self.G * self.t * gamma

    def drilling(self, eps_d):
        return self.drilling_factor * self.E * self.t**3 / self.h**2 * eps_d

    def flexural_rigidity(self) -> float:
        """D = E t³ / (12 (1 - ν²)) as a float (for references)."""
        E, nu, t = (float(c.value) for c in (self.E, self.nu, self.t))
        return E * t**3 / (12 * (1 - nu**2))
