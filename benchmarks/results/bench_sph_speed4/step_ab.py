"""The paper's rigid tank (scenes/rigid_tank.toml), CPU time of a step on one thread, of two
trees in turns (A B A B, each a fresh interpreter of its own tree's .venv): at rest (steps
30-630, the lattice barely moved: a list rebuild every ~90 steps) and after the wave breaks
(300 steps from t = 6.5 s: a rebuild every 3-4 steps), each step with its probes.

    .venv/bin/python benchmarks/results/bench_sph_speed4/step_ab.py OLD_TREE NEW_TREE [--rounds 2]

The state at t = 6.5 s is made once by NEW_TREE and restored in both (`save_state`)."""

import argparse
import subprocess
import sys
import textwrap
from pathlib import Path

CALM = """
import sys, time
import fsi.scene as scenes
from fsi.fluid.solver import FluidSolver
s = FluidSolver(scenes.load('scenes/rigid_tank.toml'))
for _ in range(30): s.step()
t0 = time.process_time()
for _ in range(600): s.step(); s.probe_values()
print(f'{(time.process_time() - t0) / 600 * 1e3:.3f}', s.n_rebuilds)
"""
VIOLENT = """
import pickle, sys, time
import fsi.scene as scenes
from fsi.fluid.solver import FluidSolver
s = FluidSolver(scenes.load('scenes/rigid_tank.toml'))
s.restore_state(pickle.load(open(sys.argv[1], 'rb')))
for _ in range(10): s.step()
r0 = s.n_rebuilds
t0 = time.process_time()
for _ in range(300): s.step(); s.probe_values()
print(f'{(time.process_time() - t0) / 300 * 1e3:.3f}', s.n_rebuilds - r0)
"""
MAKE = """
import pickle, sys
import fsi.scene as scenes
from fsi.fluid.solver import FluidSolver
s = FluidSolver(scenes.load('scenes/rigid_tank.toml'))
while s.time < 6.5: s.step()
pickle.dump(s.save_state(), open(sys.argv[1], 'wb'))
print(s.time, s.n_steps)
"""


def run(tree: Path, code: str, *args) -> str:
    env = {"NUMBA_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"}
    out = subprocess.run([str(tree / ".venv/bin/python"), "-c", textwrap.dedent(code), *args],
                         cwd=tree, env=env, check=True, capture_output=True, text=True)  # fmt: skip
    return out.stdout.strip().splitlines()[-1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--state", default="/tmp/rigid_tank_6.5s.pkl")
    args = ap.parse_args()
    if not Path(args.state).is_file():
        run(args.new, MAKE, args.state)
    for r in range(args.rounds):
        for name, tree in (("old", args.old), ("new", args.new)):
            calm = run(tree, CALM).split()
            violent = run(tree, VIOLENT, args.state).split()
            print(f"round {r + 1} {name}: at rest {calm[0]} ms a step ({calm[1]} rebuilds in "
                  f"630 steps); after the wave breaks {violent[0]} ms a step ({violent[1]} "
                  f"rebuilds in 300)", flush=True)  # fmt: skip


if __name__ == "__main__":
    sys.exit(main())
