"""Readers of recorded accelerograms: PEER NGA ``.AT2``, CSMIP/CESMD Volume-2 (``.V2``) and CSV.

Each reader gives an :class:`Accelerogram`: the samples at a uniform step ``dt`` [s] in m/s²,
converted from the units of the file (g is the standard gravity g0 = 9.80665 m/s², the value
by which agencies convert; it need not equal the scene's ``fluid.gravity``).

- **AT2** (PEER NGA-West2 and the older NGA flat files): four header lines, the third naming the
  units ("... IN UNITS OF G"), the fourth the count and step, either ``NPTS=  4000, DT= .0100
  SEC`` or ``4000   .0100   NPTS, DT``; then the values, several to a line.
- **V2**, processed Volume 2 files in either of the two layouts agencies write:
  CSMIP/CESMD, whose acceleration block is headed ``N points of accel data equally spaced at DT
  sec, in cm/sec2. (8f10.5)``; or COSMOS V1.20 (COSMOS Strong-Motion Data Format), whose block
  is headed ``N acceleration pts, approx T secs, units=cm/sec2 (04), Format=(8F10.5)`` and whose
  step is entry 34 of the real header (``100 Real-header values follow on 17 lines, Format=
  (6F13.6)``). The values are read in the fixed-width Fortran format that the line states
  (fields may touch: they are cut by width).
- **CSV**: a time column and an acceleration column (by index from 0, or by header name), or
  only acceleration columns with the step given; lines starting with ``#`` are comments. The
  units are not in the file: the scene states them.

Files shipped with fsi (``fsi/motion/data``) are named ``fsi:NAME``: ``fsi:elcentro_1940_ns.csv``
is the N-S component of El Centro 1940 (see the file's header for its source).
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

G0 = 9.80665  # standard gravity, m/s², for records given in g
#: accepted unit names -> factor to m/s²
UNITS = {"g": G0, "m/s2": 1.0, "cm/s2": 0.01, "mm/s2": 0.001}
FORMATS = ("auto", "at2", "v2", "csv")
DATA = Path(__file__).with_name("data")
PACKAGED = "fsi:"


class RecordError(ValueError):
    """A record file that cannot be read as an accelerogram; the message says why."""


@dataclass(frozen=True, eq=False)
class Accelerogram:
    """Samples a[i] at t = i·dt [s], in m/s²; ``source`` says where they came from."""

    dt: float
    acc: np.ndarray
    source: str = ""

    @property
    def duration(self) -> float:
        return self.dt * (self.acc.size - 1)

    @property
    def times(self) -> np.ndarray:
        return self.dt * np.arange(self.acc.size)


def resolve(name: str | Path) -> Path:
    """The file a scene names: ``fsi:NAME`` is one of fsi's own records, else a path."""
    text = str(name)
    if text.startswith(PACKAGED):
        return DATA / text[len(PACKAGED) :]
    return Path(text)


def packaged() -> list[str]:
    """The records shipped with fsi, as ``fsi:NAME``."""
    return sorted(PACKAGED + p.name for p in DATA.iterdir() if p.suffix in (".csv", ".at2", ".v2"))


def format_of(path: Path, fmt: str = "auto") -> str:
    """``fmt``, or the format that the file's extension names (.at2, .v2; else CSV)."""
    if fmt != "auto":
        return fmt
    ext = path.suffix.lower()
    return {".at2": "at2", ".v2": "v2"}.get(ext, "csv")


def read(
    name: str | Path,
    fmt: str = "auto",
    units: str | None = None,
    column: int | str = 1,
    time_column: int | str = 0,
    dt: float | None = None,
) -> Accelerogram:
    """Read one component. ``units``: required for CSV; for AT2 and V2 the file states them,
    and a ``units`` given must agree. ``column``/``time_column``/``dt``: CSV only (``dt``
    given: the file has no time column)."""
    if units is not None and units not in UNITS:
        raise RecordError(f"{name}: unknown units {units!r}: one of {list(UNITS)}")
    path = resolve(name)
    if not path.is_file():
        raise RecordError(f"{name}: file not found")
    kind = format_of(path, fmt)
    try:
        text = path.read_text(encoding="utf-8", errors="strict")
    except (OSError, UnicodeDecodeError) as err:
        raise RecordError(f"{name}: cannot be read as text ({err})") from None
    if kind == "csv":
        if units is None:
            raise RecordError(f"{name}: a CSV record needs its units stated: {list(UNITS)}")
        step, values = _csv(text, column, time_column, dt, str(name))
        file_units = units
    else:
        if dt is not None:
            raise RecordError(f"{name}: an {kind.upper()} file states its own step: give no dt")
        step, values, file_units = (_at2 if kind == "at2" else _v2)(text, str(name))
        if units is not None and units != file_units:
            raise RecordError(
                f"{name}: the file states its units as {file_units!r}, the scene {units!r}"
            )
    if file_units not in UNITS:
        raise RecordError(f"{name}: unknown units {file_units!r}: one of {list(UNITS)}")
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise RecordError(f"{name}: sample {bad[0]} is not a finite number")
    if values.size < 2:
        raise RecordError(f"{name}: an accelerogram needs two samples at least")
    if not step > 0:
        raise RecordError(f"{name}: the time step {step} must be > 0 s")
    return Accelerogram(dt=float(step), acc=values * UNITS[file_units], source=str(name))


