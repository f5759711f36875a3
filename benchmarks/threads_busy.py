"""Numba threads on a busy machine: ms per step of a small 2D scene, 1, 2 and 0 (fsi's
default: the count measured by fsi/threads.py's ThreadPolicy) threads,
with OMP_WAIT_POLICY ACTIVE / PASSIVE (no spin, and fsi's default: a spin of GOMP_SPINCOUNT =
10000, about 0.1 ms) and the workqueue layer, while a busy process holds one core. Run:
python benchmarks/threads_busy.py [--steps 200] (prints a table and the load; results in
benchmarks/results/threads_busy/).

Each configuration runs in a fresh interpreter (the wait policy is read when the OpenMP
runtime loads); the busy process is a pure-Python spin loop started before and killed after.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

CHILD = r"""
import json, sys, time
from fsi import scene as scenes
from fsi.fluid.solver import FluidSolver
from fsi.threads import ThreadPolicy
import numba
s = scenes.from_dict({"scene": {"name": "t", "dimension": 2, "duration": 1.0},
    "tank": {"length": 0.8, "height": 0.6, "fill_depth": 0.3},
    "fluid": {"numerics": {"spacing": 0.01, "threads": int(sys.argv[1])}},
    "excitation": {"kind": "harmonic", "amplitude_g": 0.05, "frequency_ratio": 1.0}})
sol = FluidSolver(s)
policy = ThreadPolicy(int(sys.argv[1]))  # as the driver runs it: 0 = measured
policy.start()
for _ in range(10):
    policy.step(sol.step)
n = int(sys.argv[2]); t = time.perf_counter()
for _ in range(n):
    policy.step(sol.step)
ms = 1e3 * (time.perf_counter() - t) / n
summary = policy.summary()
print(json.dumps({"ms_per_step": ms, "threads": summary["threads_used"],
    "fallbacks": summary["thread_policy"]["fallbacks"],
    "layer": numba.threading_layer(),
    "particles": sol.n_fluid + sol.n_boundary}))
"""

SPIN = "while True: pass"


def one(threads: int, steps: int, env: dict) -> dict:
    full = {**os.environ, **env, "NUMBA_NUM_THREADS": "2"}
    full.pop("OMP_NUM_THREADS", None)
    out = subprocess.run(
        [sys.executable, "-c", CHILD, str(threads), str(steps)],
        capture_output=True,
        text=True,
        env=full,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=200)
    args = ap.parse_args()
    configs = [
        (
            "omp ACTIVE",
            {
                "OMP_WAIT_POLICY": "ACTIVE",
                "GOMP_SPINCOUNT": "infinite",
                "NUMBA_THREADING_LAYER": "omp",
            },
        ),
        (
            "omp PASSIVE",
            {"OMP_WAIT_POLICY": "PASSIVE", "GOMP_SPINCOUNT": "0", "NUMBA_THREADING_LAYER": "omp"},
        ),
        (
            "omp spin 1e4",
            {
                "OMP_WAIT_POLICY": "PASSIVE",
                "GOMP_SPINCOUNT": "10000",
                "NUMBA_THREADING_LAYER": "omp",
            },
        ),
        ("workqueue", {"NUMBA_THREADING_LAYER": "workqueue"}),
    ]
    rows = []
    for busy in (False, True):
        spin = subprocess.Popen([sys.executable, "-c", SPIN]) if busy else None
        try:
            time.sleep(1.0 if busy else 0.0)
            for name, env in configs:
                for threads in (1, 2, 0):  # 0: fsi's default (the free cores)
                    r = one(threads, args.steps, env)
                    r.update(config=name, busy=busy, load=os.getloadavg()[0])
                    rows.append(r)
                    print(
                        f"{'busy' if busy else 'idle':5s} {name:12s} threads {threads}: "
                        f"{r['ms_per_step']:8.2f} ms/step  (layer {r['layer']}, "
                        f"{r['particles']} particles, load {r['load']:.2f}, steps per "
                        f"count {r['threads']}, fall-backs {r['fallbacks']})",
                        flush=True,
                    )
        finally:
            if spin is not None:
                spin.kill()
                spin.wait()
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
