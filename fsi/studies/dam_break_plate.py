"""A dam break against an elastic plate standing on the floor: the plate's first deflection
against the published solutions of the benchmark.

The set-up of Walhorn et al. (2005, Comput. Struct. 83, 2100–2111), repeated by Idelsohn et al.
(2008), Ryzhakov et al. (2010) and Meduri et al. (2018): a water column 0.146 m × 0.292 m at the
left wall of a tank 0.584 m long; at x = 0.292 m a rubber plate 0.08 m high and 12 mm thick
clamped on the floor (E = 1 MPa, ρ = 2500 kg/m³, ν = 0; scenes/dam_break_plate.toml, a
[[wet_part]] wet on both faces, geometrically nonlinear). The surge reaches the plate at about
0.15 s, bends it downstream and overtops it.

    fsi study dam_break_plate --out benchmarks/results/dam_break_plate [--quick]

Reference. The benchmark has no experiment; its reference is the spread of the published
solutions. The first peak of the horizontal displacement of a top corner of the plate:
0.0491 m at t = 0.235 s (Meduri et al. 2018, Int. J. Numer. Meth. Eng. 113, 43–64, partitioned
PFEM) and 0.0410 m at t = 0.235 s (Ryzhakov et al. 2010, Comput. Mech. 46, 883–899, monolithic
PFEM), read from the digitised curves that solids4foam ships with its flexibleDamBreak
tutorial (referenceSolution/refSol.tsv). The study holds the run to 10 % of their mean,
0.0451 m (each of the two lies within 9 % of it), and the time of the peak to 10 % of 0.235 s.
The probe is the mid-line's top end; a corner moves ±(t/2)(1 − cos β) from it (the upstream
one further; β the top's rotation, about 4/3 of the deflection over the height: 1.3 mm at
the peak), which the comparison leaves in.

The surge's arrival, the first time the top has moved 5 mm downstream, from the same curves:
0.161 s (Meduri) and 0.154 s (Ryzhakov), mean 0.157 s (ONSET). The scene's load is the
fluid's force on the plate's particles: the pressure sampled on its faces reads low
after the impact, which leaves the plate's boundary particles pressed and the liquid held off
the face (`fsi.coupling.transfer`; the figures of both in benchmarks/results/README.md).

Prints the first peak and its time against the reference with the errors, writes the history
(CSV), the table (CSV, JSON) and the plot (PNG) into --out, per spacing.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

#: the first peak [m] of the top's horizontal displacement and its time [s] per solution
#: (module docstring)
SOLUTIONS = {"Meduri et al. 2018": (0.0491, 0.235), "Ryzhakov et al. 2010": (0.0410, 0.235)}
#: the mean of the solutions, held to the tolerance
REFERENCE = {"peak_x": 0.0451, "time_x": 0.235, "tolerance": 0.10}
#: the surge's arrival: the first time the top has moved ONSET_LEVEL downstream [s], per
#: solution (the same curves), and their mean
ONSET_LEVEL = 0.005
ONSETS = {"Meduri et al. 2018": 0.161, "Ryzhakov et al. 2010": 0.154}
ONSET = 0.157


def scene(duration: float, spacing: float | None = None):
    """The shipped scene (package data, the copy of scenes/dam_break_plate.toml)."""
    from fsi.studies.common import shipped_scene

    over = {"scene.duration": duration}
    if spacing is not None:
        over["fluid.numerics.spacing"] = spacing
    return shipped_scene("dam_break_plate", over)


def first_peak(t, x) -> dict:
    """The first maximum of the plate's deflection: the largest value before it falls back
    below half of the largest reached so far (the plate rebounds after the surge has passed),
    counted once that exceeds a quarter of the run's largest (not the particle-scale jitter
    before the surge arrives)."""
    x = np.asarray(x)
    top = np.maximum.accumulate(x)
    fallen = np.nonzero((top > 0.25 * x.max()) & (x < 0.5 * top))[0]
    i = int(np.argmax(x[: fallen[0] if fallen.size else len(x)]))
    return {"peak_x": float(x[i]), "time_x": float(t[i])}


def onset(t, x) -> float:
    """The first time the top has moved ONSET_LEVEL downstream (the surge has arrived)."""
    past = np.nonzero(np.asarray(x) > ONSET_LEVEL)[0]
    return float(t[past[0]]) if past.size else float("nan")


def judge(p: dict) -> dict:
    """Relative errors of the peak and its time against REFERENCE, and whether both hold."""
    err = {k: p[k] / REFERENCE[k] - 1.0 for k in ("peak_x", "time_x")}
    return {**err, "within": all(abs(e) <= REFERENCE["tolerance"] for e in err.values())}


def main(argv: list[str] | None = None) -> int:
    from fsi.io.atomic import write_csv, write_json
    from fsi.studies.common import case, run_cases, study_parser, tip_history, write_tip_histories

    ap = study_parser(__name__, "the scene's spacing alone, to t = 0.3 s", cases=True)
    ap.add_argument("--duration", type=float, default=None, help="[s] (default 0.35; quick 0.3)")
    ap.add_argument("--spacings", default=None, help="comma-separated [m] (default 0.00365,0.0025)")
    args = ap.parse_args(argv)
    duration = args.duration or (0.3 if args.quick else 0.35)
    spacings = (
        [float(v) for v in args.spacings.split(",")] if args.spacings
        else [None] if args.quick else [None, 0.0025]
    )  # fmt: skip
    scenes = [scene(duration, dx) for dx in spacings]
    names = [f"dx_{sc.fluid.numerics.spacing * 1e3:g}mm" for sc in scenes]
    t0 = time.perf_counter()
    results = run_cases([case(n, sc) for n, sc in zip(names, scenes, strict=True)], args)
    wall = time.perf_counter() - t0
    bad = [r for r in results if r.status not in ("complete", "skipped")]  # skipped: resumed
    if bad:
        raise RuntimeError("; ".join(f"{r.name}: {r.status} ({r.error})" for r in bad))
    print(f"dam break against an elastic plate, to t = {duration} s, {wall:.0f} s wall in all")
    for name, (px, tx) in SOLUTIONS.items():
        print(f"  {name}: first peak {px} m at t = {tx} s")
    print(f"reference: {REFERENCE['peak_x']} m at t = {REFERENCE['time_x']} s "
          f"(± {REFERENCE['tolerance']:.0%}); the surge arrives at {ONSET} s {ONSETS}")  # fmt: skip
    rows, series = [], {}
    for name, sc, r in zip(names, scenes, results, strict=True):
        dx = sc.fluid.numerics.spacing
        t, x, y = tip_history(r.directory)
        series[name] = (t, x, y)
        p = {**first_peak(t, x), "onset": onset(t, x)}
        j = judge(p)
        row = {"spacing_m": dx, "particles": r.summary["particles"],
               "wall_time_s": r.summary["wall_time_s"], **p, "error_peak_x": j["peak_x"],
               "error_time_x": j["time_x"], "within_tolerance": j["within"],
               "error_onset": p["onset"] / ONSET - 1.0}  # fmt: skip
        rows.append(row)
        print(f"  dx = {dx * 1e3:g} mm, {row['particles']} particles, "
              f"{row['wall_time_s']:.0f} s: first peak {p['peak_x']:.4f} m "
              f"({j['peak_x']:+.1%}) at t = {p['time_x']:.3f} s ({j['time_x']:+.1%}); "
              f"within: {j['within']}; the surge arrives (top {ONSET_LEVEL * 1e3:g} mm "
              f"downstream) at {p['onset']:.3f} s ({row['error_onset']:+.1%})")  # fmt: skip
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "dam_break_plate.json", {"solutions": SOLUTIONS, "reference": REFERENCE,
                                              "duration_s": duration, "rows": rows})  # fmt: skip
    write_csv(out / "dam_break_plate.csv", [list(r.values()) for r in rows], header=list(rows[0]))
    write_tip_histories(out, series)
    plot(out / "dam_break_plate.png", series)
    return 0


def plot(path: Path, series: dict) -> None:
    """The top's horizontal and vertical displacement per spacing, with the solutions' first
    peaks."""
    from fsi.io.plots import pyplot, save_figure

    fig, ax = pyplot().subplots(figsize=(6.5, 4))
    for name, (t, x, y) in series.items():
        line = ax.plot(t, x, label=f"top x, {name}")[0]
        ax.plot(t, y, "--", color=line.get_color(), label=f"top z, {name}")
    for (name, (px, tx)), m in zip(SOLUTIONS.items(), ("ko", "ks"), strict=True):
        ax.plot([tx], [px], m, mfc="none", label=f"first peak, {name}")
    ax.set(xlabel="t [s]", ylabel="displacement of the plate's top [m]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path)
