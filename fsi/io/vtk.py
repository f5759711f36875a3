"""VTK series for ParaView, meshio and pyvista: one ``.vtu`` file a snapshot and a ``.pvd`` index.

Each ``.vtu`` holds the particles as VTK_VERTEX cells (or a mesh: the shells' triangles, quads
or lines) with point data (scalars and 3-vectors), written to a temporary name and renamed; the
``.pvd`` collection is rewritten the same way after every snapshot, so it always lists whole
files only.

The ``.vtu`` is VTK's XML UnstructuredGrid with each array inline, "binary": cut into blocks of
32 KiB, each compressed by zlib (vtkZLibDataCompressor), the header of UInt64 sizes (the number
of blocks, the block size, the last block's size, each compressed size) and the compressed
blocks base64-encoded one after the other (the VTK file formats, "XML File Formats",
compressed binary data). It is the layout meshio writes, at zlib's level 1 instead of its
default 6: on a snapshot of the flowing 3D bench (57 144 particles, 5.26 MB of arrays) level 6
took 88 ms of CPU for 1.48 MB and level 1 22 ms for 1.49 MB. That CPU is the background
writer's (`fsi.io.background`), and it runs beside the solver's threads: on two threads the
bench's pair loop ran about 15 % of its calls up to twice as slow while a snapshot was being
compressed at level 6 (the loop's two-thread speed 1.70-1.76x with snapshots, 1.95-1.99x
without); at level 1 the bench's whole step runs 1.79-1.81x on two threads, 1.61x at level 6.
"""

from __future__ import annotations

import base64
import zlib
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from fsi.io.atomic import atomic_path, write_text

#: zlib's level for the arrays (module docstring: the same size as level 6 at a quarter of the
#: CPU)
LEVEL = 1
BLOCK = 32768  # bytes of an uncompressed block
#: VTK's cell type of each meshio cell name the package writes
VTK_CELL = {"vertex": 1, "line": 3, "triangle": 5, "quad": 9}
_VTK_TYPE = {
    **{f"f{b}": f"Float{8 * b}" for b in (4, 8)},
    **{f"i{b}": f"Int{8 * b}" for b in (1, 2, 4, 8)},
    **{f"u{b}": f"UInt{8 * b}" for b in (1, 2, 4, 8)},
}


def _data_array(name: str, values: np.ndarray) -> str:
    """One inline DataArray: ``values`` (n,) or (n, k), zlib-compressed in blocks, base64."""
    values = np.ascontiguousarray(values)
    kind = values.dtype.kind + str(values.dtype.itemsize)
    if kind == "b1":
        values, kind = values.astype(np.uint8), "u1"
    if kind not in _VTK_TYPE:
        raise ValueError(f"array {name!r}: dtype {values.dtype} has no VTK type")
    raw = values.astype(values.dtype.newbyteorder("<"), copy=False).tobytes()
    blocks = [zlib.compress(raw[i : i + BLOCK], LEVEL) for i in range(0, len(raw), BLOCK)]
    last = len(raw) - (len(blocks) - 1) * BLOCK if blocks else 0
    header = np.array([len(blocks), BLOCK, last, *map(len, blocks)], dtype="<u8")
    text = base64.b64encode(header.tobytes()) + base64.b64encode(b"".join(blocks))
    comps = f' NumberOfComponents="{values.shape[1]}"' if values.ndim == 2 else ""
    return (
        f'<DataArray type="{_VTK_TYPE[kind]}" Name={quoteattr(name)}{comps} format="binary">\n'
        f"{text.decode('ascii')}\n</DataArray>\n"
    )


def write_vtu(
    path: Path,
    points: np.ndarray,
    fields: dict[str, np.ndarray],
    cells: list[tuple[str, np.ndarray]] | None = None,
    cell_data: dict[str, np.ndarray] | None = None,
) -> None:
    """Points with point data ``fields``; ``cells`` ((meshio type, connectivity) blocks, one
    block when ``cell_data`` is given) default to one vertex cell a point (particles)."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"points must be an (N, 3) array, got shape {points.shape}")
    n = len(points)
    if cells is None:
        cells = [("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))]
    data = {}
    for name, values in fields.items():
        values = np.asarray(values)
        if values.shape[0] != n:
            raise ValueError(f"field {name!r} has {values.shape[0]} rows for {n} points")
        data[name] = values.astype(np.float64) if values.dtype.kind == "f" else values
    conn, types, ends = [], [], []
    end = 0
    for kind, block in cells:
        if kind not in VTK_CELL:
            raise ValueError(f"cell type {kind!r} is not one of {sorted(VTK_CELL)}")
        block = np.asarray(block, dtype=np.int64).reshape(len(block), -1)
        conn.append(block.ravel())
        types.append(np.full(len(block), VTK_CELL[kind], dtype=np.uint8))
        ends.append(end + block.shape[1] * np.arange(1, len(block) + 1, dtype=np.int64))
        end += block.size
    offsets = np.concatenate(ends)
    ncells = len(offsets)
    point_arrays = "".join(_data_array(k, v) for k, v in data.items())
    cell_arrays = "".join(
        _data_array(k, np.asarray(v, dtype=np.float64)) for k, v in (cell_data or {}).items()
    )
    text = (
        '<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="0.1" '
        'byte_order="LittleEndian" header_type="UInt64" compressor="vtkZLibDataCompressor">\n'
        f'<UnstructuredGrid>\n<Piece NumberOfPoints="{n}" NumberOfCells="{ncells}">\n'
        f"<Points>\n{_data_array('points', points)}</Points>\n<Cells>\n"
        + _data_array("connectivity", np.concatenate(conn))
        + _data_array("offsets", offsets)
        + _data_array("types", np.concatenate(types))
        + f"</Cells>\n<PointData>\n{point_arrays}</PointData>\n"
        f"<CellData>\n{cell_arrays}</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n"
    )
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="ascii")


class PvdSeries:
    """A time series of ``.vtu`` files under ``folder`` with the index ``folder/<stem>.pvd``."""

    def __init__(self, folder: Path, stem: str):
        self.folder = Path(folder)
        self.stem = stem
        self.entries: list[tuple[float, str]] = []
        self.folder.mkdir(parents=True, exist_ok=True)

    def add(self, t: float, points: np.ndarray, fields: dict[str, np.ndarray], **mesh) -> Path:
        """One snapshot; ``mesh``: ``cells`` and ``cell_data`` as for :func:`write_vtu`."""
        name = self.file_name(len(self.entries))
        write_vtu(self.folder / name, points, fields, **mesh)
        self.entries.append((float(t), name))
        self._write_index()
        return self.folder / name

    def file_name(self, k: int) -> str:
        """The name of the series' ``k``-th file."""
        return f"{self.stem}_{k:05d}.vtu"

    def _write_index(self) -> None:
        rows = "\n".join(
            f'    <DataSet timestep="{t:.9g}" part="0" file={quoteattr(f)}/>'
            for t, f in self.entries
        )
        text = (
            '<?xml version="1.0"?>\n'
            '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
            f"  <Collection>\n{rows}\n  </Collection>\n</VTKFile>\n"
        )
        write_text(self.folder / f"{self.stem}.pvd", text)


def read_pvd(path: Path) -> list[tuple[float, Path]]:
    """The (time, file) entries of a ``.pvd`` index."""
    import xml.etree.ElementTree as ET

    root = ET.parse(path).getroot()
    return [
        (float(d.get("timestep")), Path(path).parent / d.get("file")) for d in root.iter("DataSet")
    ]
