"""Weakly-compressible SPH for liquids in tanks (the paper's section 2, eqs. 4–12).

Modules, one concept each: `kernels` (cubic spline, Wendland C2, registry), `eos` (Tait),
`equations` (continuity, momentum, viscosity, δ-SPH, energy; the pair loop), `reinit` (MLS and
Shepard density re-initialisation), `neighbours` (sorted cell lists, Verlet neighbour table),
`particles` (lattice, hydrostatic state), `boundaries` (dynamic boundary particles),
`integrators` (predictor–corrector, time step (12)), `probes` (wave gauge, pressure probe),
`solver` (`FluidSolver`, the interface of the runner and the coupling), `cases` (validation
scenes and their observables).
"""
