"""A 3D plate wet on both faces at rest: a weir against hydrostatics and the cantilever strip.

The weir of scenes/gate_3d.toml: a flat elastic plate (a [[wet_part]] of a 3D scene, a
Reissner–Mindlin shell whose thickness is filled with boundary particles bound to its
mid-surface) standing across the whole width W of a box tank, clamped at the floor, free at its
sides and its top (height L), water of depth d on one side, the other dry; loaded by the fluid's
force on its particles (load = "particle_force", the scene's) or by the jump p⁺ − p⁻ of the
pressure sampled on each face over that face's side of the liquid (load = "pressure", at the
structure step 0.25 ms that the staggered jump needs, ρf c0 Δt_s / (ρs t) = 0.136, and with
the stiffness damping β = 1e-4 s: fsi/coupling/transfer.py). Rayleigh mass
damping (α = 20 1/s) lets it settle on its static deflection, which mass damping leaves
unchanged; the means are taken over [T/2, T] (T = 0.6 s: the wet first mode, about 6 Hz,
decays by e^−ζωt, 1/(ζω) ≈ 0.1 s).

    fsi study wet_part_3d --out benchmarks/results/wet_part_3d [--quick] [--spacings ...]
        [--cases weir,both_faces,submerged] [--loads particle_force,pressure] [--time-step ...]

References (independent of the run):

- the force on the plate, hydrostatics: F = ∫_0^d ρ g (d − z) W dz = ρ g d² W / 2, and its
  moment about the floor M = ∫_0^d ρ g (d − z) z W dz = ρ g d³ W / 6 (a plate of height
  L < d, wet to its top a = min(d, L): F = ρ g W (d a − a²/2), M = ρ g W (d a²/2 − a³/3));
- the tip deflection of the strip clamped at z = 0 under q(z) = ρ g (d − z) (z < d), per unit
  width, of bending stiffness D = E t³ / (12 (1 − ν²)): over 0 ≤ z ≤ d the cantilever under a
  triangular load of root value q0 = ρ g d deflects w(d) = q0 d⁴ / (30 D) and turns
  w'(d) = q0 d³ / (24 D) (e.g. Roark, Table 8.1 case 2d, or the integration of D w'''' = q),
  above d it is straight, so w(L) = ρ g d⁴ (d/30 + (L − d)/24) / D; the Mindlin shear adds
  ∫_0^d V/(k_s G t) dz = ρ g d³ / (6 k_s G t) (k_s = 5/6: 2 % at t/L = 1/8). In general (the
  unit load at s deflects the tip by s² (3L − s) / (6 D)), w(L) = ρ g [L d a³ − (d + 3L) a⁴/4
  + a⁵/5] / (6 D) + ρ g (d a²/2 − a³/3) / (k_s G t), the same for a = d. With ν = 0 the
  plate with free sides bends as the strip (no anticlastic stiffening, M_y = D (κ_y + ν κ_x)
  = 0 gives κ_y = 0).
- water on both faces at the same depth (the plate 0.11 m from one end of the 0.3 m tank,
  through the surface, "both_faces"; or 0.08 m high, its free top 0.04 m under water,
  "submerged"): the net force and moment vanish; held to a small fraction of one face's.

The spacings divide the column's length, the plate's thickness, width and height (10 and 5 mm),
so that the liquid starts half a spacing from the upstream face, as from a tank wall. At
Δ = 6.7 mm (0.15 m = 22.5 Δ) it starts 1.5 Δ from it, falls into the gap and sloshes: the
force on the weir still swung between 5.2 and 7.9 N over 0.05–0.3 s and its mean over 0.3–0.6 s
was 9.8 % low (the tip 8.5 %), a start-up wave, not a bias of the transfer.

Prints, per spacing, case and load, the mean force, moment and tip deflection against the
references with their errors (under "pressure" the jump's resultant on the mid-surface, under
"particle_force" the force on the particles) and the net load's part above 100 Hz in rms over
successive 0.1 s (a vibration the staggered jump feeds grows from window to window); writes
them to --out (wet_part_3d.json, printed.txt is the shell's tee).
"""

from __future__ import annotations

import dataclasses
import time
import tomllib
from importlib.resources import files
from pathlib import Path

