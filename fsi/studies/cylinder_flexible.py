"""`fsi study cylinder_flexible`: the coupled flexible steel cylinder's impulsive (tank–liquid)
period against the potential-flow added mass and EN 1998-4 A.3.2.2; its hydrodynamic hoop force
and overturning moment against the code's impulsive pressure.

The `cylinder_tank` study's tank: R = 5 m, water H = 8 m, wall 10 m tall, t = 10 mm steel,
clamped at the base, free at the top, the bottom rigid (`fsi.coupling.cases.cylinder_tank_scene`),
coupled (SPH liquid at R/dx = 6, the wall a Reissner–Mindlin cylinder shell). The tank is
driven along x by one smooth base pulse A_g = a0 sin²(π t/T_p), T_p = 0.05 s (about 2/3 of the
impulsive period: the pulse's spectrum lies mostly below 2/T_p = 40 Hz), then vibrates freely.

Sound speed. The liquid's acoustic cos θ mode, f_ac = (c0/2π) √((j'11/R)² + (π/2H)²), should lie
well above the impulsive frequency (13 Hz), or the added mass grows (by about (f/f_ac)²):
c0 = 1480 m/s, water's (the default), puts it at 98 Hz (the wet frequency −0.5 %); at
c0 = 300 m/s it is 19.9 Hz and the wet frequency 13 % lower. The coupled frequency is compared
with the potential-flow solution at the run's c0 (κ = ω/c0, `fsi.coupling.cylinder_added_mass`,
on the run's own shell mesh) and with the code's incompressible formula, also carried to c0 by
the ratio of the compressible to the incompressible potential-flow frequency (the code cannot
see c0).

At water's sound speed the liquid's breathing stiffness ρ c0² 2/R (8.8e8 Pa/m) is ten times the
wall's hoop stiffness E t/R² (8.4e7 Pa/m), and three things of the transfer that a softer liquid
forgives matter (each measured on this tank, Δt_s = 2e-5 s, staggered): the wall particles
move with the wall's face, not on the lever of their distance behind it
(`fsi.structure.binding`: with it the run diverges within 1 ms); they carry the velocity of
the chord they move along in a structure step (`fsi.coupling.scheme`: with the wall's velocity
interpolated instead, its 600–850 Hz wet modes grow ×2 every 10 ms); and the load is the
particle force (``--load``, coupling.load = "particle_force": the sampled pressure is not the
transpose of the particles' motion and feeds the wall, which grows ×2–×4 every 10 ms, at
Δt_s = 1e-5 s as at 2e-5 s: at R/dx = 6 the load above 40 Hz from 7 and 18 kN rms over the
first 10 ms to 262 and 557 MN over 0.09–0.1 s, so not the step's lag), each
particle standing for the wall patch of one spacing square (`patch_matrix`: at its foot, on
48 x 16 cells, the wall dimples under each particle, the bending length 0.17 m against the
spacing 0.83 m, and the frequency reads 10 % low). The wall's Newmark step is γ = 0.75,
β = (γ + ½)²/4 (``--newmark-gamma``): its numerical damping ratio (γ − ½) ω Δt_s / 2 is 2e-4 at
the impulsive mode and 1 % at the 610 Hz wet mode, which with the coupled default γ = 0.6
(0.4 %) grows slowly after the pulse (the wall load's part above 40 Hz 2 kN rms at 0.05 s,
8 kN at 0.2 s, 21 kN at 0.25 s; with γ = 0.75 it stays at 1–2 kN over the 0.3 s, and the
fitted frequencies agree to 0.1 %).

Measured (R/dx = 6, 1330 + 1676 particles, 48 x 16 quadratic cells graded 10:1, 19008 dofs,
c0 = 1480 m/s, Δt_s = 2e-5 s, 0.1 g pulse, 0.3 s; `benchmarks/results/cylinder_flexible`):
the free vibration of u_c at 12.50 Hz (damping 2.8 %), of the wall load at 12.50 Hz, against
the potential flow's 12.81 Hz at c0 on this mesh (−2.4 %; 12.89 Hz on 3100 cells and more,
12.88 Hz incompressible on this one) and the code's 13.30 Hz (−6.0 %; the potential flow
on a fine shell is itself 3.1 % below the code). As the liquid's spacing is refined
(`fsi.studies.cylinder_flexible_refinement`) the wall load's frequency rises: 12.67 Hz at
R/dx = 8, 12.71 Hz at R/dx = 10 (−0.8 % against the potential flow, −4.5 % against the
code; u_c 12.70 Hz at R/dx = 12, where the load rings at Δt_s = 2e-5 s: the liquid's acoustic
cos θ modes at 98, 164, 247, 333 Hz, fed by the staggered step, as the finer liquid damps them
less; at 1e-5 s, ρf c0 Δt_s/(ρs t) = 0.19, they stay at 0.4–2.1 kN rms over 0.1–0.25 s where
at 2e-5 s, 0.38, they reach 2 MN, and u_c and the load read 12.690 and 12.699 Hz); on 1564
cells 12.44 Hz at R/dx = 6 and 12.72 Hz at R/dx = 10. Peaks over the pulse and the first free
period against the code's rigid impulsive pressure times S(t): wall load 0.88, overturning
moment of the wall pressure 1.04, cos θ hoop force at z = 2 m 0.91 (3.0 MPa of hoop stress
against the code's 3.3 MPa, on 30.3 MPa at rest, the membrane p R/t 29.4 MPa: +3.1 %).

Measured: the cos θ coefficient u_c = (1/π) ∫ u_r cos θ dθ of the wall's radial displacement
at the surface level z = H (96 points around, `Rings`; the two points θ = 0, π would add the
odd orders n ≥ 3, the free top's ovalling of a few Hz that the particles' lattice excites, at
R/dx = 8 2.5 mm against the impulsive mode's 0.2 mm), and the liquid's load F_x on the wall
(the base shear of the wall, which only the cos θ order carries): the free vibration's
frequency is fitted on each (low-passed at 25 Hz, zero phase: the liquid's higher acoustic
modes ring above it; then a damped cosine plus a linear drift, for the slow sloshing, least
squares over the free part). Also the overturning moment of the load about the base, and the
hoop force's cos θ part at θ = π (the wall that pushes the liquid), averaged over the band
|z − 2 m| < dx/2, less its value at rest, and its mean at rest against the membrane
ρ g (H − z) R (hoop stress N/t). The code's counterparts (EN 1998-4 A.3.2.2, Malhotra et al.
2000): the rigid tank's impulsive pressure C_i(1, ζ) ρ H cos θ (eq. A.2) times the
pseudo-acceleration S(t) of the impulsive mode (an undamped oscillator at the reference
frequency under the pulse): base shear m_i S(t), overturning moment of the wall pressure
I_w S(t), I_w = π ρ R H³ ∫ C_i(1, ζ) ζ dζ, hoop force C_i(1, ζ) ρ H R S(t); their peaks
compared over the pulse and the first free period.

Writes cylinder_flexible.json, cylinder_flexible.csv (the histories) and cylinder_flexible.png
into ``--out``.

    fsi study cylinder_flexible --out benchmarks/results/cylinder_flexible [--quick]
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass

import numpy as np

from fsi.coupling.cases import CYLINDER as C
from fsi.io.atomic import write_csv, write_json
from fsi.io.plots import pyplot, save_figure
from fsi.studies.common import study_parser, zero_phase

RHO, G = 1000.0, 9.81
PULSE_STEP = 5e-4  # [s] the pulse's samples
Z_HOOP = 2.0  # [m] the hoop force's height
#: points around each ring of the wall where its radial displacement's cos θ coefficient is
#: taken (`cos_theta_part`: the orders N ± 1 alias onto it, far above the shell's)
RING_POINTS = 96


def pulse(a0: float, length: float, duration: float) -> tuple[np.ndarray, np.ndarray]:
    """(t, A_g): a0 sin²(π t/T_p) for t <= T_p, zero after, on this study's PULSE_STEP."""
    from fsi.studies.cylinder_impulsive import pulse as sin2_pulse

    return sin2_pulse(a0, length, duration, PULSE_STEP)


