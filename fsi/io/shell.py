"""Shell output: a time series per part, as XDMF + HDF5 (ParaView's XDMF reader) and, beside
it, the same snapshots as a VTU series ``<stem>.pvd`` + ``<stem>_NNNNN.vtu`` (each file whole
when it appears), which meshio and pyvista read without h5py: the P1 fields (displacement,
rotation, the wet pressure, ...) as point data, the DG0 fields as cell data."""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import numpy as np
from dolfinx import fem, io
from mpi4py import MPI

from fsi.io.vtk import PvdSeries


class ShellSeries:
    """The series of one part, written in a temporary folder of ``shell_dir`` and renamed into
    place by :meth:`close` (both XDMF files keep their names, so the .xdmf still finds its .h5;
    a crashed run leaves only the hidden temporary folder, never a half-written .xdmf)."""

    def __init__(self, model, shell_dir, filename: str):
        self.model = model
        self.target = Path(shell_dir) / filename
        self.tmpdir = Path(tempfile.mkdtemp(prefix=".tmp-", dir=shell_dir))
        self.file = io.XDMFFile(MPI.COMM_WORLD, str(self.tmpdir / filename), "w")
        self.file.write_mesh(model.mesh)
        self.vtu = PvdSeries(Path(shell_dir), self.target.stem)
        self._p1 = None

    def write(self, t: float, w, extra=()) -> None:
        """The model's output fields of the mixed Function ``w`` at time t, and ``extra``
        scalar Functions on the same mesh (e.g. the wet pressure), written as P1."""
        functions = list(self.model.output_functions(w))
        for f in extra:
            if self._p1 is None:
                self._p1 = fem.FunctionSpace(self.model.mesh, ("Lagrange", 1))
            g = fem.Function(self._p1, name=f.name)
            g.interpolate(f)
            functions.append(g)
        for g in functions:
            self.file.write_function(g, t)
        points, point_data, mesh = _vtu_arrays(functions)
        self.vtu.add(t, points, point_data, **mesh)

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


#: DOLFINx cell vertex order -> VTK's (the quadrilateral's vertices are in tensor order)
_VTK_CELLS = {"interval": ("line", [0, 1]), "triangle": ("triangle", [0, 1, 2])}
_VTK_CELLS["quadrilateral"] = ("quad", [0, 1, 3, 2])


def _vtu_arrays(functions) -> tuple:
    """(points, point data, cells=..., cell_data=...) of the P1 and DG0 Functions of one mesh
    (serial): the points are the P1 dofs (one a vertex), the cells their P1 dofmap."""
    p1 = [f for f in functions if _degree(f) == 1]
    V1 = p1[0].function_space
    cell_name = V1.mesh.topology.cell_type.name
    vtk_type, order = _VTK_CELLS[cell_name]
    points = V1.tabulate_dof_coordinates()
    n = len(points)
    connectivity = np.asarray(V1.dofmap.list.array, dtype=np.int64).reshape(-1, len(order))
    point_data, cell_data = {}, {}
    for f in functions:
        degree, values = _degree(f), f.x.array
        rows = n if degree == 1 else len(connectivity)
        if degree not in (0, 1) or values.size % rows:
            continue  # not a vertex or cell field of this mesh
        values = values.reshape(rows, -1)
        values = values[:, 0] if values.shape[1] == 1 else values
        (point_data if degree == 1 else cell_data)[f.name] = values
    return (
        points,
        point_data,
        {"cells": [(vtk_type, connectivity[:, order])], "cell_data": cell_data},
    )


def _degree(f) -> int:
    return f.function_space.ufl_element().degree()


def write_frames(model, shell_dir, frames, filename: str) -> Path:
    """All ``frames`` (t, mixed Function w) of a model to ``shell_dir``/``filename`` (+ .h5,
    + the VTU series) at once; returns the .xdmf path."""
    series = ShellSeries(model, shell_dir, filename)
    try:
        for t, w in frames:
            series.write(t, w)
    finally:
        series.close()
    return series.target
