"""Hydrostatic wall pressure, DBC against mDBC, with and without δ-SPH (issue 12, item 4).

Still water 0.2 m deep in a 2D tank 0.2 m long (`cases.hydrostatic_scene`). Over the second
half of the run, the pressure of the first layer of boundary particles of the left wall
(x = −dx/2) and of a probe on the wall line (x = 0, MLS-corrected, `FluidSolver.sample_pressure`)
at 0.1 H and 0.5 H are compared with ρ0 g (H − z) (hydrostatics): the mean bias and the noise
(standard deviation over particles and time), as fractions of ρ0 g H. Writes wall_pressure.json
and .csv into --out.

    fsi study wall_pressure --out runs/wall-pressure [--spacing 0.01] [--duration 2]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from fsi.fluid.boundaries import layers_needed
from fsi.io.atomic import write_csv, write_json

RHO0, G = 1000.0, 9.81


def run_case(wall: str, delta: float, spacing: float, duration: float, h_ratio: float) -> dict:
    from fsi.fluid.solver import FluidSolver
    from fsi.scene.cases import hydrostatic_scene

    layers = layers_needed(wall, h_ratio)
    scene = hydrostatic_scene(dim=2, spacing=spacing, duration=duration, kernel="wendland",
                              wall=wall, density_diffusion=delta, h_ratio=h_ratio,
                              boundary_layers=layers,
                              reinit="mls" if delta == 0 else "none")  # fmt: skip
    s = FluidSolver(scene)
    depth = scene.tank.fill_depth
    scale = RHO0 * G * depth
    zp = np.array([0.1 * depth, 0.5 * depth])
    probes = np.column_stack([np.zeros(2), np.zeros(2), zp])
    part, probe = [], []
    t0 = time.perf_counter()
    while s.time < duration:
        s.step()
        if s.n_steps % 10 == 0 and s.time >= 0.5 * duration:
            p = s.pressure()
            first = (s.kind == 1) & (s.side == 1) & (s.pos[:, 0] > -spacing)
            first &= s.pos[:, 2] < depth - 2 * s.h  # below the contact line
            part.append((p[first] - RHO0 * G * (depth - s.pos[first, 2])) / scale)
            probe.append((s.sample_pressure(probes) - RHO0 * G * (depth - zp)) / scale)
    part, probe = np.concatenate(part), np.array(probe)
    return {
        "wall": wall,
        "delta": delta,
        "reinit": scene.fluid.numerics.reinit,
        "spacing": spacing,
        "h_ratio": h_ratio,
        "wall_particles_bias": float(part.mean()),
        "wall_particles_noise": float(part.std()),
        "probe_0.1H_bias": float(probe[:, 0].mean()),
        "probe_0.1H_noise": float(probe[:, 0].std()),
        "probe_0.5H_bias": float(probe[:, 1].mean()),
        "probe_0.5H_noise": float(probe[:, 1].std()),
        "wall_time_s": time.perf_counter() - t0,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="fsi study wall_pressure",
                                 description=__doc__.split("\n")[0])  # fmt: skip
    ap.add_argument("--out", type=Path, default=Path("runs/wall-pressure"))
    ap.add_argument("--spacing", type=float, default=0.01)
    ap.add_argument("--duration", type=float, default=2.0)
    ap.add_argument("--h-ratio", type=float, default=1.5)
    args = ap.parse_args(argv)
    print(f"hydrostatic wall pressure, 2D, H = 0.2 m, dx = {args.spacing} m, "
          f"h = {args.h_ratio} dx, {args.duration} s; fractions of rho0 g H")  # fmt: skip
    print(f"{'wall':>5} {'delta':>5} {'particles bias':>14} {'noise':>7} {'probe 0.1H':>10} "
          f"{'noise':>7} {'probe 0.5H':>10} {'noise':>7}")  # fmt: skip
    rows = []
    for wall in ("dbc", "mdbc"):
        for delta in (0.0, 0.1):
            r = run_case(wall, delta, args.spacing, args.duration, args.h_ratio)
            rows.append(r)
            print(f"{wall:>5} {delta:5.2f} {r['wall_particles_bias']:+14.3%} "
                  f"{r['wall_particles_noise']:7.3%} {r['probe_0.1H_bias']:+10.3%} "
                  f"{r['probe_0.1H_noise']:7.3%} {r['probe_0.5H_bias']:+10.3%} "
                  f"{r['probe_0.5H_noise']:7.3%}", flush=True)  # fmt: skip
    args.out.mkdir(parents=True, exist_ok=True)
    write_json(args.out / "wall_pressure.json", {"rows": rows})
    write_csv(args.out / "wall_pressure.csv", rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
