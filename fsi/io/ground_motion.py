"""The input ground motion of a run, as the report shows it and as a file to reuse.

For a run whose ``[excitation]`` is a record (components) or a Eurocode 8 spectrum:

    OUT/ground_motion.png   acceleration, velocity and displacement of each axis against time
                            (v and d integrated from rest, fsi.motion.processing.integrate),
                            and the 5 % pseudo-acceleration spectrum of each axis beside the
                            target spectrum, its 90 % line and the band of the code's check
    OUT/ground_motion.csv   t [s] and a_x, a_y, a_z [m/s²] as the solvers used them

Both are made from the resolved scene (the record read and processed again, or the
accelerogram generated again from its seed), so they show exactly what drove the run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fsi.io.atomic import write_text
from fsi.io.plots import pyplot, save_figure
from fsi.motion.ground import AXES, GroundMotion
from fsi.motion.processing import integrate
from fsi.motion.records import G0

COLOURS = {"x": "tab:blue", "y": "tab:orange", "z": "tab:green"}


def peaks(motion: GroundMotion) -> dict[str, dict[str, float]]:
    """PGA [m/s²], PGV [m/s] and PGD [m] of each axis."""
    out = {}
    for axis, a in motion.acc.items():
        v, d = integrate(a, motion.dt)
        out[axis] = {"pga": float(np.abs(a).max()), "pgv": float(np.abs(v).max()),
                     "pgd": float(np.abs(d).max())}  # fmt: skip
    return out


def write_csv(motion: GroundMotion, path: Path) -> Path:
    n = max(a.size for a in motion.acc.values())
    cols = [motion.dt * np.arange(n)]
    for axis in AXES:
        a = motion.acc.get(axis, np.zeros(n))
        cols.append(np.concatenate([a, np.zeros(n - a.size)]))
    rows = zip(*cols, strict=True)
    lines = ["t,a_x,a_y,a_z"] + [",".join(f"{v:.9g}" for v in row) for row in rows]
    write_text(path, "\n".join(lines) + "\n")
    return path


def figure(motion: GroundMotion, path: Path) -> Path:
    """OUT/ground_motion.png (module docstring)."""
    plt = pyplot()
    fig = plt.figure(figsize=(11, 7.5))
    grid = fig.add_gridspec(3, 2, width_ratios=(1.6, 1.0))
    axes_t = [fig.add_subplot(grid[k, 0]) for k in range(3)]
    ax_s = fig.add_subplot(grid[:, 1])
    for axis, a in motion.acc.items():
        t = motion.dt * np.arange(a.size)
        v, d = integrate(a, motion.dt)
        c = COLOURS[axis]
        axes_t[0].plot(t, a / G0, lw=0.7, color=c, label=axis)
        axes_t[1].plot(t, v, lw=0.8, color=c)
        axes_t[2].plot(t, d, lw=0.8, color=c)
        sp = motion.spectrum(axis)
        ax_s.plot(sp.periods[1:], sp.psa[1:] / G0, color=c, lw=1.2, label=f"{axis}: 5 % PSA")
        if axis in motion.target:
            tgt = motion.target[axis] / G0
            ax_s.plot(sp.periods[1:], tgt[1:], color=c, lw=1.0, ls="--",
                      label=f"{axis}: EN 1998-1 target")  # fmt: skip
            ax_s.plot(sp.periods[1:], 0.9 * tgt[1:], color=c, lw=0.6, ls=":",
                      label=f"{axis}: 90 % of target")  # fmt: skip
    for ax, label in zip(axes_t, ("a [g]", "v [m/s]", "d [m]"), strict=True):
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes_t[0].legend(loc="upper right", fontsize=8, title="axis")
    axes_t[0].set_title("ground motion (v, d integrated from rest)")
    axes_t[2].set_xlabel("t [s]")
    if motion.band is not None:
        ax_s.axvspan(*motion.band, color="0.9", zorder=0, label="band of the 90 % check")
    ax_s.set_xscale("log")
    ax_s.set_xlabel("period T [s]")
    ax_s.set_ylabel("pseudo-acceleration [g]")
    ax_s.set_title(f"response spectrum, ζ = {100 * motion.damping:g} %")
    ax_s.grid(alpha=0.3, which="both")
    ax_s.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    return save_figure(fig, path)


def write(motion: GroundMotion, out: Path) -> dict:
    """Both files in ``out``; what the report needs to show them."""
    figure(motion, out / "ground_motion.png")
    write_csv(motion, out / "ground_motion.csv")
    return {
        "figure": "ground_motion.png",
        "csv": "ground_motion.csv",
        "dt": motion.dt,
        "duration": motion.duration,
        "scale": motion.scale,
        "peaks": peaks(motion),
        "band": list(motion.band) if motion.band else None,
        "min_ratio": dict(motion.min_ratio),
    }
