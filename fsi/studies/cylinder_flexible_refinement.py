"""`fsi study cylinder_flexible_refinement`: the coupled flexible steel cylinder
(`fsi.studies.cylinder_flexible`) on a sequence of particle spacings and shell meshes: its
impulsive frequency against the potential flow and EN 1998-4, the error against CPU time.

The levels: each R/dx of ``--radius-cells`` on the first shell mesh of ``--elements`` (the
liquid refined, the wall's mesh kept), then each further shell mesh at the first R/dx, or at
each R/dx of ``--shell-at`` (the wall refined, the liquid kept), so that the two refinements
are told apart. Each level is one run of `cylinder_flexible` (its other options passed
through) into OUT/rdx<R/dx>_el<elements>; a level whose folder already holds
cylinder_flexible.json is read, not run again.

The references of each level: the potential-flow wet frequency at the run's c0 on the run's
own shell mesh (`fsi.coupling.cylinder_added_mass`), the same on the shell meshes of
``--reference-elements`` alone (no run; the last, the finest, takes the shell's
discretisation error out of the reference), and the code's 1/T_imp (EN 1998-4 A.3.2.2). The
fit's own spread: each history fitted again from 0.01, 0.03 and 0.05 s after the pulse,
low-passed at 25 Hz and not (`window_spread`); the wall load's ringing above 40 Hz after the
pulse and at the end (`ringing`). The frequency of the liquid levels is extrapolated to
dx → 0 by f(dx) = f∞ + C dx^p, least squares on three levels or more (the observed order p),
and with p = 1 on the two finest (Richardson, first order); the wall load's only over the
levels where it rings at the end less than RINGING_LIMIT of its peak.

Writes cylinder_flexible_refinement.json (the rows, the extrapolations, the references),
.csv (the rows) and .png (the frequencies against R/dx; the errors against the stepping's CPU
time).

    fsi study cylinder_flexible_refinement --out runs/cylflex-ref --radius-cells 6,8,10
        --elements 768,1536 [--shell-at 6,10] [--reference-elements 768,1536,3072,6144]
        [cylinder_flexible's options: --duration, --time-step, ...]
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from fsi.coupling.cases import CYLINDER as C
from fsi.studies.common import figure, numbers, study_parser, write_tables, zero_phase

NAME = "cylinder_flexible_refinement"


def levels(radius_cells: list[float], elements: list[int],
           shell_at: list[float] | None = None) -> list[tuple[float, int]]:  # fmt: skip
    """(R/dx, shell cells) of each run: every R/dx on the first mesh, then every further mesh
    at each R/dx of ``shell_at`` (default the first R/dx; module docstring)."""
    at = shell_at or radius_cells[:1]
    return [(r, elements[0]) for r in radius_cells] + [(r, e) for r in at for e in elements[1:]]


def folder(out: Path, radius_cells: float, elements: int) -> Path:
    """The run folder of a level."""
    return Path(out) / f"rdx{radius_cells:g}_el{elements}"


def row(data: dict, elements: int, reference_hz: float | None, spread: dict,
        ring: list[float]) -> dict:  # fmt: skip
    """A level's row from its cylinder_flexible.json: the two fitted frequencies (the wall's
    cos θ displacement at z = H, the wall load F_x), the references and the errors against
    them, the fit's spread over its windows (`window_spread`), the load's ringing above 40 Hz
    after the pulse and at the end (`ringing`), the sizes and the times."""
    ref = data["references_Hz"]
    # a history recorded before the ring's coefficient (`cylinder_flexible.Rings`): its
    # displacement, on two points, carries the free top's ovalling, no impulsive frequency
    on_ring = data.get("displacement_measure") == "ring"
    f = {"displacement": data["fit"]["frequency_Hz"] if on_ring else float("nan"),
         "load": data["fit"]["wall_load_Fx"]["frequency_Hz"]}  # fmt: skip
    out = {
        "R_over_dx": data["radius_cells"],
        "spacing": C["R"] / data["radius_cells"],
        "elements": elements,
        "n_fluid": data["particles"][0],
        "n_boundary": data["particles"][1],
        "shell_cells": data.get("shell_cells"),
        "shell_dofs": data["shell_dofs"],
        "f_displacement_Hz": f["displacement"],
        "f_load_Hz": f["load"],
        "window_displacement_Hz": spread.get("displacement"),
        "window_load_Hz": spread.get("load"),
        "displacement_measure": data.get("displacement_measure", "two points"),
        "ringing_N": ring,
        "ringing_over_peak_load": ring[1] / data["peaks"]["shear"]["coupled"],
        "damping_displacement": data["fit"]["damping_ratio"],
        "damping_load": data["fit"]["wall_load_Fx"]["damping_ratio"],
        "fit_residual_displacement": data["fit"]["fit_residual"],
        "fit_residual_load": data["fit"]["wall_load_Fx"]["fit_residual"],
        "potential_flow_Hz": ref["added_mass_at_c0_Hz"],
        "potential_flow_fine_shell_Hz": reference_hz,
        "code_Hz": ref["code_Hz"],
    }
    for k, v in f.items():
        out[f"error_{k}_vs_potential_flow"] = v / ref["added_mass_at_c0_Hz"] - 1
        if reference_hz is not None:
            out[f"error_{k}_vs_potential_flow_fine_shell"] = v / reference_hz - 1
        out[f"error_{k}_vs_code"] = v / ref["code_Hz"] - 1
    out.update({
        "setup_s": data["setup_s"],
        "run_s": data["run_s"],
        "setup_cpu_s": data.get("setup_cpu_s"),
        "run_cpu_s": data.get("run_cpu_s"),
        "load_average": data.get("load_average"),
    })  # fmt: skip
    return out


#: [s] the starts of the fit after the pulse in `window_spread`
STARTS = (0.01, 0.03, 0.05)


def _histories(run: Path) -> tuple[list[str], np.ndarray]:
    """(column names, table) of a run's cylinder_flexible.csv."""
    path = Path(run) / "cylinder_flexible.csv"
    names = path.read_text().split("\n", 1)[0].split(",")
    return names, np.loadtxt(path, delimiter=",", skiprows=1)


