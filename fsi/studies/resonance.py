"""Resonance sweep of the rigid tank (issue 3, item 6; the paper's Fig. 10) and of the paper's
deformable tank beside its rigid twin (issue 7, item 3; the paper's Fig. 15).

Harmonic base acceleration a_g = a0 sin(ω_f t) along x (body force in the tank frame) at
ω_f/ω1 = 0.8 … 1.2; for each run A_max, the highest level at the right-wall gauge above the
initial level (as the gauge reads it at t = 0; tank 0.8 m long, 0.7 m high, water 0.3 m deep,
as in scenes/rigid_tank.toml), is divided by the base displacement amplitude
w = a0/ω_f², and the time of that maximum is reported. 2D by default (minutes); --dim 3 runs
the 3D tank (width --width) at the coarser --spacing.

    fsi study resonance --out runs/resonance [--quick] [--dim 3] [--spacing 0.02]

``--tank paper`` sweeps scenes/deformable_tank.toml (5.0 × 5.5 × 8.0 m, 4 m of water, the two
Table 1 walls, f1 = 0.393 Hz) and the same tank with rigid walls (its [[wall]]s removed) at
each ratio: A_max at the right-wall gauge over w, both curves on one plot. Long: about
2 × 5 min a ratio for 10 s on an idle 2-core machine.

    fsi study resonance --tank paper --out runs/resonance-paper [--duration 10] [--ratios ...]
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from fsi.io.atomic import write_csv, write_json
from fsi.io.plots import pyplot, save_figure


def run_ratio(ratio, a0, spacing, duration, dim, width, kernel) -> dict:
    from fsi.fluid.cases import sloshing_scene
    from fsi.fluid.solver import FluidSolver
    from fsi.studies.sloshing_refinement import f1_theory

    f = ratio * f1_theory()
    exc = {"kind": "harmonic", "amplitude": a0, "frequency": f, "direction": "x"}
    scene = sloshing_scene(spacing=spacing, duration=duration, amplitude=0.0, dim=dim,
                           width=width, excitation=exc, kernel=kernel, height=0.7)  # fmt: skip
    t0 = time.perf_counter()
    s = FluidSolver(scene)
    eta0 = s.probe_values()["eta_right"]  # initial level as read by the gauge (≈ H)
    amax, tmax = -np.inf, 0.0
    while s.time < duration:
        s.step()
        if s.n_steps % 10 == 0:
            rise = s.probe_values()["eta_right"] - eta0
            if rise > amax:
                amax, tmax = rise, s.time
    w = a0 / (2 * math.pi * f) ** 2
    return {
        "ratio": ratio,
        "frequency_hz": f,
        "A_max_m": amax,
        "w_m": w,
        "A_max_over_w": amax / w,
        "t_max_s": tmax,
        "wall_time_s": time.perf_counter() - t0,
        "particles": s.n_fluid + s.n_boundary,
    }


def run_paper_ratio(ratio: float, duration: float, deformable: bool, spacing=None) -> dict:
    """One run of the paper's tank at ω_f/ω1 = ratio (deformable, or its [[wall]]s removed)."""
    import dataclasses

    from fsi import scene as scenes
    from fsi.driver import CoupledModel, FluidModel

    base = scenes.load(Path(__file__).resolve().parents[2] / "scenes" / "deformable_tank.toml")
    over = {"scene.duration": duration, "excitation.frequency": ratio * base.derived.f1}
    if spacing:
        over["fluid.numerics.spacing"] = spacing
    scene = base.with_overrides(over)
    gauge = [p for p in scene.probes if p.name == "gauge_right"]
    if not deformable:
        scene = dataclasses.replace(scene, walls=(), probes=tuple(gauge))
    t0 = time.perf_counter()
    model = CoupledModel(scene) if deformable else FluidModel(scene)
    fluid = model.fluid if deformable else model
    eta0 = fluid.probe_values()["gauge_right"]
    amax, t_max = -np.inf, 0.0
    while model.time < duration - 1e-9:
        model.step()
        if model.steps % 5 == 0:
            eta = fluid.probe_values()["gauge_right"] - eta0
            if eta > amax:
                amax, t_max = eta, model.time
    a0 = scene.excitation.amplitude
    f = scene.excitation.frequency
    w = a0 / (2 * math.pi * f) ** 2
    return {
        "ratio": ratio,
        "deformable": deformable,
        "frequency_hz": f,
        "A_max_m": amax,
        "t_at_max_s": t_max,
        "w_m": w,
        "A_max_over_w": amax / w,
        "wall_time_s": time.perf_counter() - t0,
    }


