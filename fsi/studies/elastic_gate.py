"""The elastic gate of Antoci, Gallati & Sibilla (2007): the free end's displacement against the
experiment, at two spacings.

A water column 0.1 m wide and 0.14 m high is held by a rubber gate 0.079 m long and 5 mm thick,
clamped at its top, free at its foot; at t = 0 the water pushes the gate open and flows out
under it (scenes/elastic_gate.toml, a [[wet_part]] wet on both faces, geometrically nonlinear).

    fsi study elastic_gate --out benchmarks/results/elastic_gate [--quick] [--spacings 0.002,...]

Reference, the experiment. The free end's displacement measured by Antoci et al. (2007,
Comput. Struct. 85, 879–890): the horizontal one rises to its peak of 0.040–0.045 m at
t = 0.10–0.15 s, the vertical one to 0.010–0.015 m (EXPERIMENT). The paper is closed access and
no digitised curve of it was found in the sources this project can search (SPHinXsys,
TrixiParticles, PySPH, DualSPHysics, the CoCoNuT, Chrono and REEF3D reproductions keep the
set-up or their own results; a Chrono::FSI validation script reads digitised files, Ex10X.txt
and Ex10Y.txt, that none of them stores), so the experiment is known here only as these bands,
read from the published comparisons with it; they are no measurement of ours, and their
middle is no measured value. The study holds the model to the issue's 10 % of the bands
(`judge`: the distance from the nearer edge, 0 inside) and prints the errors against their
middles beside it.

Reference, another code. SPHinXsys' own run of the gate (tests/2d_examples/test_2d_elastic_gate,
regression_test_tool/Observer_Position_Run_0_result.xml: the observer at the foot's downstream
corner; a 2D plane-strain solid, E = 7.8 MPa, ν = 0.47, ρ = 1100 kg/m³, c0 = 20 √(gH), Δ = 2.5
mm, its foot on the floor): the horizontal peak 0.0464 m, the vertical 0.0202 m (SPHINXSYS; the
observer records per step, not its time). A plane-strain strip bends with E/(1 − ν²) = 10.0
MPa, so the study runs the gate once more with E = 10.0 MPa, ν = 0 at Δ = 2 mm (case
"sphinxsys_stiffness") and holds its horizontal peak to 10 % of SPHinXsys'. Two small
differences are left in: SPHinXsys' observer (0.9 mm up from the foot, at its downstream
corner) moves about 1 mm less than the mid-line's end, and its foot stands on the floor, so
its gate takes ρ g 2.5 mm more pressure everywhere (2.5 % of the mean load).

Material. The paper's rubber, E = 12 MPa and ρ = 1100 kg/m³, as a linear elastic beam with
large rotations (the bending strain κ t/2 stays about 2 %, κ ≈ θ/L with θ ≈ 0.7 rad at the free
end, where the Mooney–Rivlin law some reproductions use is linear to a few per cent), and ν = 0:
the gate is a strip free to contract across its width, whose bending stiffness is E t³/12, not
the plate's E t³/(12(1 − ν²)) of a strip held at its sides. Measured at Δ = 2 mm to 0.16 s (with
the sampled pressure load): with ν = 0.4 (19 % stiffer) the horizontal peak is 0.0376 m at
0.11 s, with ν = 0 0.0398 m at 0.11 s.
Softer choices of other reproductions: E = 10 MPa (CoCoNuT, with ν = 0.49), 7.8 MPa with
ν = 0.47 in plane strain (SPHinXsys: 10.0 MPa in bending).

Load. The scene takes the fluid's force on the gate's particles (load = "particle_force",
`fsi.coupling.transfer`): 0.0415 m at 0.119 s at Δ = 2 mm. The pressure jump sampled on each
face over its own side's liquid, at the structure step 1.9e-5 s that `fsi check` accepts for
it (ρf c0 Δt_s / (ρs t) = 0.14), gave a peak 6.5 % lower and 9 ms earlier, 0.0388 m at
0.110 s (sampled 2 mm in front of the faces over the liquid of both sides, at 1e-4 s: 0.0399 m
at 0.111 s).

Prints the peaks and the time of the horizontal one per case against its reference with the
errors, writes the histories (CSV), the table (CSV, JSON) and the plot (PNG) into --out; the
figures measured are in benchmarks/results/README.md.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

#: the experiment's bands (module docstring): horizontal peak [m], its time [s], vertical peak
EXPERIMENT = {"peak_x": (0.040, 0.045), "time_x": (0.10, 0.15), "peak_y": (0.010, 0.015)}
#: SPHinXsys' peaks [m] and the bending modulus of its plane-strain strip [Pa] (docstring)
SPHINXSYS = {"peak_x": 0.0464, "peak_y": 0.0202, "E_bending": 7.8e6 / (1.0 - 0.47**2)}
TOLERANCE = 0.10  # the 10 % on the peak and on its time
SPACINGS = (0.002, 0.1 / 60)  # 50 and 60 particles across the column


def scene(spacing: float, duration: float, modulus: float | None = None):
    """The shipped scene (package data, the copy of scenes/elastic_gate.toml) at a spacing,
    with the gate's Young's modulus ``modulus`` [Pa] in place of the paper's if given."""
    from fsi.studies.common import shipped_scene

    over = {"fluid.numerics.spacing": spacing, "scene.duration": duration}
    if modulus is not None:
        over["wet_part.0.material.E"] = modulus
    return shipped_scene("elastic_gate", over)


