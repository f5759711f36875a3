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

Disk (what a run writes, :func:`disk_estimate`):

    disk ≈ snapshots · (N · s_particle + dofs · s_dof) + 3 · N · s_checkpoint
           + rows · 16 B · (1 + probes)

snapshots = ⌊duration / output.interval⌋ + 1; s_particle = 93 B, the uncompressed particle
.vtu (position, velocity 3 × 8 B each, density, pressure, id 8 B, kind 4 B, the vertex cell
17 B; meshio's zlib makes it about half, measured 680 kB for 15,680 particles in motion);
s_dof = 100 B, a shell snapshot in XDMF/HDF5 and VTU (displacement, rotation, the resultants
and the frame: about 2 × 9 vectors of 3 × 8 B a vertex, 6 dofs a vertex); s_checkpoint =
1200 B, a checkpoint (measured 17.9 MB for 15,680 particles: the particle arrays and the
neighbour table), of which a run keeps two and writes a third before it replaces one; rows
of probes.csv: one a step (or a probe_interval). :func:`check_disk` refuses a run whose
estimate exceeds the free space of the output folder's file system.
"""

from __future__ import annotations

import math
import os

BYTES_PER_PARTICLE = {2: 800.0, 3: 1500.0}
SECONDS_PER_PARTICLE_STEP = {2: 1.0e-6, 3: 1.2e-6}
BASE_MEMORY = 400e6  # B
BYTES_PER_DOF = 2000.0  # sparse LU (MUMPS) of a shell: factors and workspace, generous
SNAPSHOT_BYTES_PER_PARTICLE = 93.0
SNAPSHOT_BYTES_PER_DOF = 100.0
CHECKPOINT_BYTES_PER_PARTICLE = 1200.0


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
        "disk": disk_estimate(scene, n, dofs, steps),
    }


def disk_estimate(scene, particles: int, dofs: int, steps: int) -> dict:
    """Bytes a run writes (module docstring): its snapshots, checkpoints and probes.csv."""
    out = scene.output
    dynamic = scene.has_fluid or scene.structure.analysis == "dynamic"
    snapshots = math.floor(scene.duration / out.interval + 1e-9) + 1 if dynamic else 1
    one = particles * SNAPSHOT_BYTES_PER_PARTICLE + dofs * SNAPSHOT_BYTES_PER_DOF
    checkpoints = 3 * particles * CHECKPOINT_BYTES_PER_PARTICLE if dynamic else 0.0
    rows = math.ceil(scene.duration / out.probe_interval) + 1 if out.probe_interval else steps
    probes = 16.0 * (1 + len(scene.probes)) * rows
    return {
        "snapshots": snapshots,
        "snapshot_bytes": float(one),
        "checkpoint_bytes": float(checkpoints),
        "probes_bytes": float(probes),
        "total_bytes": float(snapshots * one + checkpoints + probes),
    }


def free_disk(directory) -> float:
    """Free bytes (for this user) of the file system that will hold ``directory`` (its
    nearest existing folder)."""
    import shutil
    from pathlib import Path

    p = Path(os.path.abspath(directory))
    while not p.exists() and p != p.parent:
        p = p.parent
    return float(shutil.disk_usage(p).free)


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


class ResourceError(Exception):
    """A run that this machine cannot hold (memory, disk); the message says how to fit it."""


class NotEnoughMemoryError(ResourceError):
    pass


class NotEnoughDiskError(ResourceError):
    pass


def check_disk(est: dict, directory) -> None:
    """Refuse a run whose output (:func:`disk_estimate`) exceeds the free space for it."""
    d = est["disk"]
    free = free_disk(directory)
    if d["total_bytes"] > free:
        raise NotEnoughDiskError(
            f"the run writes about {human_bytes(d['total_bytes'])} to {directory} "
            f"({d['snapshots']:,} snapshots x {human_bytes(d['snapshot_bytes'])}, checkpoints "
            f"{human_bytes(d['checkpoint_bytes'])}, probes.csv "
            f"{human_bytes(d['probes_bytes'])}) and its disk has {human_bytes(free)} free: "
            "write fewer snapshots (a larger output.interval), a shorter scene.duration or a "
            "coarser fluid.numerics.spacing, another --out, or pass --ignore-disk"
        )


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
