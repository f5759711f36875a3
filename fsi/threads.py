"""How many Numba threads ``fluid.numerics.threads = 0`` ("all cores") means on a busy machine.

Two effects made two threads 10–40 times slower than one on a machine where another process
held a core (issue 9): the OpenMP layer Numba uses here spin-waits between parallel regions
(OMP_WAIT_POLICY=ACTIVE behaviour), burning the core another process needs, and a thread
pinned behind a busy core stalls every parallel loop (a barrier waits for the slowest thread).

- ``fsi/__init__.py`` sets ``OMP_WAIT_POLICY=PASSIVE`` (unless the user set it) before Numba
  can load its OpenMP layer, so idle threads sleep instead of spinning;
- :func:`default_threads` counts the cores actually free: the cores this process may use
  (``sched_getaffinity``) less the 1-minute load average of other work, at least one.

The measurement (both ways, small 2D scene, machine load stated) is in the report of the
reliability branch and reproduced by ``benchmarks/threads_busy.py``.
"""

from __future__ import annotations

import os


def usable_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def default_threads(load: float | None = None) -> int:
    """Cores free of other work: usable cores minus the load average (rounded), at least 1."""
    cores = usable_cores()
    if load is None:
        try:
            load = os.getloadavg()[0]
        except OSError:
            load = 0.0
    return max(1, min(cores, int(cores - load + 0.5)))
