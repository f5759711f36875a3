"""Submerged plates of any orientation at rest: a horizontal shelf and shelves tilted about
their length against the cantilever strip under their weight less their buoyancy, and their
net force against Archimedes.

The tank and the water of scenes/gate_3d.toml (0.12 m deep, here filling the whole 0.3 m ×
0.1 m box) and its rubber-like plate (E = 8.6 MPa, ν = 0, t = 0.02 m, Rayleigh mass damping
α = 20 1/s), the plate's density raised to ρs = 2000 kg/m³ so that it sinks; each plate a
[[wet_part]] of a 3D scene (a Reissner–Mindlin shell whose thickness is filled with boundary
particles bound to its mid-surface, loaded by the fluid's force on them). The shelf runs along
x from the wall x = 0, where it is clamped ("left"), to L = 0.15 m, B = 0.06 m wide, its
mid-surface centred at y = 0.05 m, z = 0.06 m, its other edges free in the liquid; tilted by α
about its length, it is given by its ``normal`` n = (0, −sin α, cos α) (e1 = x, e2 = (0, cos α,
sin α) up its width): "shelf" (α = 0, horizontal: its corners share their z), "tilted_30",
"tilted_60".

References (independent of the run):

- a body wholly in still water takes the buoyancy ρf g V (Archimedes): the shelf's end held in
  the wall is normal to x, so the vertical and the y force are Archimedes' (0, ρf g t L B)
  whatever α, and only the x force (the missing push on that end) is not;
- its faces' pressures differ by ρf g t cos α across the thickness, so the load normal to the
  shelf is its weight's component less that, q = (ρs − ρf) g t cos α per unit area, uniform
  (the component in its plane, along e2, only stretches it across its width);
- the tip deflection normal to the shelf of the cantilever strip under q (ν = 0: the plate
  with free sides bends as the strip; e.g. Roark, Table 8.1 case 2a, with the Mindlin shear
  ∫ V / (k_s G t) dx, k_s = 5/6): w = q L⁴ / (8 D) + q L² / (2 k_s G t), D = E t³ / 12.

Not a reference: an inclined plate clamped at its foot on the floor (n = (−sin α, 0, cos α)).
The liquid under it meets the floor in a wedge of angle α, thinner than the kernel over
2h / tan α of its length, so the lower face there carries less than hydrostatics and its net
force is not Archimedes': at α = 45°, 0.1 m long, its vertical force was 12 % of ρf g V at
Δ = 10 mm with the liquid packed against it and the gap left empty (14 % and 39 % at 10 and
5 mm unpacked).

Measured (benchmarks/results/submerged_plate/; the means over 0.3–0.6 s, the tip against the
strip, the vertical force against Archimedes' ρf g t L B = 1.766 N):

    case        Δ = 10 mm: tip, force     Δ = 5 mm: tip, force
    shelf        +0.76 %, −0.24 %          −0.10 %, +0.42 %
    tilted_30    −0.45 %, +1.20 %          −0.52 %, +1.09 %
    tilted_60    −1.09 %, +3.58 %          −0.79 %, +1.23 %

On the lattice (the shelf) both converge. Tilted, the liquid is packed against the turned
faces and the gap the clipping leaves taken back (fsi/fluid/packing.py); left empty, the
liquid fell short by about a quarter of the plate's volume, and the buoyancy's excess
(ρf/(ρs − ρf) = 1 times the net load's) was the tip's deficit: −6.10 % and −8.39 % at
10 mm.
Under load = "pressure" (``--loads pressure``: the jump sampled on each face over its own
side's liquid, at Δt_s = 0.5 ms, ρf c0 Δt_s / (ρs t) = 0.136, with β = 1e-4 s), the jump along
the normal against ρf g t L B cos α:

    case        Δ = 10 mm: tip, jump      Δ = 5 mm: tip, jump
    shelf        +1.24 %, −1.87 %          +1.63 %, −2.97 %
    tilted_30    +2.01 %, −1.93 %          +1.89 %, −1.63 %
    tilted_60    +0.30 %, −1.67 %          +2.18 %, −2.04 %

    fsi study submerged_plate --out benchmarks/results/submerged_plate [--quick]
        [--spacings 0.01,0.005] [--cases shelf,tilted_30,tilted_60]

Prints, per spacing and case, the mean over [T/2, T] (T = 0.6 s: the damped plate settled on
its static deflection) of the tip's deflection normal to the plate against the strip's and of
the fluid's force on the plate's particles against Archimedes', and writes them to --out
(submerged_plate.json).
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from fsi.studies.wet_part_3d import scene_data

#: the cases by the shelf's tilt α about its length [deg]
CASES = {"shelf": 0.0, "tilted_30": 30.0, "tilted_60": 60.0}
#: the plate's density [kg/m3]: twice the water's, so that it sinks under a net load
DENSITY = 2000.0
#: the shelf's length along x, its width and the centre of its mid-surface (y, z) [m]
LENGTH, WIDTH, CENTRE = 0.15, 0.06, (0.05, 0.06)
#: the coupling loads compared (`fsi.coupling.scheme.LOADS`)
LOADS = ("particle_force", "pressure")
#: under load = "pressure": the structure step [s], ρf c0 Δt_s / (ρs t) = 0.136 at the
#: plate's ρs = 2 ρf (`fsi check`'s bound 0.14), and the stiffness damping [s] of the weir's
#: pressure rows (fsi/studies/wet_part_3d.py)
PRESSURE_TIME_STEP, PRESSURE_DAMPING = 5.0e-4, 1.0e-4


def scene(case: str, spacing: float = 0.01, duration: float = 0.6, load: str = "particle_force"):
    """The scene of one case (module docstring) under the coupling ``load``, with displacement
    probes tip_x, tip_y, tip_z at the middle of the free end."""
    import fsi.scene as scenes

    d = scene_data()
    d["scene"]["duration"] = duration
    if load == "pressure":
        d["coupling"]["load"] = load
        d["structure"]["numerics"].update(
            time_step=PRESSURE_TIME_STEP, rayleigh_beta=PRESSURE_DAMPING
        )
    d["tank"].pop("column_length")  # the whole tank full
    d["fluid"]["numerics"]["spacing"] = spacing
    wp = d["wet_part"][0]
    wp["name"] = "plate"
    wp["material"]["density"] = DENSITY
    a = math.radians(CASES[case])
    e2 = np.array([0.0, math.cos(a), math.sin(a)])
    lo, hi = (
        np.array([0.0, *CENTRE]) - 0.5 * WIDTH * e2,
        np.array([LENGTH, *CENTRE]) + 0.5 * WIDTH * e2,
    )
    wp["start"], wp["end"] = lo.tolist(), hi.tolist()
    if case != "shelf":  # the horizontal shelf by its corners alone (they share their z)
        wp["normal"] = [0.0, -math.sin(a), math.cos(a)]
    wp["supports"] = {"left": "clamped"}
    tip = [LENGTH, *CENTRE]
    d["probe"] = [
        {"name": f"tip_{c}", "kind": "displacement", "shell": "plate", "position": tip,
         "component": c}
        for c in "xyz"
    ]  # fmt: skip
    return scenes.from_dict(d)


def references(sc, case: str) -> dict:
    """The strip's tip deflection normal to the shelf [m] (downwards across it, the net load's
    sense) and Archimedes' force (y, z) [N] (module docstring)."""
    fl, wp = sc.fluid, sc.wet_parts[0]
    E, nu, t = wp.material.E, wp.material.nu, wp.thickness
    D, G = E * t**3 / (12.0 * (1.0 - nu**2)), E / (2.0 * (1.0 + nu))
    q = (wp.material.density - fl.density) * fl.gravity * t * math.cos(math.radians(CASES[case]))
    return {
        "load_Pa": q,
        "tip_m": q * LENGTH**4 / (8.0 * D) + q * LENGTH**2 / (2.0 * (5.0 / 6.0) * G * t),
        "tip_bending_m": q * LENGTH**4 / (8.0 * D),
        "buoyancy_N": fl.density * fl.gravity * t * LENGTH * WIDTH,
    }


