"""Numerical stability on hard cases: each stable, or stopped with a reason.

    fsi study stability --out runs/stability [--quick] [--cases quiet,thin_plate,...]

Cases (2D fluid, small sizes; ``--quick`` shorter and coarser):

- ``violent_sloshing``: a0 = 0.5 g at the first sloshing frequency ω1 (open tank: the
  model has no roof, so the roof impact of the issue is a run-up against the top of the walls
  and may spill: then it stops with reason ``left_domain``);
- ``quiet``: 60 s at rest (``--quick``: 10 s): the particle mass is conserved exactly (Σm
  and N constant), the energy may not grow (no forcing: E(t) ≤ E(0), a conservation law of a
  dissipative system), no particle in or through the walls;
- ``dam_break``: the Martin & Moyce column released onto the far wall (the model has no
  obstacle inside the tank: the wall is the obstacle);
- ``high_frequency``: a0 = 0.5 g at 10 f1;
- ``thin_plate``: a simply supported square plate with t/a = 1e-4 under uniform pressure,
  against Navier's series (Timoshenko & Woinowsky-Krieger 1959, §30; fsi.structure.analytic).

For each: status (complete / diverged and why), fluid particles in the walls and beyond them
(the maxima over the run, must be 0), energy drift (E_end − E_0)/E_0 with E = Σ m (|v|²/2 +
g z) of the fluid at the first and last snapshot, and the wall time. Table, JSON and CSV; each
case is an ordinary run folder OUT/<case> (run on the sweep, `fsi.sweep.run_cases`).
"""

from __future__ import annotations

import copy
import logging
import math
from pathlib import Path

import numpy as np

from fsi.studies import common
from fsi.studies.common import study_parser, write_tables

log = logging.getLogger("fsi")

TANK = {
    "scene": {"name": "stability", "dimension": 2, "duration": 1.0},
    "tank": {"length": 0.8, "height": 0.6, "fill_depth": 0.3},
    "fluid": {"numerics": {"spacing": 0.02, "kernel": "wendland", "threads": 0}},
    "output": {"interval": 0.1, "probe_interval": 0.01, "checkpoint_interval": 0.0},
}


def fluid_cases(quick: bool) -> dict[str, dict]:
    dx = 0.04 if quick else 0.02
    scale = 0.3 if quick else 1.0

    def tank(duration, **exc):
        d = copy.deepcopy(TANK)
        d["scene"]["duration"] = duration
        d["fluid"]["numerics"]["spacing"] = dx
        if exc:
            d["excitation"] = {"kind": "harmonic", **exc}
        return d

    quiet = tank(10.0 if quick else 60.0)
    quiet["output"]["interval"] = quiet["scene"]["duration"] / 20
    a = 0.1
    dam = {
        "scene": {"name": "stability", "dimension": 2, "duration": 3.5 / math.sqrt(2 * 9.81 / a)},
        "tank": {"length": 5 * a, "height": 3 * a, "fill_depth": 2 * a, "column_length": a},
        "fluid": {"numerics": {"spacing": a / (10 if quick else 20), "threads": 0}},
        "output": {"interval": 0.05, "probe_interval": 0.01, "checkpoint_interval": 0.0},
    }
    return {
        "violent_sloshing": tank(3.0 * scale, amplitude_g=0.5, frequency_ratio=1.0),
        "quiet": quiet,
        "dam_break": dam,
        "high_frequency": tank(1.0 * scale, amplitude_g=0.5, frequency_ratio=10.0),
    }


def _energy(path: Path, mass: float, g: float) -> tuple[float, float]:
    """E = Σ m (|v|²/2 + g z) of the fluid in the first and the last snapshot."""
    import meshio

    from fsi.io import read_pvd

    series = read_pvd(path / "particles" / "particles.pvd")
    out = []
    for _, f in (series[0], series[-1]):
        m = meshio.read(f)
        fl = m.point_data["kind"] == 0
        v = m.point_data["velocity"][fl]
        out.append(float(mass * np.sum(0.5 * np.sum(v**2, axis=1) + g * m.points[fl, 2])))
    return out[0], out[-1]