#: [Hz] the high-pass corner of `ringing`: above the impulsive mode and its pulse
RINGING_CORNER = 40.0
#: [s] the length of `ringing`'s two windows
RINGING_WINDOW = 0.05
#: the ringing at the end, over the peak wall load of the pulse and the first free period,
#: above which a level's wall-load frequency is left out of the extrapolation (its bursts,
#: sampled every ms, alias below the fit's low-pass)
RINGING_LIMIT = 0.1


def ringing(run: Path, pulse: float) -> list[float]:
    """The rms [N] of the run's wall load above RINGING_CORNER (zero-phase 4th-order
    Butterworth) over RINGING_WINDOW after the pulse and over the run's last RINGING_WINDOW:
    the wet modes of hundreds of Hz, which grow where the partitioned coupling is not
    damped enough (`fsi.studies.cylinder_flexible`)."""
    names, table = _histories(run)
    t, fx = table[:, 0], table[:, names.index("Fx_wall")]
    h = zero_phase(fx, t[1] - t[0], RINGING_CORNER, "high")
    early = (t > pulse) & (t <= pulse + RINGING_WINDOW)
    late = t > t[-1] - RINGING_WINDOW
    return [float(np.sqrt(np.mean(h[w] ** 2))) for w in (early, late)]


def window_spread(run: Path, pulse: float) -> dict:
    """The frequencies of a run's wall load and cos θ displacement at z = H (its
    cylinder_flexible.csv; the displacement where the ring's coefficient was recorded) fitted
    from each of STARTS after the pulse, low-passed at 25 Hz and not: their min and max [Hz]."""
    from fsi.studies.cylinder_flexible import LOW_PASS, free_frequency

    names, table = _histories(run)
    t = table[:, 0]
    out = {}
    for key, col in (("load", "Fx_wall"), ("displacement", "ur_cos_H")):
        if col not in names:
            continue
        u = table[:, names.index(col)]
        f = [free_frequency(t, u, pulse + s, lp)["frequency_Hz"]
             for s in STARTS for lp in (LOW_PASS, None)]  # fmt: skip
        out[key] = [float(min(f)), float(max(f))]
    return out