class PlateState:
    """The load on the part (x, y, z) and the tip displacement (x, y, z), a quantity to record:
    under load = "particle_force" the fluid's force on its particles, under "pressure" the
    jump's resultant ∫ −(p⁺ − p⁻) n0 dA on the mid-surface."""

    def __call__(self, model) -> list:
        if model.scene.coupling.load == "pressure":
            F = model.structure.structure.interface_force("plate")["integral"]
        else:
            fl, wet = model.fluid.fluid, model.scheme.wet[0]
            F = fl.wall_forces(wet.ids).sum(axis=0)
        p = model.structure.probe_values()
        return [*map(float, F), *(float(p[f"tip_{c}"]) for c in "xyz")]


def run_case(case: str, spacing: float, duration: float = 0.6, load: str = "particle_force"):
    """One row: the run's means over [T/2, T] against the references, printed."""
    from fsi.driver import CoupledModel, drive
    from fsi.observers import Recorder

    sc = scene(case, spacing, duration, load)
    ref = references(sc, case)
    c0 = time.process_time()
    m = CoupledModel(sc)
    rec = Recorder("plate", PlateState())
    drive(m, sc, None, observers=[rec])
    v, t = np.asarray(rec.values), np.asarray(rec.t)
    mean = v[t >= 0.5 * duration - 1e-12].mean(axis=0)
    n_up = np.asarray(sc.wet_parts[0].normal or (0.0, 0.0, 1.0), float)
    n_up = n_up / np.linalg.norm(n_up) * np.sign(n_up[2])
    tip = -float(mean[3:] @ n_up)  # the deflection along −n_up, the net load's sense
    normal = ref["buoyancy_N"] * float(n_up[2])  # Archimedes' along n_up, ρf g t L B cos α
    fl = m.fluid.fluid
    row = {"case": case, "load": load, "angle_deg": CASES[case], "spacing_m": spacing,
           "time_step_s": sc.structure.time_step, "particles": fl.n_fluid + fl.n_boundary,
           "wet_particles": len(m.scheme.wet[0].ids), "cpu_s": time.process_time() - c0,
           "mean_force_N": mean[:3].tolist(), "mean_tip_m": tip,
           "tip_error": tip / ref["tip_m"] - 1.0,
           "normal_force_error": float(mean[:3] @ n_up) / normal - 1.0,
           **{f"reference_{k}": x for k, x in ref.items()}}  # fmt: skip
    line = (f"{case:10s} [{load}] dx = {spacing * 1e3:g} mm: tip {tip * 1e3:.4f} mm against the "
            f"strip's {ref['tip_m'] * 1e3:.4f} mm ({row['tip_error']:+.2%}); load "
            f"({mean[0]:+.3f}, {mean[1]:+.4f}, {mean[2]:+.4f}) N, along the normal "
            f"{row['normal_force_error']:+.2%} of Archimedes' {normal:.4f} N")  # fmt: skip
    if load == "particle_force":  # the whole body's load: Archimedes' vertical, none along y
        row["buoyancy_error"] = mean[2] / ref["buoyancy_N"] - 1.0
        row["sideways_force_fraction"] = mean[1] / ref["buoyancy_N"]
        line += (f", vertical {row['buoyancy_error']:+.2%} of {ref['buoyancy_N']:.4f} N, y "
                 f"{row['sideways_force_fraction']:+.2%} of it")  # fmt: skip
    print(f"{line}; {row['particles']} particles, {row['cpu_s']:.0f} s CPU", flush=True)
    return row


def main(argv: list[str] | None = None) -> int:
    import os

    from fsi.io.atomic import write_json
    from fsi.studies.common import study_parser

    ap = study_parser(__name__, "one spacing (10 mm)")
    ap.add_argument("--spacings", default=None, help="comma-separated [m] (default 0.01,0.005)")
    ap.add_argument("--duration", type=float, default=0.6, help="[s] (the means over [T/2, T])")
    ap.add_argument("--cases", default=",".join(CASES), help=f"comma-separated of {list(CASES)}")
    ap.add_argument("--loads", default="particle_force", help=f"comma-separated of {LOADS}")
    args = ap.parse_args(argv)
    spacings = (
        [float(v) for v in args.spacings.split(",")] if args.spacings
        else [0.01] if args.quick else [0.01, 0.005]
    )  # fmt: skip
    rows = [
        run_case(c, dx, args.duration, load)
        for dx in spacings
        for load in args.loads.split(",")
        for c in args.cases.split(",")
    ]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "submerged_plate.json", {"duration_s": args.duration,
                                              "mean_from_s": 0.5 * args.duration,
                                              "load": os.getloadavg(), "rows": rows})  # fmt: skip
    return 0