def peaks(t, x, y) -> dict:
    """The horizontal peak of the free end and its time, and the vertical peak."""
    i = int(np.argmax(x))
    return {"peak_x": float(x[i]), "time_x": float(t[i]), "peak_y": float(np.max(y))}


def band_error(value: float, band: tuple[float, float]) -> float:
    """The relative distance of ``value`` from the band (lo, hi): 0 inside it, else from the
    nearer edge, (value − hi)/hi above it, (value − lo)/lo below it."""
    lo, hi = band
    return value / hi - 1.0 if value > hi else value / lo - 1.0 if value < lo else 0.0


def judge(p: dict) -> dict:
    """The peaks and the time of the horizontal one against EXPERIMENT: the distance from each
    band, its error against the band's middle (printed, not judged), and whether the horizontal
    peak and its time lie within TOLERANCE of their bands."""
    out = {}
    for k in ("peak_x", "time_x", "peak_y"):
        band = EXPERIMENT[k]
        out[k] = band_error(p[k], band)
        out[f"{k}_vs_middle"] = p[k] / (0.5 * (band[0] + band[1])) - 1.0
    out["within"] = all(abs(out[k]) <= TOLERANCE for k in ("peak_x", "time_x"))
    return out


def judge_sphinxsys(p: dict) -> dict:
    """The horizontal peak of the gate at SPHinXsys' bending stiffness against its peak."""
    err = p["peak_x"] / SPHINXSYS["peak_x"] - 1.0
    return {"peak_x": err, "peak_y": p["peak_y"] / SPHINXSYS["peak_y"] - 1.0,
            "within": abs(err) <= TOLERANCE}  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    from fsi.io.atomic import write_csv, write_json
    from fsi.studies.common import case, run_cases, study_parser, tip_history, write_tip_histories

    quick = "the coarse spacing (2 mm) and the SPHinXsys stiffness case, to t = 0.2 s"
    ap = study_parser(__name__, quick, cases=True)
    ap.add_argument("--spacings", default=None, help="comma-separated [m] (default 0.002,0.001667)")
    ap.add_argument("--duration", type=float, default=None, help="[s] (default 0.3; quick 0.2)")
    args = ap.parse_args(argv)
    spacings = (
        [float(v) for v in args.spacings.split(",")] if args.spacings
        else [SPACINGS[0]] if args.quick else list(SPACINGS)
    )  # fmt: skip
    duration = args.duration or (0.2 if args.quick else 0.3)
    # (name, spacing, Young's modulus or None for the paper's): the scene at each spacing, then
    # the gate at SPHinXsys' bending stiffness at the coarse spacing
    runs = [(f"dx_{dx * 1e3:g}mm", dx, None) for dx in spacings]
    runs.append(("sphinxsys_stiffness_dx_2mm", SPACINGS[0], SPHINXSYS["E_bending"]))
    scenes = [scene(dx, duration, e) for _, dx, e in runs]
    cases = [case(name, sc) for (name, _, _), sc in zip(runs, scenes, strict=True)]
    t0 = time.perf_counter()
    results = run_cases(cases, args)
    wall = time.perf_counter() - t0
    bad = [r for r in results if r.status not in ("complete", "skipped")]  # skipped: resumed
    if bad:
        raise RuntimeError("; ".join(f"{r.name}: {r.status} ({r.error})" for r in bad))
    rows, series = [], {}
    print(f"elastic gate (Antoci et al. 2007), to t = {duration} s, {wall:.0f} s wall in all")
    print(f"experiment: horizontal peak {EXPERIMENT['peak_x']} m at t = {EXPERIMENT['time_x']} s,"
          f" vertical peak {EXPERIMENT['peak_y']} m; judged: within {TOLERANCE:.0%} of the bands;"
          f" SPHinXsys (E/(1 - nu^2) = {SPHINXSYS['E_bending'] / 1e6:.2f} MPa): peaks"
          f" {SPHINXSYS['peak_x']} m, {SPHINXSYS['peak_y']} m")  # fmt: skip
    print(
        "  case                        E [MPa]  particles  wall [s]  peak x [m]  t_peak [s]"
        "  peak y [m]  errors (band; middle or SPHinXsys)"
    )
    for (name, dx, e), sc, r in zip(runs, scenes, results, strict=True):
        t, x, y = tip_history(r.directory)
        series[name] = (t, x, y)
        p = peaks(t, x, y)
        s = r.summary
        row = {"case": name, "spacing_m": dx, "E_Pa": sc.wet_parts[0].material.E,
               "particles": s["particles"], "wall_time_s": s["wall_time_s"], **p}  # fmt: skip
        if e is None:
            j = judge(p)
            row.update({f"error_{k}": v for k, v in j.items() if k != "within"})
            text = (f"x {j['peak_x']:+.1%} ({j['peak_x_vs_middle']:+.1%}), "
                    f"t {j['time_x']:+.1%} ({j['time_x_vs_middle']:+.1%}), "
                    f"y {j['peak_y']:+.1%} ({j['peak_y_vs_middle']:+.1%})")  # fmt: skip
        else:
            j = judge_sphinxsys(p)
            row.update({"error_peak_x_vs_sphinxsys": j["peak_x"],
                        "error_peak_y_vs_sphinxsys": j["peak_y"]})  # fmt: skip
            text = f"x {j['peak_x']:+.1%}, y {j['peak_y']:+.1%} against SPHinXsys"
        row["within_tolerance"] = j["within"]
        rows.append(row)
        print(f"  {name:26s}  {row['E_Pa'] / 1e6:7.2f}  {s['particles']:9d}  "
              f"{s['wall_time_s']:8.0f}  {p['peak_x']:10.4f}  {p['time_x']:10.3f}  "
              f"{p['peak_y']:10.4f}  {text}")  # fmt: skip
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "elastic_gate.json", {"experiment": EXPERIMENT, "sphinxsys": SPHINXSYS,
                                           "tolerance": TOLERANCE, "duration_s": duration,
                                           "rows": rows})  # fmt: skip
    header = sorted({k for r in rows for k in r}, key=lambda k: min(
        list(r).index(k) if k in r else 99 for r in rows))  # fmt: skip
    write_csv(out / "elastic_gate.csv", [[r.get(k, "") for k in header] for r in rows],
              header=header)  # fmt: skip
    write_tip_histories(out, series)
    plot(out / "elastic_gate.png", series)
    return 0


