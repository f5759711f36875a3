"""The ground motion of a scene: one accelerogram per axis (x, y horizontal; z vertical).

:func:`build` turns a scene's ``[excitation]`` of kind ``"record"`` or ``"spectrum"`` into a
:class:`GroundMotion`, in this order for a record:

1. each component read (:mod:`fsi.motion.records`), converted to m/s², times ``record_scale``;
2. band-pass filtered (``filter_low``/``filter_high``, :func:`fsi.motion.processing.band_pass`);
3. baseline-corrected (``baseline_order``, :func:`fsi.motion.processing.baseline_correct`);
4. scaled, one factor on all components (``scale_to`` = "pga" or "sa", of the geometric mean of
   the horizontal components).

For a spectrum, one artificial accelerogram per direction (:mod:`fsi.motion.eurocode8`): the
horizontal spectrum for x and y, the vertical one for z, each from its own seed (``seed`` + the
axis' index), so that the components are statistically independent.

The solvers evaluate the motion with :meth:`GroundMotion.at`: linear between samples (the
interpolation that the response spectrum assumes), zero before and after the record.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from . import eurocode8, processing, records, spectra

AXES = ("x", "y", "z")
#: the periods of the report's spectra [s]
SPECTRUM_PERIODS = np.concatenate([[0.0], np.geomspace(0.02, 5.0, 120)])


class MotionError(ValueError):
    """A ground motion that cannot be built; ``field`` names the scene field at fault."""

    def __init__(self, field: str, value, message: str):
        super().__init__(message)
        self.field, self.value = field, value


@dataclass(frozen=True, eq=False)
class GroundMotion:
    """Accelerations [m/s²] at t = i·dt by axis; for a spectrum also its target and check."""

    dt: float
    acc: dict[str, np.ndarray]
    scale: float = 1.0  # the factor of step 4 (1 when not scaled)
    target: dict[str, np.ndarray] = field(default_factory=dict)  # S_e at SPECTRUM_PERIODS
    band: tuple[float, float] | None = None  # the periods of the code's 90 % condition
    min_ratio: dict[str, float] = field(default_factory=dict)  # lowest PSA/S_e in the band
    damping: float = 0.05

    @property
    def duration(self) -> float:
        return self.dt * (max(a.size for a in self.acc.values()) - 1)

    def at(self, t: float) -> tuple[float, float, float]:
        """(a_x, a_y, a_z)(t), linear between samples, 0 outside the record."""
        s = t / self.dt
        i = math.floor(s)
        w = s - i
        out = [0.0, 0.0, 0.0]
        for k, axis in enumerate(AXES):
            a = self.acc.get(axis)
            if a is None or i < 0 or i >= a.size:
                continue
            nxt = a[i + 1] if i + 1 < a.size else 0.0
            out[k] = (1.0 - w) * a[i] + w * nxt
        return out[0], out[1], out[2]

    def spectrum(self, axis: str) -> spectra.Spectrum:
        return spectra.response_spectrum(self.acc[axis], self.dt, SPECTRUM_PERIODS, self.damping)

    def peak(self, axis: str) -> float:
        return float(np.abs(self.acc[axis]).max())


@functools.lru_cache(maxsize=16)
def build(exc) -> GroundMotion:
    """The motion of an ``Excitation`` of kind "record" (with ``components``) or "spectrum"."""
    if exc.kind == "spectrum":
        return _spectrum(exc)
    if not exc.components:
        return _one_column(exc)
    return _record(exc)


def _one_column(exc) -> GroundMotion:
    """The older one-file record (t, a [m/s²]) along ``direction``, on its own step (its
    times resampled linearly to their smallest step when they are not uniform)."""
    ts, acc = exc.samples()
    dt = float(np.min(np.diff(ts)))
    grid = np.arange(0.0, ts[-1] + 0.5 * dt, dt)
    a = np.interp(grid, ts, acc, left=0.0, right=0.0)
    return GroundMotion(dt=dt, acc={exc.direction: a}, damping=exc.damping / 100.0)


def _record(exc) -> GroundMotion:
    read = {}
    dt = None
    for i, c in enumerate(exc.components):
        where = f"excitation.components[{i}]"
        try:
            rec = records.read(c.file, c.format, c.units, c.column, c.time_column, c.dt)
        except records.RecordError as err:
            raise MotionError(f"{where}.file", c.file, str(err)) from None
        if dt is not None and abs(rec.dt - dt) > 1e-9 * dt:
            raise MotionError(
                f"{where}.file", c.file,
                f"its step {rec.dt:g} s differs from the first component's {dt:g} s: resample "
                "the components to one step",
            )  # fmt: skip
        dt = rec.dt
        read[c.direction] = rec.acc * exc.record_scale
    nyquist = 0.5 / dt
    for name in ("filter_low", "filter_high"):
        f = getattr(exc, name)
        if f is not None and f >= nyquist:
            raise MotionError(
                f"excitation.{name}", f,
                f"must be below the record's Nyquist frequency 1/(2 dt) = {nyquist:g} Hz",
            )  # fmt: skip
    n = max(a.size for a in read.values())
    acc = {}
    for axis, a in read.items():
        a = np.concatenate([a, np.zeros(n - a.size)])
        a = processing.band_pass(a, dt, exc.filter_low, exc.filter_high, exc.filter_order)
        if exc.baseline_order:
            a = processing.baseline_correct(a, dt, exc.baseline_order)
        acc[axis] = a
    factor = _scale_factor(exc, acc, dt)
    acc = {axis: a * factor for axis, a in acc.items()}
    return GroundMotion(dt=dt, acc=acc, scale=factor, damping=exc.damping / 100.0)


def _scale_factor(exc, acc: dict[str, np.ndarray], dt: float) -> float:
    if exc.scale_to == "none":
        return 1.0
    horizontal = [a for axis, a in acc.items() if axis != "z"]
    if not horizontal:
        raise MotionError(
            "excitation.scale_to", exc.scale_to, "scaling needs a horizontal component (x or y)"
        )
    if exc.scale_to == "pga":
        now = processing.geometric_mean([np.abs(a).max() for a in horizontal])
        want = exc.target_pga
    else:
        zeta = exc.damping / 100.0
        sa = [spectra.spectral_acceleration(a, dt, exc.target_period, zeta) for a in horizontal]
        now = processing.geometric_mean(sa)
        want = exc.target_sa
    if not now > 0:
        raise MotionError("excitation.scale_to", exc.scale_to, "the record is zero: cannot scale")
    return want / now


def band_of(exc) -> tuple[float, float]:
    """The periods where the code's 90 % condition is checked: [0.2 T1, 2 T1] or the band."""
    if exc.fundamental_period is not None:
        return 0.2 * exc.fundamental_period, 2.0 * exc.fundamental_period
    return exc.period_min, exc.period_max


