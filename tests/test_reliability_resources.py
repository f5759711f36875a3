"""Issue 9, items 3 and the threading item: cost estimates and the thread count on a busy
machine. References: the solver itself (its particle count, the memory it allocates measured
by tracemalloc) and the documented policy of fsi/threads.py."""

from __future__ import annotations

import os
import subprocess
import sys
import tracemalloc

import pytest

from fsi import resources
from fsi import scene as scenes


def _tank(dim):
    tank = {"length": 0.4, "width": 0.2, "height": 0.4, "fill_depth": 0.2}
    return scenes.from_dict(
        {
            "scene": {"name": "t", "dimension": dim, "duration": 0.5},
            "tank": tank if dim == 3 else {**tank, "width": 0.0},
            "fluid": {"numerics": {"spacing": 0.02, "threads": 1}},
        }
    )


@pytest.mark.parametrize("dim", [2, 3])
def test_memory_estimate_bounds_the_measured_allocation(dim):
    """The per-particle memory of fsi/resources.py covers what a FluidSolver allocates
    (tracemalloc peak of its set-up, NumPy arrays included) and is not above 2.5x of it."""
    from fsi.fluid.solver import FluidSolver

    scene = _tank(dim)
    FluidSolver(scene, warmup=False)  # first build: imports and caches out of the count
    tracemalloc.start()
    solver = FluidSolver(scene, warmup=False)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    n = solver.n_fluid + solver.n_boundary
    est = resources.estimate(scene)
    assert est["particles"] == n  # the count printed by fsi check is the one built
    per_particle = est["memory_bytes"] - resources.BASE_MEMORY
    assert peak <= per_particle <= 2.5 * peak, (peak / n, per_particle / n)


def test_steps_estimate_and_memory_refusal():
    scene = _tank(2)
    est = resources.estimate(scene)
    assert est["steps"] == pytest.approx(scene.duration / scene.derived.dt_estimate, abs=1)
    huge = {**est, "memory_bytes": 10 * resources.available_memory()[1]}
    with pytest.raises(resources.NotEnoughMemoryError, match="--ignore-memory"):
        resources.check_memory(huge)
    resources.check_memory(est)  # a small scene passes


def test_wait_policy_passive_unless_set():
    code = "import os, fsi; print(os.environ['OMP_WAIT_POLICY'])"
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    env["PYTHONPATH"] = os.getcwd()
    run = lambda e: subprocess.run(  # noqa: E731
        [sys.executable, "-c", code], env=e, capture_output=True, text=True, check=True
    ).stdout.strip()
    assert run(env) == "PASSIVE"
    assert run({**env, "OMP_WAIT_POLICY": "ACTIVE"}) == "ACTIVE"  # the user's choice wins
