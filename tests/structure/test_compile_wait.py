"""Processes that compile the same form at once share FFCx's cache: one compiles, the others
wait for its mark (fsi/structure/forms.py). DOLFINx's own wait of 10 s was shorter than one
compile of a nonlinear shell form on the loaded 2-core machine (18.7 s measured in CI, where
the second test worker then failed with "JIT compilation timed out")."""

from __future__ import annotations

import shutil
import threading

import ufl
from dolfinx import fem, mesh
from mpi4py import MPI

from fsi.structure import shell  # noqa: F401  (a model's import sets the wait)

#: another process's compile, simulated: longer than DOLFINx's own 10 s wait
COMPILE_S = 11.0


def test_a_form_waits_for_another_process_compiling_it(tmp_path):
    """A cache where another process has begun the form (its C file there, no mark yet) and
    finishes it after 11 s: the form is loaded from that compile and integrates to its value
    (∫ 2 dx over the unit interval = 2), where DOLFINx's own wait would have given up."""
    msh = mesh.create_unit_interval(MPI.COMM_SELF, 2)
    form = fem.Constant(msh, 2.0) * ufl.dx(domain=msh)
    done, shared = tmp_path / "done", tmp_path / "shared"
    fem.form(form, jit_params={"cache_dir": str(done)})  # the other process's result
    shared.mkdir()
    source = next(done.glob("*.c"))
    (shared / source.name).touch()  # begun: the C file that FFCx creates first

    def finish():
        threading.Event().wait(COMPILE_S)
        for f in done.glob(f"{source.stem}*.so"):
            shutil.copy(f, shared / f.name)
        shutil.copy(done / (source.name + ".cached"), shared / (source.name + ".cached"))

    other = threading.Thread(target=finish)
    other.start()
    try:
        compiled = fem.form(form, jit_params={"cache_dir": str(shared)})
    finally:
        other.join()
    assert fem.assemble_scalar(compiled) == 2.0
