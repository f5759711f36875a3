"""Refinement study of free first-mode sloshing (issues 3 and 12): period and damping.

The 0.8 m x 0.3 m tank of the paper, initial cosine surface of 2 mm, at rest. The spacing is
halved twice; for each run and wall treatment (DBC and mDBC side by side) the first mode is
read as the modal amplitude η1 = (2/L) Σ V_b cos(πx_b/L) (`fsi.fluid.oscillation`: no gauge
bias, no third mode) and, for comparison, on the right-wall gauge; a damped cosine is fitted to
each. Reported: the period error against linear theory ω² = g k tanh(k H), k = π/L
(f1 = 0.898 Hz), the same against the compressible theory of the run's c0
(`linear_theory.compressible_frequency`, 0.25 % slower at c0 = 10 √(gH)), the damping ratio
and logarithmic decrement against the laminar Stokes-layer estimate
(`linear_theory.stokes_layer_damping`, 0.043 % for water), the fitted convergence rate of
|error| and the wall time. Writes sloshing_refinement.json/.csv/.png into --out.

    fsi study sloshing_refinement --out runs/slosh-ref [--quick] [--spacing 0.04]
        [--walls dbc,mdbc] [--h-ratio 1.5] [--alpha 0.01] [--duration 6] [--delta 0.1]
        [--shifting 2] [--levels 1]
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from fsi.fluid.boundaries import layers_needed
from fsi.fluid.linear_theory import sloshing_frequency
from fsi.io.atomic import write_csv, write_json
from fsi.io.plots import pyplot, save_figure

L, H, G = 0.8, 0.3, 9.81


def run_one(spacing: float, duration: float, kernel: str = "wendland", threads=None,
            amplitude: float = 0.002, **numerics) -> dict:  # fmt: skip
    """One free-sloshing run: period error, damping and timing (see the module docstring)."""
    from fsi.fluid import linear_theory as lt
    from fsi.fluid.cases import sloshing_scene
    from fsi.fluid.oscillation import fit_damped_oscillation, modal_amplitude
    from fsi.fluid.solver import FluidSolver

    t0 = time.perf_counter()
    scene = sloshing_scene(spacing=spacing, duration=duration, amplitude=amplitude,
                           kernel=kernel, **numerics)  # fmt: skip
    s = FluidSolver(scene, threads=threads)
    ts, gauge, mode = [], [], []
    t1 = time.perf_counter()
    while s.time < duration:
        s.step()
        if s.n_steps % 5 == 0:
            ts.append(s.time)
            gauge.append(s.probe_values()["eta_right"])
            mode.append(modal_amplitude(s.pos, s.mass, s.rho, s.kind == 0, L))
    wall = time.perf_counter() - t1
    f1 = sloshing_frequency(L, H, G)
    fc = lt.compressible_frequency(1, L, H, s.c0) / (2 * math.pi)
    fm = fit_damped_oscillation(ts, mode, f1)
    fg = fit_damped_oscillation(ts, gauge, f1)
    return {
        "spacing": spacing,
        "H_over_dx": H / spacing,
        "wall": scene.fluid.numerics.wall,
        "h_ratio": scene.fluid.numerics.h_ratio,
        "alpha": scene.fluid.numerics.alpha,
        "delta": scene.fluid.numerics.density_diffusion,
        "reinit": scene.fluid.numerics.reinit,
        "shifting": scene.fluid.numerics.shifting,
        "particles": s.n_fluid + s.n_boundary,
        "steps": s.n_steps,
        "period_s": fm["period"],
        "period_theory_s": 1 / f1,
        "error": fm["period"] * f1 - 1,
        "error_vs_compressible": fm["period"] * fc - 1,
        "error_gauge": fg["period"] * f1 - 1,
        "zeta": fm["zeta"],
        "log_decrement": fm["log_decrement"],
        "zeta_viscous": lt.stokes_layer_damping(1, L, H, scene.fluid.viscosity),
        "amplitude_m": fm["amplitude"],
        "still_level_m": float(np.mean(gauge)),
        "wall_time_s": wall,
        "setup_time_s": t1 - t0,
        "ms_per_step": 1e3 * wall / s.n_steps,
    }


def rate(rows) -> float:
    """Slope of log |error| against log dx (least squares), NaN for fewer than two rows."""
    if len(rows) < 2:
        return float("nan")
    x = np.log([r["spacing"] for r in rows])
    y = np.log([max(abs(r["error"]), 1e-12) for r in rows])
    return float(np.polyfit(x, y, 1)[0])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="fsi study sloshing_refinement",
                                 description=__doc__.split("\n")[0])  # fmt: skip
    ap.add_argument("--out", type=Path, default=Path("runs/sloshing-refinement"))
    ap.add_argument("--quick", action="store_true", help="dx = 0.04, 0.02 over 3 s")
    ap.add_argument("--spacing", type=float, default=0.04, help="coarsest spacing [m]")
    ap.add_argument("--levels", type=int, default=None, help="number of spacings (default 3)")
    ap.add_argument("--duration", type=float, default=None, help="default 6 s (5.4 periods)")
    ap.add_argument("--walls", default="dbc,mdbc", help="comma list of wall treatments")
    ap.add_argument("--h-ratio", type=float, default=1.5)
    ap.add_argument("--alpha", type=float, default=0.01)
    ap.add_argument("--kernel", default="wendland", choices=["cubic", "wendland"])
    ap.add_argument("--delta", type=float, default=0.0, help="δ-SPH δ (with it: no MLS)")
    ap.add_argument("--shifting", type=float, default=0.0, help="particle shifting A")
    args = ap.parse_args(argv)
    extra = {"shifting": args.shifting}
    if args.delta > 0:
        extra.update(density_diffusion=args.delta, reinit="none")
    levels = args.levels or (2 if args.quick else 3)
    duration = args.duration or (3.0 if args.quick else 6.0)
    walls = args.walls.split(",")
    f1 = sloshing_frequency(L, H, G)
    print(f"first-mode sloshing, L = {L} m, H = {H} m, f1 = {f1:.4f} Hz, {duration} s, "
          f"kernel {args.kernel}, h = {args.h_ratio} dx, α = {args.alpha}, {extra}")  # fmt: skip
    print(f"{'wall':>5} {'dx [m]':>7} {'H/dx':>5} {'period':>8} {'error':>8} {'vs comp':>8} "
          f"{'gauge':>8} {'zeta':>7} {'wall [s]':>8} {'ms/step':>8}")  # fmt: skip
    rows = []
    for wall in walls:
        layers = layers_needed(wall, args.h_ratio)
        for k in range(levels):
            r = run_one(args.spacing / 2**k, duration, args.kernel, wall=wall, alpha=args.alpha,
                        h_ratio=args.h_ratio, boundary_layers=layers, **extra)  # fmt: skip
            rows.append(r)
            print(f"{wall:>5} {r['spacing']:7.4f} {r['H_over_dx']:5.0f} {r['period_s']:8.4f} "
                  f"{r['error']:+8.2%} {r['error_vs_compressible']:+8.2%} "
                  f"{r['error_gauge']:+8.2%} {r['zeta']:7.3%} {r['wall_time_s']:8.1f} "
                  f"{r['ms_per_step']:8.2f}", flush=True)  # fmt: skip
    rates = {w: rate([r for r in rows if r["wall"] == w]) for w in walls}
    print("fitted rate of |error| in dx: " + ", ".join(f"{w} {v:.2f}" for w, v in rates.items()))
    print(f"viscous (Stokes-layer) damping of water: zeta = {rows[0]['zeta_viscous']:.3%}")
    args.out.mkdir(parents=True, exist_ok=True)
    write_json(args.out / "sloshing_refinement.json", {"rows": rows, "rates": rates})
    write_csv(args.out / "sloshing_refinement.csv", rows)
    fig, (ax, bx) = pyplot().subplots(1, 2, figsize=(9, 3.6))
    for w in walls:
        mine = [r for r in rows if r["wall"] == w]
        ax.loglog([r["spacing"] for r in mine], [abs(r["error"]) for r in mine], "o-", label=w)
        bx.loglog([r["spacing"] for r in mine], [r["zeta"] for r in mine], "o-", label=w)
    bx.axhline(rows[0]["zeta_viscous"], color="k", ls=":", label="Stokes layers, water")
    ax.set(xlabel="dx [m]", ylabel="|period error|", title="first-mode period")
    bx.set(xlabel="dx [m]", ylabel="damping ratio ζ", title="first-mode damping")
    ax.legend()
    bx.legend()
    fig.tight_layout()
    save_figure(fig, args.out / "sloshing_refinement.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