def _spectrum(exc) -> GroundMotion:
    band = band_of(exc)
    S = eurocode8.HORIZONTAL[exc.spectrum_type][exc.ground_type][0]
    acc, target, ratio = {}, {}, {}
    for axis in exc.directions:
        if axis == "z":

            def fn(T):
                return eurocode8.vertical_spectrum(T, exc.amplitude, exc.spectrum_type,
                                                   exc.damping)  # fmt: skip

            pga = exc.amplitude * eurocode8.VERTICAL[exc.spectrum_type][0]
        else:

            def fn(T):
                return eurocode8.elastic_spectrum(T, exc.amplitude, exc.ground_type,
                                                  exc.spectrum_type, exc.damping)  # fmt: skip

            pga = exc.amplitude * S
        try:
            gen = eurocode8.compatible_accelerogram(
                fn, band, pga=pga, dt=exc.time_step, rise=exc.rise_time,
                strong=exc.strong_duration, decay=exc.decay_time, envelope_kind=exc.envelope,
                damping=exc.damping, seed=exc.seed + AXES.index(axis),
            )  # fmt: skip
        except ValueError as err:
            raise MotionError("excitation.seed", exc.seed, str(err)) from None
        acc[axis] = gen.acc
        target[axis] = fn(SPECTRUM_PERIODS)
        ratio[axis] = gen.min_ratio
    return GroundMotion(
        dt=exc.time_step, acc=acc, target=target, band=band, min_ratio=ratio,
        damping=exc.damping / 100.0,
    )  # fmt: skip


def describe(motion: GroundMotion, duration: float) -> list[str]:
    """Lines for ``fsi check``: each axis' peak, the step and length, the scale, the check."""
    g = records.G0
    short = " (shorter than the run: zero after it)" if motion.duration < duration else ""
    rows = [
        ("ground motion", f"{', '.join(motion.acc)}: dt = {motion.dt:g} s, "
                          f"{motion.duration:.4g} s long{short}"),
    ]  # fmt: skip
    for axis in motion.acc:
        pga = motion.peak(axis)
        rows.append((f"  PGA along {axis}", f"{pga:.4g} m/s² ({pga / g:.4g} g)"))
    if motion.scale != 1.0:
        rows.append(("  scale factor", f"{motion.scale:.4g}"))
    if motion.band is not None:
        lo, hi = motion.band
        for axis, r in motion.min_ratio.items():
            rows.append(
                (f"  EN 1998-1 check ({axis})",
                 f"lowest PSA/S_e in {lo:g}–{hi:g} s = {100 * r:.1f} % (>= 90 %, §3.2.3.1.2)")
            )  # fmt: skip
    return [f"{label:<25}= {text}" for label, text in rows]