import numpy as np

from fsi.studies.common import zero_phase

#: the shipped scene (package copy of scenes/gate_3d.toml)
NAME = "gate_3d"
#: the plate's mid-surface at x = 0.12 m in the cases wet on both faces: 0.11 m of water on one
#: side, 0.17 m on the other (not mirror images, so a zero net force is not one by symmetry)
BOTH_FACES_X = 0.12
#: the submerged plate's height [m]: its free top 0.04 m under the surface of the 0.12 m of water
SUBMERGED_HEIGHT = 0.08
#: "weir": water on one face; "both_faces": the same depth on both, the plate through the
#: surface; "submerged": the same, the plate's top under water
CASES = ("weir", "both_faces", "submerged")
#: the coupling loads compared (`fsi.coupling.scheme.LOADS`)
LOADS = ("particle_force", "pressure")
#: the structure step [s] under load = "pressure": the group ρf c0 Δt_s / (ρs t) at 0.136, where
#: the plate wet on both faces stays at rest at Δ = 10 and 5 mm and `fsi check` accepts it; at
#: 0.5 ms (0.27) it sways at Δ = 10 mm (fsi/coupling/transfer.py)
PRESSURE_TIME_STEP = 2.5e-4
#: the stiffness-proportional Rayleigh damping [s] under load = "pressure": it damps the plate's
#: unresolved modes, which the staggered jump pumps, and leaves the 6 Hz mode (ζ = β ω / 2 =
#: 0.2 %) and the statics alone (fsi/coupling/transfer.py)
PRESSURE_DAMPING = 1.0e-4
#: the net load's part above HF_CUT [Hz], its rms over windows of HF_WINDOW [s]
#: (`high_frequency_rms`): the plate's unresolved vibration, apart from its 6 Hz first mode and
#: the compartments' sloshing (2.1 and 2.7 Hz)
HF_CUT, HF_WINDOW = 100.0, 0.1


def scene_data() -> dict:
    """The shipped scene's TOML as a dict."""
    return tomllib.loads((files("fsi.studies") / f"{NAME}.toml").read_text())


def scene(
    spacing=None, duration: float = 0.6, case: str = "weir", load: str = "particle_force",
    time_step: float | None = None,
):  # fmt: skip
    """The weir, or the plate wet on both faces to the same depth (``case`` of `CASES`), under
    the coupling ``load`` (the pressure jump at the structure step ``time_step``, default
    `PRESSURE_TIME_STEP`, with the damping `PRESSURE_DAMPING`)."""
    import fsi.scene as scenes

    data = scene_data()
    data["scene"]["duration"] = duration
    if spacing is not None:
        data["fluid"]["numerics"]["spacing"] = spacing
    if load == "pressure":
        data["structure"]["numerics"]["time_step"] = time_step or PRESSURE_TIME_STEP
        data["structure"]["numerics"]["rayleigh_beta"] = PRESSURE_DAMPING
    if case != "weir":
        data["tank"].pop("column_length")
        wp, probe = data["wet_part"][0], data["probe"][0]["position"]
        wp["start"][0] = wp["end"][0] = probe[0] = BOTH_FACES_X
        if case == "submerged":
            wp["end"][2] = probe[2] = SUBMERGED_HEIGHT
    sc = scenes.from_dict(data)
    if load == sc.coupling.load:
        return sc
    # the shipped scene's load replaced after the check, which reads its 1 ms step; a pressure
    # row at a ``time_step`` above 0.25 ms is one that `fsi check` refuses
    # (fsi/coupling/transfer.py)
    return dataclasses.replace(sc, coupling=dataclasses.replace(sc.coupling, load=load))


