"""Time per structural step (issue 11, item 7: no speed loss from the structure's refactoring).

- ``wall``: N Newmark steps of the paper's two walls (scenes/deformable_tank.toml, 160 Q2 shell
  cells each) alone, ``ShellSolver(scene, fake_fluid=True)`` (the liquid at rest as the load);
- ``coupled``: N steps of the coupled Fourey plate (``fsi.coupling.cases.fourey_scene(0.05,
  0.05)``) after one warm-up step.

Wall-clock and CPU (process) time are printed: on a shared machine the CPU time is the steadier
figure. Only the public API is used, so the same file times an older checkout too:

    cd CHECKOUT && NUMBA_NUM_THREADS=1 PYTHONPATH=$PWD python PATH/TO/structure_step.py wall
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path


def wall(steps: int) -> None:
    import fsi.scene as scenes
    from fsi.structure.solver import ShellSolver

    t0 = time.perf_counter()
    s = ShellSolver(scenes.load(Path.cwd() / "scenes" / "deformable_tank.toml"), fake_fluid=True)
    s.setup_dynamics()
    t1, c1 = time.perf_counter(), time.process_time()
    for _ in range(steps):
        s.advance(s.time_step)
    t2, c2 = time.perf_counter(), time.process_time()
    print(
        f"wall: setup {t1 - t0:.3f} s, {steps} steps {t2 - t1:.3f} s "
        f"({(t2 - t1) / steps * 1e3:.3f} ms/step wall clock, {(c2 - c1) / steps * 1e3:.3f} "
        f"ms/step CPU), probes {s.probe_values()}"
    )


def coupled(steps: int) -> None:
    from fsi.coupling.cases import fourey_scene
    from fsi.driver import CoupledModel

    t0 = time.perf_counter()
    m = CoupledModel(fourey_scene(0.05, 0.05))
    m.step()  # warm-up (Numba compilation or cache load)
    t1, c1 = time.perf_counter(), time.process_time()
    for _ in range(steps):
        m.step()
    t2, c2 = time.perf_counter(), time.process_time()
    print(
        f"coupled: setup + 1 step {t1 - t0:.3f} s, {steps} steps {t2 - t1:.3f} s "
        f"({(t2 - t1) / steps * 1e3:.2f} ms/step wall clock, {(c2 - c1) / steps * 1e3:.2f} "
        f"ms/step CPU), probes {m.probe_values()}"
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case", choices=("wall", "coupled"))
    ap.add_argument("--steps", type=int, default=None, help="wall: 1000, coupled: 60")
    a = ap.parse_args(argv)
    if a.case == "wall":
        wall(a.steps or 1000)
    else:
        coupled(a.steps or 60)  # the scene's 0.05 s hold 100 steps of 5e-4 s
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
