"""Coupling between fsi.fluid and fsi.structure (the paper's section 4, eqs. 25–28).

- :mod:`interface`: what each participant offers (`Fluid`, `Structure` protocols); the fluid and
  the structure never import each other, only this package talks to both;
- :mod:`transfer`: the wet surface (boundary particles bound to wall material points) and the
  two transfers, named by direction: `displacement_to_fluid`, `pressures_from_fluid`;
- :mod:`scheme`: the time stepping — conventional serial staggering with fluid sub-cycling, or
  implicit fixed-point iterations with Aitken relaxation.
"""
