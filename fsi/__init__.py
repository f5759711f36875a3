"""fsi: fluid–structure interaction of liquid-filled structures.

Weakly-compressible SPH fluid (fsi.fluid), Reissner–Mindlin shells in DOLFINx (fsi.structure).
"""

__version__ = "0.1.0"
