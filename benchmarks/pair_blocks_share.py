"""How the pair blocks' count deals the pair loop's work to two threads: this tree's cut against
an earlier revision's, on one state of the flowing 3D dam break of `fsi bench sph`.

The parallel loop over the K blocks of `fsi.fluid.equations.pair_blocks` deals them to the
threads in contiguous equal shares, so each thread's work is the sum of its blocks' pairs. For
the state after ``--warm`` steps this prints, for both cuts, K, the two halves' shares of the
pairs within 2h (the pairs whose terms are evaluated), and the time of one evaluation of this
tree's `compute_rates_sym` with each cut on one and two threads (wall time, ``--reps`` calls,
the rounds in turns old, new, old, new), the two-thread speed-up of each, the largest
difference of the accelerations between the cuts (the order of the sums) and the load average.

    python benchmarks/pair_blocks_share.py [--particles 5.7e4] [--warm 2000] [--old 6fcb60c]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numba
import numpy as np
from pair_loop_order import old_equations  # benchmarks/: the script's folder


def halves(blocks, pos, h) -> tuple[float, float]:
    """The shares of the pairs within 2h of blocks 0 .. K/2 − 1 and K/2 .. K − 1."""
    n = pos.shape[0]
    a = np.repeat(np.arange(n), np.diff(blocks.pstart))
    d = pos[a] - pos[blocks.pairs.astype(np.int64)]
    inside = np.einsum("ij,ij->i", d, d) < (2.0 * h) ** 2
    per = np.concatenate([[0], np.cumsum(np.bincount(a[inside], minlength=n))])
    k = len(blocks.start) - 1
    first = per[blocks.start[k // 2]] / per[n]
    return first, 1.0 - first


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--particles", type=float, default=5.7e4, help="fluid particles")
    ap.add_argument("--warm", type=int, default=2000, help="steps before the timings")
    ap.add_argument("--reps", type=int, default=10)
    ap.add_argument("--old", default="6fcb60c", help="the revision whose cut is compared")
    args = ap.parse_args()

    from fsi.fluid import equations as eq
    from fsi.fluid.solver import FluidSolver
    from fsi.studies.sph_bench import dam_break_3d

    root = Path(__file__).resolve().parents[1]
    old = old_equations(args.old, root, Path(tempfile.mkdtemp()))
    s = FluidSolver(dam_break_3d(args.particles, args.warm + 10))
    for _ in range(args.warm):
        s.step()
    nbr, count = s.search.nbr, s.search.count
    cuts = {
        "old": eq.PairBlocks(*old.pair_blocks(nbr, count, s.kind)),
        "new": eq.pair_blocks(nbr, count, s.kind),
    }
    n = s.pos.shape[0]
    print(f"{n} particles, step {args.warm}, t = {s.time:.3f} s")
    for name, b in cuts.items():
        first, second = halves(b, s.pos, s.h)
        print(f"{name}: K = {len(b.start) - 1}, halves of the pairs within 2h {first:.3f} / "
              f"{second:.3f}")  # fmt: skip

    def evaluate(b, reps):
        buf = eq.rate_buffer(b, n)
        acc, drho, de, vsig = np.zeros((n, 3)), np.zeros(n), np.zeros(n), np.zeros(n)
        npair = np.zeros(n, dtype=np.int64)
        call = (s.pos, s.vel, s.rho, s.pressure(), s.mass, s.kind, s.par, b, buf, acc, drho)
        eq.compute_rates_sym(*call, de, vsig, npair)
        t0 = time.perf_counter()
        for _ in range(reps):
            eq.compute_rates_sym(*call, de, vsig, npair)
        return (time.perf_counter() - t0) / reps * 1e3, acc

    times: dict = {}
    accs = {}
    for threads in (1, 2, 1, 2):
        numba.set_num_threads(threads)
        for name in ("old", "new"):
            ms, accs[name] = evaluate(cuts[name], args.reps)
            times.setdefault((name, threads), []).append(ms)
            print(f"{threads} thread(s), {name} cut: {ms:.2f} ms", flush=True)
    for name in ("old", "new"):
        one, two = min(times[(name, 1)]), min(times[(name, 2)])
        print(f"{name}: two threads {one / two:.2f}x one")
    diff = np.abs(accs["old"] - accs["new"]).max() / np.abs(accs["new"]).max()
    print(f"accelerations of the two cuts differ by {diff:.1e} of the largest")
    print("load average:", " ".join(f"{x:.2f}" for x in os.getloadavg()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