# ---- PEER NGA .AT2 ------------------------------------------------------------------------
_NGA_NEW = re.compile(r"NPTS\s*=\s*(\d+)\s*,?\s*DT\s*=\s*([-+0-9.eE]+)", re.IGNORECASE)
_NGA_OLD = re.compile(r"^\s*(\d+)\s+([-+0-9.eE]+)\s+NPTS\s*,\s*DT", re.IGNORECASE)
_UNITS_LINE = re.compile(r"UNITS\s+OF\s+([A-Z/0-9*]+)", re.IGNORECASE)


def _units_word(word: str) -> str:
    w = word.lower().replace("sec", "s").replace("*", "").replace("^", "").replace("/s/s", "/s2")
    return {"g": "g", "cm/s2": "cm/s2", "m/s2": "m/s2", "gal": "cm/s2"}.get(w, w)


def _at2(text: str, name: str) -> tuple[float, np.ndarray, str]:
    lines = text.splitlines()
    if len(lines) < 5:
        raise RecordError(f"{name}: an AT2 file has four header lines and then the samples")
    m = _NGA_NEW.search(lines[3]) or _NGA_OLD.search(lines[3])
    if m is None:
        raise RecordError(
            f"{name}: line 4 must give the count and the step ('NPTS= n, DT= dt SEC' or "
            f"'n dt NPTS, DT'), found {lines[3].strip()!r}"
        )
    npts, dt = int(m.group(1)), float(m.group(2))
    u = _UNITS_LINE.search(lines[2])
    units = _units_word(u.group(1)) if u else "g"
    try:
        values = np.array(" ".join(lines[4:]).split(), dtype=float)
    except ValueError as err:
        raise RecordError(f"{name}: a sample is not a number ({err})") from None
    if values.size != npts:
        raise RecordError(f"{name}: the header states {npts} samples, the file has {values.size}")
    return dt, values, units


# ---- CSMIP / CESMD Volume 2 ---------------------------------------------------------------
_V2_BLOCK = re.compile(
    r"^\s*(\d+)\s+points\s+of\s+accel\w*\s+data\s+equally\s+spaced\s+at\s+([0-9.eE+-]+)\s*sec"
    r"\w*\s*,\s*in\s+([a-z/0-9]+?)[.,]?\s*\(\s*(\d+)\s*[fFeE]\s*(\d+)\s*\.\s*\d+\s*\)",
    re.IGNORECASE,
)


def _v2(text: str, name: str) -> tuple[float, np.ndarray, str]:
    lines = text.splitlines()
    found = next(((k, m) for k, line in enumerate(lines) if (m := _V2_BLOCK.match(line))), None)
    if found is not None:
        k, m = found
        npts, dt, units = int(m.group(1)), float(m.group(2)), _units_word(m.group(3))
        return dt, _fixed(lines, k + 1, npts, int(m.group(4)), int(m.group(5)), name), units
    found = next(((k, m) for k, line in enumerate(lines) if (m := _COSMOS_BLOCK.match(line))),
                 None)  # fmt: skip
    if found is None:
        raise RecordError(
            f"{name}: no acceleration block: neither 'N points of accel data equally spaced at "
            "DT sec, in UNITS. (8f10.5)' (CSMIP) nor 'N acceleration pts, approx T secs, "
            "units=UNITS (04),Format=(8F10.5)' (COSMOS)"
        )
    k, m = found
    npts, units = int(m.group(1)), _units_word(m.group(2))
    real = next(((j, r) for j, line in enumerate(lines[:k]) if (r := _COSMOS_REAL.match(line))),
                None)  # fmt: skip
    if real is None:
        raise RecordError(f"{name}: a COSMOS file needs its real header (entry 34: the step)")
    j, r = real
    header = _fixed(lines, j + 1, int(r.group(1)), int(r.group(3)), int(r.group(4)), name)
    if header.size < 34:
        raise RecordError(f"{name}: the real header has {header.size} entries, the step is #34")
    values = _fixed(lines, k + 1, npts, int(m.group(3)), int(m.group(4)), name)
    return float(header[33]), values, units


