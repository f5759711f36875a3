"""Output writers: atomic files, resolved scenes, probes (CSV), summaries (JSON), VTK series."""

from fsi.io.atomic import atomic_path, write_text
from fsi.io.output import OutputExistsError, RunOutput, resolved_toml
from fsi.io.vtk import PvdSeries, read_pvd, write_vtu

__all__ = [
    "OutputExistsError",
    "PvdSeries",
    "RunOutput",
    "atomic_path",
    "read_pvd",
    "resolved_toml",
    "write_text",
    "write_vtu",
]
