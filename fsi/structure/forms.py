"""The compiled forms of the structure: every ``fem.form`` of the nonlinear and plastic models
goes through :func:`compile_form`, so that all of them get the same JIT parameters.

``-fno-math-errno``: FFCx's kernels call ``sqrt``, ``sin`` and ``cos`` (the Rodrigues rotation
of the director, :func:`fsi.structure.kinematics.rotate`); without the flag the C compiler must
keep each as a library call that may set ``errno``, with it ``sqrt`` is one instruction and the
calls can be scheduled. It changes no arithmetic (IEEE results are the same; measured: the
assembled nonlinear internal force of the paper's wall bit for bit the same, 1.5× faster).
Flags that do change the arithmetic (``-ffast-math``: reassociation, flush-to-zero) are left
out: they would move the converged solutions by round-off that depends on the compiler.
"""

from __future__ import annotations

from dolfinx import fem

#: DOLFINx JIT parameters of the structure's forms (the C compiler flags; module docstring)
JIT_PARAMS = {"cffi_extra_compile_args": ["-O2", "-g0", "-fno-math-errno"]}


def compile_form(form) -> fem.FormMetaClass:
    """``fem.form(form)`` with :data:`JIT_PARAMS`."""
    return fem.form(form, jit_params=JIT_PARAMS)
