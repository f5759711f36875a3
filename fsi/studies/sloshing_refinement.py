"""Refinement study of free first-mode sloshing (issue 3, item 8): speed against error.

The 0.8 m x 0.3 m tank of the paper, initial cosine surface of 2 mm, at rest. The spacing is
halved twice; for each run the right-wall gauge period is fitted and compared with linear theory
ω² = g k tanh(k H), k = π/L (f1 = 0.898 Hz). Prints error against wall time and particles and
writes sloshing_refinement.json/.csv into --out.

    fsi study sloshing_refinement --out runs/slosh-ref [--quick] [--spacing 0.02] [--kernel ...]
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

from fsi.io.atomic import write_csv, write_json
from fsi.io.plots import pyplot, save_figure

L, H, G = 0.8, 0.3, 9.81


def f1_theory(length=L, depth=H, g=G) -> float:
    """Linear first sloshing frequency [Hz]: ω² = g k tanh(k H), k = π/L."""
    k = math.pi / length
    return math.sqrt(g * k * math.tanh(k * depth)) / (2 * math.pi)


def run_one(spacing: float, duration: float, kernel: str, threads=None) -> dict:
    from fsi.fluid.cases import fit_period, sloshing_scene
    from fsi.fluid.solver import FluidSolver

    t0 = time.perf_counter()
    s = FluidSolver(sloshing_scene(spacing=spacing, duration=duration, kernel=kernel),
                    threads=threads)  # fmt: skip
    ts, ys = [], []
    every = max(1, int(round(2e-3 / s.summary()["dt_last_s"]))) if s.n_steps else 8
    t1 = time.perf_counter()
    while s.time < duration:
        s.step()
        if s.n_steps % every == 0:
            ts.append(s.time)
            ys.append(s.probe_values()["eta_right"])
    wall = time.perf_counter() - t1
    f1 = f1_theory()
    period, amp = fit_period(ts, ys, f1)
    return {
        "spacing": spacing,
        "H_over_dx": H / spacing,
        "particles": s.n_fluid + s.n_boundary,
        "steps": s.n_steps,
        "period_s": period,
        "period_theory_s": 1 / f1,
        "error": period * f1 - 1,
        "amplitude_m": amp,
        "wall_time_s": wall,
        "setup_time_s": t1 - t0,
        "ms_per_step": 1e3 * wall / s.n_steps,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="fsi study sloshing_refinement",
                                 description=__doc__.split("\n")[0])  # fmt: skip
    ap.add_argument("--out", type=Path, default=Path("runs/sloshing-refinement"))
    ap.add_argument("--quick", action="store_true", help="dx = 0.04, 0.02, 0.01 over 2.5 s")
    ap.add_argument("--spacing", type=float, default=None, help="coarsest spacing [m]")
    ap.add_argument("--duration", type=float, default=None)
    ap.add_argument("--kernel", default="wendland", choices=["cubic", "wendland"])
    args = ap.parse_args(argv)
    dx0 = args.spacing or (0.04 if args.quick else 0.02)
    duration = args.duration or (2.5 if args.quick else 3.5)
    rows = []
    print(f"first-mode sloshing, L = {L} m, H = {H} m, f1 = {f1_theory():.4f} Hz, "
          f"{duration} s, kernel {args.kernel}")  # fmt: skip
    print(f"{'dx [m]':>8} {'H/dx':>5} {'particles':>9} {'period [s]':>10} {'error':>8} "
          f"{'wall [s]':>8} {'ms/step':>8}")  # fmt: skip
    for k in range(3):
        r = run_one(dx0 / 2**k, duration, args.kernel)
        rows.append(r)
        print(f"{r['spacing']:8.4f} {r['H_over_dx']:5.0f} {r['particles']:9d} "
              f"{r['period_s']:10.4f} {r['error']:+8.2%} {r['wall_time_s']:8.1f} "
              f"{r['ms_per_step']:8.2f}", flush=True)  # fmt: skip
    args.out.mkdir(parents=True, exist_ok=True)
    write_json(args.out / "sloshing_refinement.json", {"rows": rows})
    write_csv(args.out / "sloshing_refinement.csv", rows)
    fig, ax = pyplot().subplots(figsize=(5, 3.6))
    ax.loglog([r["wall_time_s"] for r in rows], [abs(r["error"]) for r in rows], "o-")
    for r in rows:
        ax.annotate(f"H/dx={r['H_over_dx']:.0f}", (r["wall_time_s"], abs(r["error"])))
    ax.set(xlabel="wall time [s]", ylabel="|period error|", title="first-mode sloshing")
    fig.tight_layout()
    save_figure(fig, args.out / "sloshing_refinement.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