def references(sc) -> dict:
    """The hydrostatic force [N] and moment [N m] on one wetted face and the strip's tip
    deflection [m] under it (module docstring)."""
    fl, tank, wp = sc.fluid, sc.tank, sc.wet_parts[0]
    rg, d = fl.density * fl.gravity, tank.fill_depth
    width = abs(wp.end[1] - wp.start[1])
    span = abs(wp.end[2] - wp.start[2])
    a = min(d, span)  # the wetted height
    E, nu, t = wp.material.E, wp.material.nu, wp.thickness
    D = E * t**3 / (12.0 * (1.0 - nu**2))
    G = E / (2.0 * (1.0 + nu))
    bending = rg * (span * d * a**3 - (d + 3.0 * span) * a**4 / 4.0 + a**5 / 5.0) / (6.0 * D)
    shear = rg * (d * a**2 / 2.0 - a**3 / 3.0) / ((5.0 / 6.0) * G * t)
    return {
        "force_N": rg * width * (d * a - a**2 / 2.0),
        "moment_Nm": rg * width * (d * a**2 / 2.0 - a**3 / 3.0),
        "tip_m": bending + shear,
        "tip_bending_m": bending,
    }


class PlateLoad:
    """The load the plate takes along x, its moment about the floor and the tip probe (a
    quantity to record): under load = "particle_force" the fluid's force on the part's
    particles, Σ F_x and Σ F_x z; under "pressure" the jump's resultant ∫ −(p⁺ − p⁻) n0_x dA
    and ∫ −(p⁺ − p⁻) n0_x z dA on the mid-surface."""

    _moment = None  # the moment's form, built on first use

    def __call__(self, model) -> list:
        tip = float(model.structure.probe_values()["tip_x"])
        if model.scene.coupling.load == "pressure":
            return [*self.jump(model.structure.structure, model.scheme.wet[0].side), tip]
        fl, wet = model.fluid.fluid, model.scheme.wet[0]
        F = fl.wall_forces(wet.ids)
        x, _ = fl.wall_positions(wet.ids)
        return [float(F[:, 0].sum()), float(np.sum(F[:, 0] * x[:, 2])), tip]

    def jump(self, structure, name) -> tuple[float, float]:
        """(force, moment) of the pressure the part holds."""
        import ufl
        from dolfinx import fem

        part = structure._part(name)
        if self._moment is None:
            z = ufl.SpatialCoordinate(part.model.mesh)[2]
            n = part.model.e3[0]
            self._moment = fem.form(-part.pressure * n * z * part.model.dx_load)
        force = structure.interface_force(name)["integral"][0]
        return float(force), float(fem.assemble_scalar(self._moment))


def history(sc) -> dict:
    """Run the coupled scene in this process (through `fsi.driver.drive`), recording
    :class:`PlateLoad` every structure step."""
    from fsi.driver import CoupledModel, drive
    from fsi.observers import Recorder

    c0 = time.process_time()
    m = CoupledModel(sc)
    rec = Recorder("plate", PlateLoad())
    drive(m, sc, None, observers=[rec])
    v = np.asarray(rec.values)
    out = {"t": np.asarray(rec.t), "force": v[:, 0], "moment": v[:, 1], "tip": v[:, 2]}
    fl = m.fluid.fluid
    out["particles"] = fl.n_fluid + fl.n_boundary
    out["wet_particles"] = len(m.scheme.wet[0].ids)
    out["cpu_s"] = time.process_time() - c0
    return out


def high_frequency_rms(h: dict, window: float = HF_WINDOW) -> list[float]:
    """The net load's part above `HF_CUT` [N] (a zero-phase 4th-order Butterworth high-pass of
    the force recorded every structure step), its rms over successive ``window`` from t = 0: a
    vibration the staggered jump feeds grows from window to window (fsi/coupling/transfer.py)."""
    t = h["t"]
    hf = zero_phase(h["force"], float(np.mean(np.diff(t))), HF_CUT, "high")
    edges = np.arange(0.0, t[-1] + 1e-9, window)
    return [
        float(np.sqrt(np.mean(hf[(t > a - 1e-12) & (t < a + window - 1e-12)] ** 2)))
        for a in edges[:-1]
    ]


def means(h: dict, start: float) -> dict:
    """Time means over t ≥ start (the structure steps are uniform)."""
    keep = h["t"] >= start - 1e-12
    return {k: float(np.mean(h[k][keep])) for k in ("force", "moment", "tip")}