def extrapolate(spacing, f) -> dict:
    """f(dx) = f∞ + C dx^p on the levels (spacing, f): with three levels or more the least
    squares on (f∞, C, p) (exact on three; NaN where it finds none, e.g. non-monotone f), and
    with p = 1 on the two finest (first-order Richardson: f∞ = (h1 f2 − h2 f1)/(h1 − h2))."""
    import warnings

    from scipy.optimize import OptimizeWarning, curve_fit

    h, f = np.asarray(spacing, float), np.asarray(f, float)
    order = np.argsort(h)
    h, f = h[order], f[order]
    out = {"richardson_p1_Hz": float("nan"), "f_inf_Hz": float("nan"), "order": float("nan")}
    if len(h) >= 2:
        out["richardson_p1_Hz"] = float((h[1] * f[0] - h[0] * f[1]) / (h[1] - h[0]))
    if len(h) >= 3:
        s = h / h[-1]  # scaled spacings, so that C is of the order of the change of f

        def model(x, f_inf, c, p):
            return f_inf + c * x**p

        p0 = [out["richardson_p1_Hz"], f[-1] - out["richardson_p1_Hz"], 1.0]
        try:
            with warnings.catch_warnings():  # three levels: exact, no covariance
                warnings.simplefilter("ignore", OptimizeWarning)
                (f_inf, c, p), _ = curve_fit(model, s, f, p0=p0, maxfev=20000)
        except RuntimeError:
            return out
        if np.isfinite(p) and 0.0 < p < 10.0:
            out.update(f_inf_Hz=float(f_inf), order=float(p), coefficient_Hz=float(c))
    return out


def shell_reference(elements: int, sound_speed: float) -> dict:
    """The potential-flow wet frequency at c0 on the study's wall of about ``elements`` cells:
    {"cells", "dofs", "frequency_Hz"}."""
    from fsi.coupling import cylinder_added_mass as ca
    from fsi.coupling.cases import cylinder_tank_scene
    from fsi.structure.parts import wall_part

    scene = cylinder_tank_scene(elements=elements, grading=10.0, sound_speed=sound_speed)
    model = wall_part(scene.walls[0], scene, "reduced", fake_fluid=True).model
    wet = ca.cylinder_wet_modes(model, C["R"], C["H"], rho=1000.0, terms=30)
    return {
        "cells": model.mesh.topology.index_map(2).size_local,
        "dofs": int(model.num_dofs()),
        "frequency_Hz": float(wet.impulsive(sound_speed)["frequency"]),
    }


