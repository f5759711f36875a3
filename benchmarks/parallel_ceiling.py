"""What two threads can gain on this machine at all: the 2-thread speed-up of loops that
share nothing, beside the SPH pair loop's.

The goal of 1.8x for the SPH step on two threads assumes two cores that run independently.
On a virtual machine two vCPUs may share a physical core (SMT siblings on the host) or a
memory channel, and then no code reaches 2x. Two kernels measure the ceiling with Numba's
`prange` exactly as the fluid's loops use it:

- ``compute``: per element a chain of 256 dependent multiply-adds on registers (no memory
  traffic): the ceiling for arithmetic that waits on its own results (latency bound: two SMT
  siblings interleave such chains in each other's idle cycles and still reach about 2x);
- ``throughput``: independent multiply-adds over an array that stays in L1, vectorised (the
  floating-point units kept busy every cycle, as the pair loop's arithmetic is): two SMT
  siblings share those units and reach well below 2x, two cores 2x;
- ``gather``: loads at random indices into a 4 MiB table (the pair loop's reads of its
  partners' positions and velocities, in L2/L3) with a few operations on each;
- ``stream``: the sum of a 128 MiB array, chunk by chunk (memory bandwidth bound): the ceiling
  for a loop that streams its data.

Each is timed on one and on two threads in turns (1 2 2 1 ...), ``--repeats`` times, and the
median ratio printed; JSON into ``--out``.

    .venv/bin/python benchmarks/parallel_ceiling.py --out benchmarks/results/parallel_ceiling
"""

from __future__ import annotations

import argparse
import math
import os
import time
from pathlib import Path

import numba
import numpy as np
from numba import njit, prange

from fsi.io.atomic import write_json

CHUNK = 1 << 16


@njit(parallel=True, cache=True)
def compute(x, out):
    for i in prange(x.shape[0]):
        a = x[i]
        b = 1.0
        for _ in range(256):
            b = b * a + 1e-3  # a dependent chain: latency bound, in registers
        out[i] = b


@njit(parallel=True, cache=True, fastmath=True)
def throughput(x, out):
    n = 1024  # 8 KiB a block of each array: in L1
    for c in prange(x.shape[0] // n):
        lo = c * n
        for _ in range(64):
            for i in range(lo, lo + n):  # independent across i: vectorised
                out[i] = out[i] * x[i] + 1e-3


@njit(parallel=True, cache=True, fastmath=True)
def gather(table, index, out):
    for i in prange(index.shape[0]):
        j = index[i]
        a = table[j, 0] - table[j, 1]
        b = table[j, 2] * table[j, 3]
        out[i] = math.sqrt(a * a + b * b + 1.0)


@njit(parallel=True, cache=True)
def stream(x):
    chunks = (x.shape[0] + CHUNK - 1) // CHUNK
    part = np.zeros(chunks)
    for c in prange(chunks):
        s = 0.0
        for i in range(c * CHUNK, min(x.shape[0], (c + 1) * CHUNK)):
            s += x[i]
        part[c] = s
    return part.sum()


def timed(fn, threads: int, reps: int = 3) -> float:
    numba.set_num_threads(threads)
    fn()
    t0 = time.perf_counter()
    for _ in range(reps):
        fn()
    return (time.perf_counter() - t0) / reps


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    x = rng.uniform(0.5, 0.999, 1 << 20)
    y = np.empty_like(x)
    big = rng.random(16 << 20)  # 128 MiB
    z = np.ones_like(x)
    table = rng.random((1 << 17, 4))  # 4 MiB
    index = rng.integers(0, len(table), 1 << 22)
    w = np.empty(len(index))
    kernels = {
        "compute": lambda: compute(x, y),
        "throughput": lambda: throughput(x, z),
        "gather": lambda: gather(table, index, w),
        "stream": lambda: stream(big),
    }
    result = {"load_before": os.getloadavg()[0], "kernels": {}}
    for name, fn in kernels.items():
        ratios, t1s, t2s = [], [], []
        for _ in range(args.repeats):
            a = timed(fn, 1)
            b = timed(fn, 2)
            c = timed(fn, 2)
            d = timed(fn, 1)
            t1, t2 = 0.5 * (a + d), 0.5 * (b + c)
            t1s.append(t1)
            t2s.append(t2)
            ratios.append(t1 / t2)
        r = {"one_thread_ms": 1e3 * float(np.median(t1s)), "two_threads_ms":
             1e3 * float(np.median(t2s)), "speedup": float(np.median(ratios)),
             "speedups": [float(v) for v in ratios]}  # fmt: skip
        result["kernels"][name] = r
        print(f"{name:8s} one thread {r['one_thread_ms']:8.2f} ms  two {r['two_threads_ms']:8.2f}"
              f" ms  speed-up {r['speedup']:.3f} (of {len(ratios)}: "
              f"{min(ratios):.3f}-{max(ratios):.3f})")  # fmt: skip
    result["load_after"] = os.getloadavg()[0]
    print(f"load average {result['load_before']:.2f} before, {result['load_after']:.2f} after")
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        write_json(out / "parallel_ceiling.json", result)
    return result


if __name__ == "__main__":
    main()
