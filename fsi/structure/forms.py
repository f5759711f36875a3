"""The compiled forms of the structure: every ``fem.form`` of the nonlinear and plastic models
goes through :func:`compile_form`, so that all of them get the same JIT parameters.

``-fno-math-errno``: FFCx's kernels call ``sqrt``, ``sin`` and ``cos`` (the Rodrigues rotation
of the director, :func:`fsi.structure.kinematics.rotate`); without the flag the C compiler must
keep each as a library call that may set ``errno``, with it ``sqrt`` is one instruction and the
calls can be scheduled. It changes no arithmetic (IEEE results are the same; measured: the
assembled nonlinear internal force of the paper's wall bit for bit the same, 1.5× faster).
Flags that do change the arithmetic (``-ffast-math``: reassociation, flush-to-zero) are left
out: they would move the converged solutions by round-off that depends on the compiler.

Processes that compile the same form at once (the test workers, a sweep's cases) share FFCx's
cache: the first writes the C file and compiles it, the others wait for its ``.cached`` mark.
DOLFINx waits 10 s, less than one compile of a nonlinear shell form on a loaded machine
(measured: 18.7 s for a 1.4 MB C file, two test workers on two cores), and the waiting process
then fails with "JIT compilation timed out" although nothing went wrong. Importing this module
sets the wait of every form to :data:`COMPILE_WAIT`; `shell` imports it, and so every model
(the fluid's potential-flow forms, `fsi.fluid.baffle_theory`, a floor below, keep DOLFINx's wait:
they compile in under a second).
"""

from __future__ import annotations

import dolfinx.jit
from dolfinx import fem

#: DOLFINx JIT parameters of the structure's forms (the C compiler flags; module docstring)
JIT_PARAMS = {"cffi_extra_compile_args": ["-O2", "-g0", "-fno-math-errno"]}

#: seconds a process waits for another's compile of the same form (module docstring)
COMPILE_WAIT = 600
_default = dolfinx.jit.DOLFINX_DEFAULT_JIT_PARAMETERS["timeout"]
dolfinx.jit.DOLFINX_DEFAULT_JIT_PARAMETERS["timeout"] = (COMPILE_WAIT, _default[1])


def compile_form(form) -> fem.FormMetaClass:
    """``fem.form(form)`` with :data:`JIT_PARAMS`."""
    return fem.form(form, jit_params=JIT_PARAMS)