def main(argv: list[str] | None = None) -> int:
    from fsi.studies import cylinder_flexible

    ap = study_parser(__name__, "passed to each run (0.15 s)")
    ap.add_argument("--radius-cells", type=numbers(float), default="6,8,10", help="R/dx list")
    ap.add_argument("--elements", type=numbers(int), default="768,1536",
                    help="shell cells (about) list: the first for every R/dx")  # fmt: skip
    ap.add_argument("--shell-at", type=numbers(float), default=None,
                    help="R/dx list of the further meshes (default: the first R/dx)")  # fmt: skip
    ap.add_argument("--reference-elements", type=numbers(int), default="768,1536,3072,6144",
                    help="shell cells (about) list of the potential flow alone, the last the "
                    "fine-shell reference (empty: none)")  # fmt: skip
    ap.add_argument("--sound-speed", type=float, default=1480.0, help="c0 [m/s]")
    args, passed = ap.parse_known_args(argv)
    passed += ["--sound-speed", f"{args.sound_speed:g}"] + (["--quick"] if args.quick else [])
    args.out.mkdir(parents=True, exist_ok=True)
    shells = [shell_reference(e, args.sound_speed) for e in args.reference_elements]
    ref = shells[-1]["frequency_Hz"] if shells else None
    for e, x in zip(args.reference_elements, shells, strict=True):
        print(f"potential flow on {x['cells']} shell cells ({x['dofs']} dofs, --elements {e}): "
              f"{x['frequency_Hz']:.3f} Hz")  # fmt: skip
    rows = []
    for r, e in levels(args.radius_cells, args.elements, args.shell_at):
        d = folder(args.out, r, e)
        if not (d / "cylinder_flexible.json").exists():
            common = ["--radius-cells", f"{r:g}", "--elements", str(e), "--out", str(d)]
            cylinder_flexible.main(common + passed)
        data = json.loads((d / "cylinder_flexible.json").read_text())
        tp = data["pulse"]["T_p"]
        rows.append(row(data, e, ref, window_spread(d, tp), ringing(d, tp)))
    fluid = [x for x in rows if x["elements"] == args.elements[0]]
    ext = {}
    for k in ("displacement", "load"):
        have = [x for x in fluid if np.isfinite(x[f"f_{k}_Hz"])]
        if k == "load":  # not where the wall load rings (RINGING_LIMIT)
            have = [x for x in have if x["ringing_over_peak_load"] <= RINGING_LIMIT]
        ext[k] = extrapolate([x["spacing"] for x in have], [x[f"f_{k}_Hz"] for x in have])
    _print(rows, ext, ref, shells[-1]["cells"] if shells else None)
    data = {"rows": rows, "extrapolation": ext, "potential_flow_on_shells": shells,
            "potential_flow_fine_shell_Hz": ref, "code_Hz": rows[0]["code_Hz"]}  # fmt: skip
    table = [_flat(x) for x in rows]
    write_tables(args.out, NAME, data, table)
    _plot(rows, ext, ref, args.elements[0], args.out / f"{NAME}.png")
    print(f"wrote {args.out}/{NAME}.{{json,csv,png}}")
    return 0


def _flat(x: dict) -> dict:
    """A row for the CSV: each pair (the windows' min and max, the load at start and end) as
    two columns, empty where the run has none."""
    out = {}
    for k, v in x.items():
        if k in ("window_displacement_Hz", "window_load_Hz", "load_average", "ringing_N"):
            out.update({f"{k}_{i}": w for i, w in enumerate(v or [None, None])})
        else:
            out[k] = v
    return out


def _print(rows, ext, ref, ref_elements) -> None:
    code = rows[0]["code_Hz"]
    fine = f", fine shell ({ref_elements} cells) {ref:.3f} Hz" if ref is not None else ""
    print(f"flexible cylinder, impulsive frequency: EN 1998-4 {code:.3f} Hz{fine}")
    print(f"{'R/dx':>5} {'fluid':>6} {'bound':>6} {'cells':>6} {'f_u [Hz]':>8} "
          f"{'f_F [Hz]':>8} {'PF [Hz]':>7} {'F-PF':>7} {'u-EN':>7} {'F-EN':>7} {'run [s]':>7} "
          f"{'cpu [s]':>7} {'ring [kN]':>11}")  # fmt: skip
    for x in rows:
        cpu = x["run_cpu_s"]
        print(f"{x['R_over_dx']:5g} {x['n_fluid']:6d} {x['n_boundary']:6d} "
              f"{x['shell_cells'] or x['elements']:6d} {x['f_displacement_Hz']:8.3f} "
              f"{x['f_load_Hz']:8.3f} {x['potential_flow_Hz']:7.3f} "
              f"{x['error_load_vs_potential_flow']:+7.2%} {x['error_displacement_vs_code']:+7.2%} "
              f"{x['error_load_vs_code']:+7.2%} {x['run_s']:7.0f} "
              f"{'       ' if cpu is None else f'{cpu:7.0f}'} "
              f"{1e-3 * x['ringing_N'][0]:5.1f}/{1e-3 * x['ringing_N'][1]:<5.1f}")  # fmt: skip
    for k, e in ext.items():
        print(f"  {k}: dx → 0 {e['f_inf_Hz']:.3f} Hz (order {e['order']:.2f}); first-order "
              f"Richardson on the two finest {e['richardson_p1_Hz']:.3f} Hz")  # fmt: skip