def plot(path: Path, series: dict) -> None:
    """The free end's horizontal and vertical displacement per case, with the experiment's
    bands (EXPERIMENT, as boxes) and SPHinXsys' peaks (its time unknown: lines)."""
    from fsi.io.plots import pyplot, save_figure

    fig, ax = pyplot().subplots(figsize=(9.5, 4.5))
    for name, (t, x, y) in series.items():
        line = ax.plot(t, x, label=f"tip x, {name}")[0]
        ax.plot(t, y, "--", color=line.get_color(), label=f"tip y, {name}")
    (tx0, tx1), (px0, px1), (py0, py1) = (EXPERIMENT[k] for k in ("time_x", "peak_x", "peak_y"))
    ax.fill_between([tx0, tx1], px0, px1, color="k", alpha=0.2,
                    label="experiment: horizontal peak (Antoci et al. 2007)")  # fmt: skip
    ax.fill_between([tx0, tx1], py0, py1, color="k", alpha=0.1, hatch="//",
                    label="experiment: vertical peak")  # fmt: skip
    for k, style in (("peak_x", "-"), ("peak_y", "--")):
        ax.axhline(SPHINXSYS[k], color="grey", ls=style, lw=0.8)
    ax.plot([], [], color="grey", lw=0.8, label="SPHinXsys' peaks (E/(1 - nu^2) = 10 MPa)")
    ax.set(xlabel="t [s]", ylabel="free-end displacement [m]")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    save_figure(fig, path)