def fluid_result(name: str, scene, folder: Path, summary: dict) -> dict:
    e0, e1 = _energy(folder, scene.derived.mass, scene.fluid.gravity)
    g = summary.get("guard", {})
    return {
        "case": name,
        "status": summary["status"],
        "reason": summary.get("diverged", {}).get("reason", ""),
        "t_end": summary["time"],
        "particles": summary["particles"],
        "in_walls": g.get("max_particles_in_walls"),
        "beyond_walls": g.get("max_particles_outside"),
        "energy_drift": (e1 - e0) / e0,
        "wall_s": summary["setup_time_s"] + summary["loop_time_s"],
    }


T, Q, E, NU = 1e-4, 1e-3, 2.1e11, 0.3  # the thin plate: t/a = 1e-4 under q [Pa]


def thin_plate(quick: bool) -> dict:
    n = 8 if quick else 16
    material = {"E": E, "nu": NU, "density": 7850.0}
    return {
        "scene": {"name": "stability", "dimension": 3},
        "shell": [{"name": "plate", "lx": 1.0, "ly": 1.0, "thickness": T, "nx": n, "ny": n,
                   "material": material}],
        "load": [{"kind": "uniform", "pressure": Q}],
        "probe": [{"name": "w", "kind": "displacement", "position": [0.5, 0.5, 0.0]}],
        "structure": {"numerics": {"shear_integration": "mitc"}},
    }  # fmt: skip


def thin_plate_result(summary: dict) -> dict:
    from fsi.structure.analytic import navier_ss

    w = abs(summary["probes"]["w"]["final"])
    ref, _, _ = navier_ss(E, NU, T, 1.0, 1.0, Q, 0.5, 0.5)
    err = abs(w - ref) / ref
    return {
        "case": "thin_plate",
        "status": summary["status"] if math.isfinite(w) and err < 0.02 else "wrong",
        "reason": f"w/wN-1 {w / ref - 1:+.1e}",
        "t_end": 0.0,
        "particles": 0,
        "in_walls": None,
        "beyond_walls": None,
        "energy_drift": None,
        "wall_s": summary["setup_time_s"],
    }


def main(argv: list[str] | None = None) -> int:
    ap = study_parser(__name__, "shorter, coarser cases", cases=True)
    names = [*fluid_cases(True), "thin_plate"]
    ap.add_argument("--cases", default=",".join(names), help=f"comma-separated: {names}")
    args = ap.parse_args(argv)
    wanted = [c.strip() for c in args.cases.split(",") if c.strip()]
    bad = [c for c in wanted if c not in names]
    if bad:
        ap.error(f"unknown case(s) {bad}; choose from {names}")
    from fsi import scene as scenes
    from fsi.sweep import Case

    data = {**fluid_cases(args.quick), "thin_plate": thin_plate(args.quick)}
    cases = [Case(name, scenes.from_dict(data[name])) for name in wanted]
    done = common.run(cases, args)
    rows = []
    head = f"{'case':18s} {'status':10s} {'reason':16s} {'t_end':>7s} {'N':>6s} {'in walls':>8s}"
    print(head + f" {'beyond':>6s} {'ΔE/E0':>10s} {'wall s':>7s}")
    for c, summary in zip(cases, done, strict=True):
        if c.name == "thin_plate":
            r = thin_plate_result(summary)
        else:
            r = fluid_result(c.name, c.scene, args.out / c.name, summary)
        rows.append(r)
        drift = "-" if r["energy_drift"] is None else f"{r['energy_drift']:+.3e}"
        print(
            f"{r['case']:18s} {r['status']:10s} {r['reason'][:16]:16s} {r['t_end']:7.3f}"
            f" {r['particles']:6d} {str(r['in_walls']):>8s} {str(r['beyond_walls']):>6s}"
            f" {drift:>10s} {r['wall_s']:7.1f}",
            flush=True,
        )
    write_tables(args.out, "stability", {"quick": args.quick, "rows": rows}, rows)
    return 0