class Rings:
    """The cos θ coefficient of the wall's radial displacement around rings of the wall
    (heights ``levels``), each of n points evenly around the mid-surface, bound to the shell
    (`fsi.structure.binding`: one sparse product a sample)."""

    def __init__(self, part, levels, n: int = RING_POINTS):
        from fsi.structure.binding import bind

        xg = part.model.mesh.geometry.x
        rm = float(np.mean(np.hypot(xg[:, 0], xg[:, 1])))
        self.theta = 2 * math.pi * np.arange(n) / n
        c, s = rm * np.cos(self.theta), rm * np.sin(self.theta)
        pts = np.vstack([np.column_stack([c, s, np.full(n, z)]) for z in levels])
        self.part, self.binding = part, bind(part, pts, offset=0.0)

    def __call__(self, d: np.ndarray) -> list[float]:
        """The coefficients a1 of each ring for the part's displacement array ``d``."""
        from fsi.structure.binding import surface_state

        u = surface_state(self.part, self.binding, (d, None))[0] - self.binding.x0
        return [cos_theta_part(self.theta, w) for w in np.split(u, len(u) // len(self.theta))]


def cos_theta_part(theta: np.ndarray, u: np.ndarray) -> float:
    """The cos θ Fourier coefficient a1 = (1/π) ∫ u_r cos θ dθ of the radial displacement
    u_r = u·(cos θ, sin θ, 0) from the displacement vectors u (n,3) at n points evenly around
    (the trapezoidal rule, exact for the orders below n − 1). Two points, (u_r(0) − u_r(π))/2,
    would add every odd order n ≥ 3: the ovalling of the free top that the particles' lattice
    excites (a few Hz, larger than the impulsive mode's cos θ at z = H from R/dx = 8)."""
    ur = u[:, 0] * np.cos(theta) + u[:, 1] * np.sin(theta)
    return float(2.0 / len(theta) * np.sum(ur * np.cos(theta)))


@dataclass
class WallHistory:
    """The wall's quantities of the coupled model (a quantity to record): u_x at θ = 0 and π
    at the liquid's level and the wall's top, the liquid's load F_x
    on the wall, its overturning moment about the base (load = "pressure": −∫ p e3_x z dA;
    "particle_force": Σ z F_x over the wall particles, the load the wall takes), and the hoop
    force N_θ(θ) ≈ N0 + N1 cos θ about Z_HOOP: its mean N0 and cos θ coefficient N1 over the
    band |z − Z_HOOP| < dx/2, the fluid's particle spacing (the particle forces are point
    loads a spacing apart, between which the local membrane force swings by tens of per cent:
    −30 % at a point on 40 x 13 cells), and the cos θ coefficient of the radial displacement
    at the liquid's level and the top (`Rings`)."""

    def __call__(self, model) -> list:
        import ufl
        from dolfinx import fem

        part = model.scheme.structure.parts[0]
        m = part.model
        pressure = model.scene.coupling.load == "pressure"
        if not hasattr(self, "_d"):  # the forms compiled once, on the first call
            self._d = fem.Function(m.V)
            x = ufl.SpatialCoordinate(m.mesh)
            if pressure:
                self._moment = fem.form(-part.pressure * m.e3[0] * x[2] * m.dx_load)
            half = 0.5 * model.scene.fluid.numerics.spacing
            band = ufl.conditional(ufl.lt(abs(x[2] - Z_HOOP), half), 1.0, 0.0)
            cos = x[0] / ufl.sqrt(x[0] ** 2 + x[1] ** 2)
            hoop = m.stresses(self._d)[0][1, 1]
            dx = ufl.dx(domain=m.mesh, metadata={"quadrature_degree": 2 * m.degree + 2})
            self._hoop = [fem.form(hoop * band * dx), fem.form(hoop * cos * band * dx)]
            self._norm = [fem.assemble_scalar(fem.form(w * band * dx)) for w in (1.0, cos * cos)]
            self._rings = Rings(part, (C["H"], C["height"]))
        part.integrator.d.copy(self._d.vector)
        self._d.x.scatter_forward()
        rm = C["R"] + C["t"] / 2
        pts = np.array([[rm, 0, C["H"]], [-rm, 0, C["H"]], [rm, 0, C["height"]],
                        [-rm, 0, C["height"]]])  # fmt: skip
        u = m.deflection(self._d, pts)
        ring_cos = self._rings(self._d.x.array)
        hoop = [fem.assemble_scalar(f) / n for f, n in zip(self._hoop, self._norm, strict=True)]
        if pressure:
            fx = float(model.scheme.forces()["wall"]["integral"][0])
            my = float(fem.assemble_scalar(self._moment))
        else:
            fluid, ids = model.fluid.fluid, model.scheme.wet[0].ids
            f, xp = fluid.wall_forces(ids), fluid.wall_positions(ids)[0]
            fx, my = float(f[:, 0].sum()), float(xp[:, 2] @ f[:, 0])
        return [*u[:, 0].tolist(), fx, my, *hoop, *ring_cos]


def run(args, record) -> dict:
    """The coupled run (through `fsi.driver.drive`): its histories every ``args.sample``
    seconds (the nearest structure step)."""
    from fsi.coupling.cases import cylinder_tank_scene
    from fsi.driver import CoupledModel, drive
    from fsi.observers import Recorder

    scene = cylinder_tank_scene(
        spacing=C["R"] / args.radius_cells, duration=args.duration, elements=args.elements,
        grading=10.0, time_step=args.time_step, sound_speed=args.sound_speed, load=args.load,
        newmark_gamma=args.newmark_gamma,
        excitation={"kind": "record", "record": str(record), "direction": "x"},
    )  # fmt: skip
    load = [os.getloadavg()[0]]
    t0, c0 = time.perf_counter(), time.process_time()
    model = CoupledModel(scene)
    setup, setup_cpu = time.perf_counter() - t0, time.process_time() - c0
    every = max(1, int(round(args.sample / args.time_step)))
    history = Recorder("wall", WallHistory(), every=every)
    t1, c1 = time.perf_counter(), time.process_time()
    drive(model, scene, None, observers=[history])
    wall, cpu = time.perf_counter() - t1, time.process_time() - c1
    load.append(os.getloadavg()[0])
    f = model.fluid.fluid
    m = model.scheme.structure.parts[0].model
    rows = np.column_stack([history.t, np.array(history.values)])
    return {
        "rows": rows,
        "particles": [int(f.n_fluid), int(f.n_boundary)],
        "dofs": int(m.num_dofs()),
        "setup_s": setup,
        "wall_s": wall,
        "setup_cpu_s": setup_cpu,
        "cpu_s": cpu,
        "load": load,
        "model": m,
    }


def static_hoop() -> float:
    """The hoop force at Z_HOOP of the liquid at rest: ρ g (H − z) R (membrane)."""
    return RHO * G * (C["H"] - Z_HOOP) * C["R"]


#: [Hz] the low-pass corner of the measured history before its frequency is fitted: above the
#: impulsive mode, below the 50–80 Hz ripple of the liquid's higher acoustic modes
LOW_PASS = 25.0


def free_frequency(t, u, start, low_pass: float | None = None) -> dict:
    """Fit u ≈ A e^(−σ τ) cos(ω τ + φ) + B + D τ, τ = t − start, over t > start: ω/2π; the
    zero-crossing estimate (crossings of the detrended signal) beside it. ``low_pass``: a
    zero-phase 4th-order Butterworth low-pass [Hz] on u first (uniform samples)."""
    from scipy.optimize import curve_fit

    if low_pass is not None:
        u = zero_phase(u, t[1] - t[0], low_pass)
    sel = t > start
    tau, y = t[sel] - start, u[sel]
    yd = y - np.polyval(np.polyfit(tau, y, 1), tau)
    crossings = np.flatnonzero(np.diff(np.sign(yd)) != 0)
    f0 = (len(crossings) - 1) / (2 * (tau[crossings[-1]] - tau[crossings[0]]))

    def model(s, a, sig, w, ph, b, d):
        return a * np.exp(-sig * s) * np.cos(w * s + ph) + b + d * s

    p0 = [np.abs(yd).max(), 0.0, 2 * math.pi * f0, 0.0, float(np.mean(y)), 0.0]
    best = None
    for ph in np.linspace(0, 2 * math.pi, 8, endpoint=False):
        p0[3] = ph
        try:
            p, _ = curve_fit(model, tau, y, p0=p0, maxfev=20000)
        except RuntimeError:
            continue
        r = float(np.sqrt(np.mean((y - model(tau, *p)) ** 2)) / np.std(y))
        if best is None or r < best[1]:
            best = (p, r)
    p, r = best
    w = abs(p[2])
    return {
        "frequency_Hz": w / (2 * math.pi),
        "zero_crossing_Hz": float(f0),
        "damping_ratio": float(p[1] / w),
        "fit_residual": r,
    }


def references(model, sound_speed) -> dict:
    """The potential-flow wet frequency (incompressible and at c0) on the run's own shell
    model, and the code's."""
    from fsi.coupling import cylinder_added_mass as ca

    wet = ca.cylinder_wet_modes(model, C["R"], C["H"], rho=RHO, terms=30)
    return {
        "added_mass_incompressible_Hz": wet.impulsive()["frequency"],
        "added_mass_at_c0_Hz": wet.impulsive(sound_speed)["frequency"],
        "code_Hz": 1.0 / ca.code_impulsive_period(C["R"], C["H"], C["t"], C["E"], RHO),
    }


def code_histories(t, ts, acc, f_imp) -> dict:
    """The code's impulsive base shear, wall overturning moment and hoop force at Z_HOOP
    (module docstring) under the pulse, S(t) at the frequency ``f_imp``."""
    from scipy.integrate import trapezoid

    from fsi.fluid import tank_theory as theory
    from fsi.motion.spectra import oscillator_history

    R, H = C["R"], C["H"]
    w = 2 * math.pi * f_imp
    u = oscillator_history(np.ascontiguousarray(acc), PULSE_STEP, w, 0.0)[:, 0]
    S = np.interp(t, ts, -w * w * u)
    gamma = H / R
    m_i = RHO * math.pi * R * R * H * theory.impulsive_mass_ratio(gamma)
    s = np.linspace(0, 1, 2001)
    iw = (
        math.pi
        * RHO
        * R
        * H**3
        * trapezoid(theory.impulsive_pressure_coefficient(1.0, s, gamma) * s, s)
    )
    ci = float(theory.impulsive_pressure_coefficient(1.0, Z_HOOP / H, gamma))
    # in the tank frame the liquid feels −A_g: the load on the wall along x is −m_i S
    return {"shear": -m_i * S, "moment": -iw * S, "hoop": ci * RHO * H * R * S, "S": S}


def main(argv: list[str] | None = None) -> int:
    ap = study_parser(__name__, "0.15 s instead of 0.3 s (one period after the pulse)")
    ap.add_argument("--radius-cells", type=float, default=6.0, help="R/dx")
    ap.add_argument("--sound-speed", type=float, default=1480.0, help="c0 [m/s]")
    ap.add_argument(
        "--load", choices=("particle_force", "pressure"), default="particle_force",
        help="coupling.load (module docstring)",
    )  # fmt: skip
    ap.add_argument(
        "--newmark-gamma", type=float, default=0.75,
        help="the wall's Newmark γ, β = (γ + ½)²/4 (module docstring)",
    )  # fmt: skip
    ap.add_argument("--time-step", type=float, default=2e-5, help="structure Δt_s [s]")
    ap.add_argument("--duration", type=float, default=0.3, help="[s]")
    ap.add_argument("--pulse", type=float, default=0.05, help="T_p [s]")
    ap.add_argument("--amplitude-g", type=float, default=0.1, help="a0 [g]")
    ap.add_argument("--elements", type=int, default=768, help="shell cells (about)")
    ap.add_argument("--sample", type=float, default=1e-3, help="history step [s]")
    ap.add_argument(
        "--reanalyse", action="store_true",
        help="no run: the arithmetic again on the histories of OUT/cylinder_flexible.csv and "
        "the run's figures of OUT/cylinder_flexible.json (the same options as the run)",
    )  # fmt: skip
    args = ap.parse_args(argv)
    if args.quick:
        args.duration = 0.15
    args.out.mkdir(parents=True, exist_ok=True)
    ts, acc = pulse(args.amplitude_g * G, args.pulse, args.duration)
    record = args.out / "pulse.csv"
    if args.reanalyse:
        res = _saved(args)
    else:
        np.savetxt(record, np.column_stack([ts, acc]), delimiter=",")
        res = run(args, record)
    rows = res["rows"]
    t = rows[:, 0]
    if rows.shape[1] > 9:  # the cos θ coefficients around the rings at z = H and the top
        u_c, u_top = rows[:, 9], rows[:, 10]
    else:  # a history recorded with the two points only (`cos_theta_part`: odd orders in)
        u_c, u_top = 0.5 * (rows[:, 1] + rows[:, 2]), 0.5 * (rows[:, 3] + rows[:, 4])
    fit = free_frequency(t, u_c, args.pulse + 0.01, LOW_PASS)
    fit["unfiltered"] = free_frequency(t, u_c, args.pulse + 0.01)
    fit["wall_load_Fx"] = free_frequency(t, rows[:, 5], args.pulse + 0.01, LOW_PASS)
    ref = references(res["model"], args.sound_speed)
    # the code's incompressible period carried to the run's c0 by the potential flow's ratio
    ref["code_at_c0_Hz"] = (
        ref["code_Hz"] * ref["added_mass_at_c0_Hz"] / ref["added_mass_incompressible_Hz"]
    )
    f = fit["frequency_Hz"]
    err = {k.replace("_Hz", ""): f / v - 1 for k, v in ref.items()}
    code = code_histories(t, ts, acc, ref["added_mass_at_c0_Hz"])
    # the wall load and moment of the liquid at rest vanish (axisymmetric); the hoop force's
    # cos θ part at θ = π, −N1 (which the liquid's axisymmetric settling leaves out), less its
    # value at rest
    # less its value at rest (the first sample, 0.5 ms into the pulse)
    dyn = {"shear": rows[:, 5], "moment": rows[:, 6], "hoop": rows[0, 8] - rows[:, 8]}
    # the peaks over the pulse and the first free period (the code's history is a forced
    # response of one mode; the run's later part carries the acoustic modes as well)
    first = t <= args.pulse + 1.0 / ref["added_mass_at_c0_Hz"]
    peaks = {
        k: {
            "coupled": float(np.abs(dyn[k][first]).max()),
            "code": float(np.abs(code[k][first]).max()),
            "ratio": float(np.abs(dyn[k][first]).max() / np.abs(code[k][first]).max()),
            "coupled_whole_run": float(np.abs(dyn[k]).max()),
        }
        for k in ("shear", "moment", "hoop")
    }
    out = {
        "tank": C,
        "radius_cells": args.radius_cells,
        "sound_speed": args.sound_speed,
        "load": args.load,
        "newmark_gamma": args.newmark_gamma,
        "structure_time_step": args.time_step,
        "pulse": {"T_p": args.pulse, "a0_g": args.amplitude_g},
        "particles": res["particles"],
        "shell_dofs": res["dofs"],
        "shell_cells": res["model"].mesh.topology.index_map(2).size_local,
        "setup_s": res["setup_s"],
        "run_s": res["wall_s"],
        "setup_cpu_s": res["setup_cpu_s"],
        "run_cpu_s": res["cpu_s"],
        "load_average": res["load"],
        "fit": fit,
        "references_Hz": ref,
        "frequency_error": err,
        "peaks": peaks,
        "displacement_measure": "ring" if rows.shape[1] > 9 else "two points",
        "static_hoop_at_z": {"z": Z_HOOP, "coupled": float(rows[0, 7]), "membrane": static_hoop()},
        "hoop_stress_MPa": {
            "z": Z_HOOP,
            "static": 1e-6 * float(rows[0, 7]) / C["t"],
            "dynamic_peak": 1e-6 * peaks["hoop"]["coupled"] / C["t"],
            "code_dynamic_peak": 1e-6 * peaks["hoop"]["code"] / C["t"],
        },
    }
    write_json(args.out / "cylinder_flexible.json", out)
    names = ["t", "ux_R_H", "ux_-R_H", "ux_R_top", "ux_-R_top", "Fx_wall", "My_wall",
             "N_theta_mean_2m", "N_theta_cos_2m", "ur_cos_H", "ur_cos_top"]  # fmt: skip
    header = names[: rows.shape[1]] + ["code_shear", "code_moment", "code_hoop"]
    table = np.column_stack([rows, code["shear"], code["moment"], code["hoop"]])
    write_csv(args.out / "cylinder_flexible.csv", table.tolist(), header)
    print(f"flexible cylinder R = {C['R']} m, H = {C['H']} m, t = {1e3 * C['t']:.0f} mm, R/dx = "
          f"{args.radius_cells:g}, c0 = {args.sound_speed:g} m/s, Δt_s = {args.time_step:g} s: "
          f"{res['particles'][0]} + {res['particles'][1]} particles, {res['dofs']} dofs, run "
          f"{res['wall_s']:.0f} s")  # fmt: skip
    zc, zeta = fit["zero_crossing_Hz"], fit["damping_ratio"]
    print(f"impulsive frequency (free vibration after the pulse): {f:.3f} Hz (zero "
          f"crossings {zc:.3f}, damping {zeta:.2%})")  # fmt: skip
    for k, v in ref.items():
        print(f"  {k:32s} {v:8.3f} Hz   coupled {err[k.replace('_Hz', '')]:+.2%}")
    for k, v in peaks.items():
        c, r = v["code"], v["ratio"]
        print(f"  peak {k:6s} coupled {v['coupled']:.4g}  code {c:.4g}  ratio {r:.3f}")
    hs = out["hoop_stress_MPa"]
    print(f"  hoop stress at θ = π, z = {Z_HOOP:g} m: static {hs['static']:.2f} MPa, impulsive "
          f"peak {hs['dynamic_peak']:.2f} MPa (code {hs['code_dynamic_peak']:.2f})")  # fmt: skip
    _plot(t, u_c, u_top, dyn, code, f, ref, args.out / "cylinder_flexible.png")
    print(f"wrote {args.out}/cylinder_flexible.{{json,csv,png}}")
    return 0


def _saved(args) -> dict:
    """What `run` returns, from a run's CSV and JSON in ``args.out`` (``--reanalyse``); the
    wall's shell model built again from the scene (for the references)."""
    import json

    from fsi.coupling.cases import cylinder_tank_scene
    from fsi.structure.parts import wall_part

    table = np.loadtxt(args.out / "cylinder_flexible.csv", delimiter=",", skiprows=1)
    old = json.loads((args.out / "cylinder_flexible.json").read_text())
    scene = cylinder_tank_scene(
        spacing=C["R"] / args.radius_cells, elements=args.elements, grading=10.0,
        time_step=args.time_step, sound_speed=args.sound_speed,
    )  # fmt: skip
    model = wall_part(scene.walls[0], scene, "reduced", fake_fluid=True).model
    return {
        "rows": table[:, : table.shape[1] - 3],  # less the code's three columns
        "particles": old["particles"],
        "dofs": old["shell_dofs"],
        "setup_s": old["setup_s"],
        "wall_s": old["run_s"],
        "setup_cpu_s": old.get("setup_cpu_s"),
        "cpu_s": old.get("run_cpu_s"),
        "load": old.get("load_average"),
        "model": model,
    }


def _plot(t, u_c, u_top, dyn, code, f, ref, path):
    fig, ax = pyplot().subplots(2, 2, figsize=(11, 7), sharex=True)
    a = ax[0, 0]
    a.plot(t, 1e3 * u_c, label="z = H")
    a.plot(t, 1e3 * u_top, label="top")
    a.set_ylabel("cos θ radial displacement [mm]")
    a.set_title(f"coupled {f:.2f} Hz; added mass {ref['added_mass_at_c0_Hz']:.2f} Hz, "
                f"EN 1998-4 {ref['code_Hz']:.2f} Hz", fontsize=9)  # fmt: skip
    panels = (
        (ax[0, 1], "shear", "wall load F_x [N]"),
        (ax[1, 0], "moment", "overturning moment of the wall pressure [N m]"),
        (ax[1, 1], "hoop", f"cos θ hoop force at θ = π, z = {Z_HOOP} m [N/m]"),
    )
    for a, k, lab in panels:
        a.plot(t, dyn[k], label="coupled")
        a.plot(t, code[k], "k--", lw=1, label="code: rigid C_i × S(t)")
        a.set_ylabel(lab, fontsize=8)
    for a in ax.ravel():
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    for a in ax[1]:
        a.set_xlabel("t [s]")
    fig.tight_layout()
    save_figure(fig, path)