def main_paper(args) -> int:
    ratios = [float(r) for r in args.ratios.split(",")] if args.ratios else [0.9, 1.0, 1.1]
    duration = args.duration or 10.0
    print(f"paper's tank, rigid and deformable, {duration} s, ratios {ratios}")
    print(f"{'w_f/w1':>7} {'walls':>10} {'A_max [m]':>9} {'t_max':>6} {'A_max/w':>8} {'wall':>6}")
    rows = []
    for r in ratios:
        for deformable in (False, True):
            row = run_paper_ratio(r, duration, deformable, args.spacing)
            rows.append(row)
            kind = "deformable" if deformable else "rigid"
            print(f"{r:7.3f} {kind:>10} {row['A_max_m']:9.4f} {row['t_at_max_s']:6.2f} "
                  f"{row['A_max_over_w']:8.3f} {row['wall_time_s']:6.0f}", flush=True)  # fmt: skip
    args.out.mkdir(parents=True, exist_ok=True)
    write_json(args.out / "resonance_paper.json", {"rows": rows, "duration": duration})
    write_csv(args.out / "resonance_paper.csv", rows)
    fig, ax = pyplot().subplots(figsize=(5, 3.5))
    for deformable, style in ((False, "o-"), (True, "s--")):
        sel = [r for r in rows if r["deformable"] == deformable]
        label = "deformable" if deformable else "rigid"
        ax.plot([r["ratio"] for r in sel], [r["A_max_over_w"] for r in sel], style, label=label)
    ax.set(xlabel="ω_f / ω1", ylabel="A_max / w", title="paper's tank (Fig. 15)")
    ax.legend()
    fig.tight_layout()
    save_figure(fig, args.out / "resonance_paper.png")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="fsi study resonance", description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=Path("runs/resonance"))
    ap.add_argument("--quick", action="store_true", help="3 ratios, 2 s, dx = 0.04")
    ap.add_argument("--dim", type=int, default=2, choices=[2, 3])
    ap.add_argument("--spacing", type=float, default=None, help="default 0.02 (2D), 0.03 (3D)")
    ap.add_argument("--width", type=float, default=0.5, help="tank width in 3D [m] (paper: 0.5)")
    ap.add_argument("--duration", type=float, default=None, help="default 8 s")
    ap.add_argument(
        "--a0",
        type=float,
        default=0.05 * 9.81,
        help="peak base acceleration [m/s2] (0.05 g, scenes/rigid_tank.toml)",
    )
    ap.add_argument("--kernel", default="wendland", choices=["cubic", "wendland"])
    ap.add_argument("--ratios", default=None, help="comma list of ω_f/ω1 (default 0.8 … 1.2)")
    ap.add_argument("--tank", default="small", choices=["small", "paper"],
                    help="small: the 0.8 m rigid tank; paper: the deformable tank and its "
                    "rigid twin")  # fmt: skip
    args = ap.parse_args(argv)
    if args.tank == "paper":
        return main_paper(args)
    ratios = [0.8, 1.0, 1.2] if args.quick else [0.8, 0.9, 0.95, 1.0, 1.05, 1.1, 1.2]
    if args.ratios:
        ratios = [float(r) for r in args.ratios.split(",")]
    dx = args.spacing or (0.04 if args.quick else (0.02 if args.dim == 2 else 0.03))
    duration = args.duration or (2.0 if args.quick else 8.0)
    print(f"resonance sweep, {args.dim}D, dx = {dx} m, a0 = {args.a0} m/s2, {duration} s")
    print(
        f"{'w_f/w1':>7} {'f [Hz]':>7} {'A_max [mm]':>10} {'t_max':>6} {'w [mm]':>8} {'A_max/w':>8}"
        f" {'wall':>6}"
    )
    rows = []
    for r in ratios:
        row = run_ratio(r, args.a0, dx, duration, args.dim, args.width, args.kernel)
        rows.append(row)
        print(f"{r:7.2f} {row['frequency_hz']:7.3f} {1e3 * row['A_max_m']:10.2f} "
              f"{row['t_max_s']:6.2f} {1e3 * row['w_m']:8.3f} {row['A_max_over_w']:8.2f} "
              f"{row['wall_time_s']:6.1f}", flush=True)  # fmt: skip
    args.out.mkdir(parents=True, exist_ok=True)
    write_json(args.out / "resonance.json", {"rows": rows, "dim": args.dim, "spacing": dx})
    write_csv(args.out / "resonance.csv", rows)
    fig, ax = pyplot().subplots(figsize=(5, 3.5))
    ax.plot([r["ratio"] for r in rows], [r["A_max_over_w"] for r in rows], "o-")
    ax.set(xlabel="ω_f / ω1", ylabel="A_max / w", title=f"{args.dim}D, dx = {dx} m")
    fig.tight_layout()
    save_figure(fig, args.out / "resonance.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
