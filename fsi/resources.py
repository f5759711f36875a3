"""What a scene will cost before it runs: particles, degrees of freedom, steps, memory, time.

    memory ≈ M_base + N · b_dim + N · 128 B
                                           N = fluid + boundary particles; the last term is
                                           the accumulator of the symmetric pair loop
    wall   ≈ steps · N · c_dim / threads   steps ≈ duration / Δt_rest (a lower bound: Δt
                                           shrinks when the liquid moves, eq. 12)

b_dim and c_dim were measured with ``FluidSolver`` (tracemalloc peak of the set-up divided by
N; the wall time of 20 steps after 3 warm-up steps, one Numba thread) on spacings 0.02 and
0.01 m: 2D 746 B and 0.6–1.4 µs, 3D 1434 B and 1.1–1.2 µs per particle (per step), on the
2-core development machine shared with other jobs (load ≈ 1). The constants below round
those up; ``tests/test_reliability_resources.py`` checks b_dim against a fresh measurement.
M_base is the interpreter with NumPy, Numba and DOLFINx loaded.
"""

from __future__ import annotations

import math
import os

BYTES_PER_PARTICLE = {2: 800.0, 3: 1500.0}
SECONDS_PER_PARTICLE_STEP = {2: 1.0e-6, 3: 1.2e-6}
BASE_MEMORY = 400e6  # B
BYTES_PER_DOF = 2000.0  # sparse LU (MUMPS) of a shell: factors and workspace, generous


def available_memory() -> tuple[float, float]:
    """(available, total) memory of this machine in bytes (/proc/meminfo, else sysconf)."""
    try:
        info = {}
        with open("/proc/meminfo") as f:
            for line in f:
                key, _, rest = line.partition(":")
                info[key] = float(rest.split()[0]) * 1024
        return info.get("MemAvailable", info["MemTotal"]), info["MemTotal"]
    except (OSError, KeyError, ValueError, IndexError):
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
        return float(total), float(total)


def estimate(scene, dofs: int = 0, threads: int = 1) -> dict:
    """The resource estimate of a scene (see the module docstring)."""
    d = scene.derived
    n = (d.n_fluid or 0) + (d.n_boundary or 0)
    dim = scene.dimension
    steps = math.ceil(scene.duration / d.dt_estimate) if scene.has_fluid else 0
    if scene.has_structure and scene.structure.analysis == "dynamic" and not scene.has_fluid:
        steps = math.ceil(scene.duration / scene.structure.time_step)
    buffers = 0
    if scene.has_fluid:  # the accumulator of the symmetric pair loop (any thread count)
        from fsi.fluid.equations import buffer_bytes

        buffers = buffer_bytes(n)
    memory = BASE_MEMORY + n * BYTES_PER_PARTICLE[dim] + buffers + dofs * BYTES_PER_DOF
    wall = steps * n * SECONDS_PER_PARTICLE_STEP[dim] / max(threads, 1)
    return {
        "particles": n,
        "dofs": dofs,
        "steps": steps,
        "memory_bytes": float(memory),
        "rate_buffer_bytes": float(buffers),
        "wall_time_s": float(wall) if scene.has_fluid else None,
    }


def human_bytes(b: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if abs(b) < 1000 or unit == "PB":
            return f"{b:.3g} {unit}"
        b /= 1000
    raise AssertionError


def human_time(s: float) -> str:
    if s < 120:
        return f"{s:.3g} s"
    if s < 7200:
        return f"{s / 60:.3g} min"
    if s < 2 * 86400:
        return f"{s / 3600:.3g} h"
    return f"{s / 86400:.3g} days"


class NotEnoughMemoryError(Exception):
    pass


def check_memory(est: dict) -> None:
    """Refuse a run whose memory estimate exceeds the memory available now."""
    avail, total = available_memory()
    if est["memory_bytes"] > avail:
        raise NotEnoughMemoryError(
            f"the run needs about {human_bytes(est['memory_bytes'])} of memory "
            f"({est['particles']:,} particles, {est['dofs']:,} dofs) and this machine has "
            f"{human_bytes(avail)} available ({human_bytes(total)} in all): coarsen "
            "fluid.numerics.spacing, or pass --ignore-memory to run anyway"
        )