def _plot(rows, ext, ref, elements0, path) -> None:
    code = rows[0]["code_Hz"]
    fluid = [x for x in rows if x["elements"] == elements0]
    shell = [x for x in rows if x["elements"] != elements0]

    def cells(x):
        return x["shell_cells"] or x["elements"]

    def timed(xs):  # the rows with the stepping's CPU time (a run recorded before has none)
        return [x for x in xs if x["run_cpu_s"]]

    def bars(xs, key):  # the fit's spread over its windows about the reported value
        f = np.array([x[f"f_{key}_Hz"] for x in xs])
        w = np.array([x[f"window_{key}_Hz"] or [v, v] for x, v in zip(xs, f, strict=True)])
        return f, np.maximum(np.array([f - w[:, 0], w[:, 1] - f]), 0.0)

    with figure(path, 1, 2, figsize=(11, 4.4)) as (ax, bx):
        for key, m, c in (("displacement", "o", "C0"), ("load", "s", "C1")):
            have = [x for x in fluid if np.isfinite(x[f"f_{key}_Hz"])]
            f, err = bars(have, key)
            ax.errorbar([x["R_over_dx"] for x in have], f, yerr=err, fmt=m + "-", color=c,
                        capsize=3, label=f"wall {key}, {cells(fluid[0])} cells")  # fmt: skip
            for i, x in enumerate(shell):
                f, err = bars([x], key)
                lab = f"wall {key}, {cells(x)} cells" if i == 0 else None
                ax.errorbar([x["R_over_dx"]], f, yerr=err, fmt=m, mfc="none", color=c, ms=9,
                            capsize=3, label=lab)  # fmt: skip
        ax.plot([x["R_over_dx"] for x in fluid], [x["potential_flow_Hz"] for x in fluid], "k:",
                label=f"potential flow, {cells(fluid[0])} cells")  # fmt: skip
        if ref is not None:
            ax.axhline(ref, color="k", ls="--", lw=1, label="potential flow, fine shell")
        ax.axhline(code, color="r", lw=1, label="EN 1998-4")
        ax.axhline(0.95 * code, color="r", lw=1, ls="-.", label="EN − 5 %")
        ax.set(xlabel="R/dx", ylabel="impulsive frequency [Hz]",
               title="bars: the fit over its windows")  # fmt: skip
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        refs = [("code", "EN 1998-4", "-")]
        if ref is not None:
            refs.append(("potential_flow_fine_shell", "potential flow, fine shell", "--"))
        for key, m in (("displacement", "o"), ("load", "s")):
            for name, lab, ls in refs:
                have = [x for x in timed(fluid) if np.isfinite(x[f"f_{key}_Hz"])]
                e = [abs(x[f"error_{key}_vs_{name}"]) for x in have]
                bx.loglog([x["run_cpu_s"] for x in have], e, m + ls, label=f"{key} vs {lab}")
                for x in timed(shell):
                    bx.loglog([x["run_cpu_s"]], [abs(x[f"error_{key}_vs_{name}"])], m,
                              mfc="none", ms=9, color=bx.lines[-1].get_color())  # fmt: skip
        for x in timed(rows):
            at = (x["run_cpu_s"], abs(x["error_load_vs_code"]))
            bx.annotate(f"{x['R_over_dx']:g}/{cells(x)}", at, fontsize=7, xytext=(3, 3),
                        textcoords="offset points")  # fmt: skip
        bx.axhline(0.05, color="r", lw=1, label="5 %")
        bx.set(xlabel="CPU time of the run's stepping [s]", ylabel="|f / f_ref − 1|",
               title="labels R/dx / shell cells; open: the refined shell")  # fmt: skip
        bx.grid(alpha=0.3, which="both")
        bx.legend(fontsize=7)
