"""Cost estimates and the thread count on a busy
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


def test_disk_estimate_bounds_what_a_run_writes(tmp_path):
    """The disk estimate of fsi/resources.py covers the bytes a run leaves in OUT (snapshots,
    checkpoints, probes.csv; the pictures are not counted) and is not above 4x of them.
    Reference: the files themselves, measured after the run."""
    from fsi import cli
    from fsi.io import toml_writer

    data = scenes.to_dict(_tank(2))
    data["scene"]["duration"] = 0.1
    data["output"] = {"interval": 0.02, "checkpoint_interval": 1e-9}
    data["probe"] = [{"name": "p", "kind": "pressure", "position": [0.2, 0.0, 0.02]}]
    path = tmp_path / "s.toml"
    path.write_text(toml_writer.dumps(data))
    out = tmp_path / "o"
    assert cli.main(["-q", "run", str(path), "--out", str(out)]) == 0
    scene = scenes.load(path)
    est = resources.estimate(scene)["disk"]
    written = (
        sum(
            p.stat().st_size
            for sub in ("particles", "checkpoint")
            for p in (out / sub).iterdir()
            if p.is_file()
        )
        + (out / "probes.csv").stat().st_size
    )
    assert est["snapshots"] == len(list((out / "particles").glob("*.vtu")))
    assert written <= est["total_bytes"] <= 4 * written, (written, est)


def test_run_refuses_what_the_disk_cannot_hold(tmp_path, monkeypatch, capsys):
    from fsi import cli
    from fsi.io import toml_writer

    path = tmp_path / "s.toml"
    path.write_text(toml_writer.dumps(scenes.to_dict(_tank(2))))
    monkeypatch.setattr(resources, "free_disk", lambda directory: 1000.0)
    out = tmp_path / "o"
    assert cli.main(["-q", "run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "1 kB free" in err and "output.interval" in err and "--ignore-disk" in err
    assert not out.exists() and not list(tmp_path.glob(".o.*"))
    assert cli.main(["check", str(path)]) == 0
    assert "EXCEEDS the free space" in capsys.readouterr().out
