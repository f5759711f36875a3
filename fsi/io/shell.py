"""Shell output: an XDMF + HDF5 time series per part (ParaView's XDMF reader opens it)."""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from dolfinx import fem, io
from mpi4py import MPI


class ShellSeries:
    """An XDMF + HDF5 time series written in a temporary folder of ``shell_dir`` and renamed
    into place by :meth:`close` (both files keep their names, so the .xdmf still finds its .h5;
    a crashed run leaves only the hidden temporary folder, never a half-written .xdmf)."""

    def __init__(self, model, shell_dir, filename: str):
        self.model = model
        self.target = Path(shell_dir) / filename
        self.tmpdir = Path(tempfile.mkdtemp(prefix=".tmp-", dir=shell_dir))
        self.file = io.XDMFFile(MPI.COMM_WORLD, str(self.tmpdir / filename), "w")
        self.file.write_mesh(model.mesh)
        self._p1 = None

    def write(self, t: float, w, extra=()) -> None:
        """The model's output fields of the mixed Function ``w`` at time t, and ``extra``
        scalar Functions on the same mesh (e.g. the wet pressure), written as P1."""
        for g in self.model.output_functions(w):
            self.file.write_function(g, t)
        for f in extra:
            if self._p1 is None:
                self._p1 = fem.FunctionSpace(self.model.mesh, ("Lagrange", 1))
            g = fem.Function(self._p1, name=f.name)
            g.interpolate(f)
            self.file.write_function(g, t)

    def close(self) -> None:
        if self.file is None:
            return
        self.file.close()
        self.file = None
        try:
            for src in self.tmpdir.iterdir():
                src.replace(self.target.parent / src.name)
        finally:
            shutil.rmtree(self.tmpdir, ignore_errors=True)
