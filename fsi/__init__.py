"""fsi: fluid–structure interaction of liquid-filled structures.

Weakly-compressible SPH fluid (fsi.fluid), Reissner–Mindlin shells in DOLFINx (fsi.structure).
"""

import os as _os

# Idle OpenMP threads sleep instead of spinning (must be set before Numba loads its OpenMP
# threading layer; a user's own setting wins): see fsi/threads.py.
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

__version__ = "0.1.0"