_COSMOS_BLOCK = re.compile(
    r"^\s*(\d+)\s+acceleration\s+pts\s*,.*units\s*=\s*([a-z/^0-9]+)[^,]*,\s*Format\s*="
    r"\s*\(\s*(\d+)\s*[fFeE]\s*(\d+)\s*\.",
    re.IGNORECASE,
)
_COSMOS_REAL = re.compile(
    r"^\s*(\d+)\s+Real-header\s+values\s+follow\s+on\s+(\d+)\s+lines\s*,\s*Format\s*=\s*\("
    r"\s*(\d+)\s*[fFeE]\s*(\d+)\s*\.",
    re.IGNORECASE,
)


def _fixed(lines: list[str], start: int, count: int, per_line: int, width: int, name: str):
    """``count`` numbers in Fortran fixed-width fields from line ``start`` (0-based) on."""
    values: list[float] = []
    for number, line in enumerate(lines[start:], start=start + 1):
        if len(values) >= count:
            break
        for j in range(per_line):
            field = line[j * width : (j + 1) * width]
            if not field.strip():
                break
            try:
                values.append(float(field))
            except ValueError:
                raise RecordError(f"{name}: line {number}: {field!r} is not a number") from None
    if len(values) < count:
        raise RecordError(f"{name}: the block states {count} values, the file has {len(values)}")
    return np.array(values[:count])


# ---- CSV ----------------------------------------------------------------------------------
def _csv(
    text: str, column: int | str, time_column: int | str, dt: float | None, name: str
) -> tuple[float, np.ndarray]:
    rows = [r for r in csv.reader(line for line in text.splitlines() if line.strip()
                                  and not line.lstrip().startswith("#"))]  # fmt: skip
    if not rows:
        raise RecordError(f"{name}: no data rows")
    header = None
    try:
        [float(v) for v in rows[0]]
    except ValueError:
        header, rows = [h.strip() for h in rows[0]], rows[1:]

    def index(col: int | str, what: str) -> int:
        if isinstance(col, str):
            if header is None or col not in header:
                raise RecordError(f"{name}: no column named {col!r} ({what}); header {header}")
            return header.index(col)
        return col

    try:
        data = np.array([[float(v) for v in r] for r in rows], dtype=float)
    except ValueError as err:
        raise RecordError(f"{name}: a value is not a number ({err})") from None
    if data.ndim != 2 or data.shape[0] < 2:
        raise RecordError(f"{name}: needs two rows at least, all of the same length")
    j = index(column, "acceleration")
    if not 0 <= j < data.shape[1]:
        raise RecordError(f"{name}: column {column} does not exist ({data.shape[1]} columns)")
    values = data[:, j].copy()
    if dt is not None:
        return dt, values
    jt = index(time_column, "time")
    if not 0 <= jt < data.shape[1] or jt == j:
        raise RecordError(f"{name}: time column {time_column} is not a column of its own")
    return uniform_step(data[:, jt], name), values


def uniform_step(t: np.ndarray, name: str = "record") -> float:
    """The step of uniformly sampled times, or a RecordError that says where it is not."""
    steps = np.diff(t)
    if np.any(steps <= 0):
        i = int(np.flatnonzero(steps <= 0)[0])
        raise RecordError(f"{name}: the times must increase strictly (row {i + 2}: t = {t[i + 1]})")
    dt = float((t[-1] - t[0]) / (t.size - 1))
    off = np.abs(steps - dt) > 1e-6 * dt + 1e-9
    if off.any():
        i = int(np.flatnonzero(off)[0])
        raise RecordError(
            f"{name}: the time step is not uniform: {steps[i]:g} s at row {i + 2} against the "
            f"mean {dt:g} s (resample the record to a uniform step)"
        )
    if abs(t[0]) > 1e-9:
        raise RecordError(f"{name}: the record must start at t = 0 s (starts at {t[0]:g} s)")
    return dt