def main(argv: list[str] | None = None) -> int:
    import os

    from fsi.io.atomic import write_json
    from fsi.studies.common import study_parser

    ap = study_parser(__name__, "one spacing (10 mm)")
    ap.add_argument("--spacings", default=None, help="comma-separated [m] (default 0.01,0.005)")
    ap.add_argument("--duration", type=float, default=0.6, help="[s] (the means over [T/2, T])")
    ap.add_argument("--cases", default=",".join(CASES), help=f"comma-separated of {CASES}")
    ap.add_argument("--loads", default=",".join(LOADS), help=f"comma-separated of {LOADS}")
    ap.add_argument("--time-step", type=float, default=PRESSURE_TIME_STEP,
                    help="[s] the structure step of the pressure rows")  # fmt: skip
    args = ap.parse_args(argv)
    spacings = (
        [float(v) for v in args.spacings.split(",")] if args.spacings
        else [0.01] if args.quick else [0.01, 0.005]
    )  # fmt: skip
    T = args.duration
    rows = []
    for dx in spacings:
        for case in args.cases.split(","):
            for load in args.loads.split(","):
                rows.append(run_case(dx, T, case, load, args.time_step))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "wet_part_3d.json", {"scene": f"scenes/{NAME}.toml", "duration_s": T,
                                          "mean_from_s": 0.5 * T, "load": os.getloadavg(),
                                          "rows": rows})  # fmt: skip
    return 0


def run_case(dx: float, T: float, case: str, load: str, time_step=None) -> dict:
    """One row of the study: the run's means against the references and the net load's part
    above 100 Hz, printed."""
    sc = scene(dx, T, case, load, time_step)
    ref = references(sc)
    h = history(sc)
    mean = means(h, 0.5 * T)
    hf = high_frequency_rms(h)
    row = {"case": case, "load": load, "spacing_m": dx, "time_step_s": sc.structure.time_step,
           "depth_over_spacing": sc.tank.fill_depth / dx, "particles": h["particles"],
           "wet_particles": h["wet_particles"], "cpu_s": h["cpu_s"],
           "mean_force_N": mean["force"], "mean_moment_Nm": mean["moment"],
           "mean_tip_m": mean["tip"], "force_above_100Hz_rms_N": hf,
           **{f"reference_{k}": v for k, v in ref.items()}}  # fmt: skip
    head = f"{case} [{load}], dx = {dx * 1e3:g} mm, dt_s = {sc.structure.time_step * 1e3:g} ms"
    tail = f"; above 100 Hz, per {HF_WINDOW:g} s: " + " ".join(f"{v:.2g}" for v in hf) + " N"
    if case != "weir":
        row["net_force_over_one_face"] = mean["force"] / ref["force_N"]
        row["net_moment_over_one_face"] = mean["moment"] / ref["moment_Nm"]
        row["tip_over_one_face"] = mean["tip"] / ref["tip_m"]
        print(f"{head} ({row['particles']} particles, {h['cpu_s']:.0f} s CPU): net force "
              f"{mean['force']:+.4f} N = {row['net_force_over_one_face']:+.2%} of one face's "
              f"{ref['force_N']:.3f} N, moment {row['net_moment_over_one_face']:+.2%} of "
              f"{ref['moment_Nm']:.4f} N m, tip {mean['tip'] * 1e3:+.4f} mm "
              f"({row['tip_over_one_face']:+.2%} of {ref['tip_m'] * 1e3:.4f}){tail}",
              flush=True)  # fmt: skip
        return row
    for k, r in (("force", "force_N"), ("moment", "moment_Nm"), ("tip", "tip_m")):
        row[f"error_{k}"] = mean[k] / ref[r] - 1.0
    print(f"{head} (d/dx = {row['depth_over_spacing']:.0f}, {row['particles']} particles, "
          f"{row['wet_particles']} on the plate, {h['cpu_s']:.0f} s CPU): force "
          f"{mean['force']:.4f} N vs {ref['force_N']:.4f} ({row['error_force']:+.2%}), moment "
          f"{mean['moment']:.5f} N m vs {ref['moment_Nm']:.5f} ({row['error_moment']:+.2%}), tip "
          f"{mean['tip'] * 1e3:.4f} mm vs {ref['tip_m'] * 1e3:.4f} ({row['error_tip']:+.2%})"
          f"{tail}", flush=True)  # fmt: skip
    return row
