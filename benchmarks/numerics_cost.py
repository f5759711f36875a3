"""CPU time of the fluid-numerics candidates of `fsi study numerics_front`, interleaved.

The study's CPU s per case come from runs at different times, under different loads; this
script times the candidates named on the command line in one process, one Numba thread,
taking turns (A B C … C B A, ``--rounds`` times), on the study's free first-mode sloshing at
dx = 0.02 m (`fsi.studies.sloshing_refinement.case`: 16 008 particles, the boundary layers
each kernel needs) for ``--duration`` seconds of simulated time after a short warm-up run of
each. Printed: the least CPU s (time.process_time) of each over the rounds per simulated
second, its steps (Δt = cfl·h/c0 grows with h), the CPU s per step, the ratio to the first
candidate, the neighbours per particle and the 3D pair work relative to the scene preset
(`fsi.studies.numerics_front.cost_3d`), and the load average.

    .venv/bin/python benchmarks/numerics_cost.py scene,h2.4-laminar-mls-repulsion,...
        [--duration 2] [--rounds 2]
"""

from __future__ import annotations

import argparse
import os
import time


def once(name: str, duration: float) -> tuple[float, int, float]:
    """CPU s of the time loop, steps and neighbours per particle of one run."""
    from fsi.driver import drive, model_for
    from fsi.studies import numerics_front, sloshing_refinement

    num = numerics_front.fields(name) | {"threads": 1}
    scene = sloshing_refinement.case(0.02, duration, **num).scene
    model = model_for(scene)
    t0 = time.process_time()
    drive(model, scene, None, observers=[])
    cpu = time.process_time() - t0
    fluid = model.fluid
    return cpu, fluid.n_steps, 2.0 * float(fluid.npair.mean())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("candidates", help="comma list of numerics_front.CANDIDATES")
    ap.add_argument("--duration", type=float, default=2.0, help="simulated s a run")
    ap.add_argument("--rounds", type=int, default=2)
    args = ap.parse_args()

    import numba

    from fsi.studies import numerics_front

    numba.set_num_threads(1)
    names = [n.strip() for n in args.candidates.split(",") if n.strip()]
    for n in names:
        once(n, 0.05)
    cpu: dict[str, list[float]] = {n: [] for n in names}
    steps, neighbours = {}, {}
    for r in range(args.rounds):
        for n in names if r % 2 == 0 else names[::-1]:
            c, steps[n], neighbours[n] = once(n, args.duration)
            cpu[n].append(c)
            print(f"round {r} {n:36s} {c:7.3f} CPU s, {steps[n]} steps", flush=True)
    base = min(cpu[names[0]])
    print(f"{'candidate':36s} {'CPU s/s':>7s} {'steps':>6s} {'us/step':>7s} "
          f"{'ratio':>5s} {'neigh':>5s} {'3D':>4s}")  # fmt: skip
    for n in names:
        c = min(cpu[n])
        print(f"{n:36s} {c / args.duration:7.3f} {steps[n]:6d} {1e6 * c / steps[n]:7.0f} "
              f"{c / base:5.2f} {neighbours[n]:5.1f} "
              f"{numerics_front.cost_3d(numerics_front.CANDIDATES[n]):4.1f}")  # fmt: skip
    print("load average", os.getloadavg())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
