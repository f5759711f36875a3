"""The impulsive response of a rigid upright cylindrical tank against Veletsos / EN 1998-4
Annex A: the impulsive mass and the impulsive wall-pressure distribution.

Tank R = 0.25 m, water H = 0.25 m (γ = H/R = 1: m_i/m = 0.548 by eq. (5) of
`fsi.fluid.tank_theory`, f1 = 1.319 Hz), rigid, base acceleration A_g(t) along x.

Which motion isolates the impulsive part. In linear potential flow the base shear is
Q(t) = m_i A_g(t) + Σ m_cn A_cn(t) (`tank_theory`): the impulsive mass follows A_g at once, each
convective mass through its oscillator A_cn. Neither end of the frequency range separates them
in a weakly compressible liquid:

- slow motion (ω ≪ ω1): every convective mass follows the tank, A_cn → A_g, and Q → m A_g, the
  whole liquid's mass, whatever m_i is; the wall pressure is then the tilted hydrostatic
  ρ A_g R cos θ, not C_i of eq. (A.2);
- fast motion (ω ≫ ω1): the convective masses stay behind (A_cn ~ (ω_n/ω)² A_g) and Q → m_i A_g,
  but at 10 ω1 (13 Hz here) the motion nears the liquid's first acoustic modes (c0 = 10 √(g H)
  gives a quarter wave c0/4H = 15.7 Hz), where WCSPH's compressibility amplifies the
  "impulsive" pressure by 1/(1 − (f/f_ac)²) (a liquid that is incompressible has no such mode).

So the study drives the tank with one smooth pulse A_g = a0 sin²(π t/T_p), 0 <= t <= T_p, half
the first sloshing period long, T_p = T1/2, and separates the two parts by their time
histories, not by frequency. The pulse's spectrum lies below 2/T_p = 5.3 Hz, mostly below
3 Hz, where the compressible amplification against the liquid's first antisymmetric acoustic
mode (c0/2π · √((1.84/R)² + (π/2H)²) = 24 Hz) is 1–2 %; and it is over before the sloshing has
built up (at its peak the convective shear is a quarter of the impulsive one), so the two are
not confounded. The measured shear (the liquid's load on the tank, `FluidSolver.tank_load`) is
regressed on the two theory shapes,

    Q(t) ≈ α A_g(t) + β Q_c(t),    Q_c = Σ_{n<=3} m_cn A_cn(t)  (the convective oscillators'
                                   response to the same A_g, eqs. (6)–(7)),

by least squares over the run: the pulse, and 1.2 T1 of free sloshing after it, when A_g = 0
and only the convective part is left. The first oscillator takes the SPH liquid's own
frequency and damping, fitted to that free part (`sloshing_of_the_run`: the spacing moves f1
by −3.3 % at R/dx = 6): with the theory's ω1 the free sloshing drifts out of phase and the fit
passes the mismatch to α. α is the measured impulsive mass, compared with m_i of eq. (5)
(limit 5 %); β ≈ 1 says the convective part is the theory's too (within the SPH damping). The
wall pressure is read as its cos θ part on the liquid's outer ring (ξ = 1 − Δr/2R), from
eight probes around it (`probe_angles`; the hydrostatic part cancels) at ζ = 0.1 … 0.7,
regressed the same way on A_g and that point's convective pressure
Σ ψ_n cosh(λ_n γ ζ) J1(λ_n ξ) A_cn; its A_g coefficient over ρ H is the measured C_i(ξ, ζ),
compared with eq. (A.2) (limit: 5 % of C_i at the base, the distribution's peak: near the
surface C_i → 0).

The whole history is compared too: the peak of the measured shear against the peak of the
theory's m_i A_g + Σ m_cn A_cn (its own ω_n, undamped), which falls in the pulse.

With ``--tank mesh`` the same cylinder is a closed surface mesh (a regular 128-gon, written as
STL into --out, `cylinder_surface`) read as `[tank] mesh_file`: its liquid on the Cartesian
lattice, packed against the mantle (`fsi.fluid.packing`), its walls in shells behind the
facets (`geometry.MeshTank`), where the analytic cylinder's liquid and walls lie on rings. It
checks a user's meshed container against the same theory; the pressure probes then stand Δ/2
inside the wall.

Printed and written (cylinder_impulsive.json/.csv/.png in --out): per R/dx, the particle counts,
α/m against m_i/m, β, the C_i errors, the peak shear against the theory's, the first mode's
frequency against eq. (1) of `cylinder_sloshing`, the wall time.

    fsi study cylinder_impulsive --out runs/cyl-imp [--quick] [--radius-cells 6,8,11]
        [--amplitude-g 0.05] [--tank mesh] [--facets 128] [--preset linear] [--wall mdbc] ...
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fsi.fluid import tank_theory as theory
from fsi.fluid.linear_theory import cylinder_sloshing_frequency
from fsi.motion.spectra import oscillator_history
from fsi.studies import common, numerics
from fsi.studies.common import figure, numbers, study_parser, write_tables

R, H, G, RHO = 0.25, 0.25, 9.81, 1000.0
ZETAS = (0.1, 0.3, 0.5, 0.7)  # ζ = z/H of the wall pressure probes
MODES = 3  # convective modes in the theory's shapes (m_c4/m < 0.15 % at γ = 1)
PULSE_STEP = 0.001  # [s] the pulse's samples (the record is linear between them)
SAMPLE = 0.004  # [s] the loads recorded after the first step past each multiple of it
PROBES = 8  # pressure probes around the liquid's outer column at each height


def probe_angles() -> np.ndarray:
    """θ_k = 2π k/N of the wall pressure probes. The pressure's cos θ part, the theory's
    C_i, is their discrete Fourier coefficient, which no other harmonic below N − 1 enters.
    Two probes at θ = 0 and π alone read where a Cartesian lattice's axes meet the wall
    square on (`--tank mesh`): there the meshed tank's C_i error read 15.2, 22.2 and 11.3 %
    at R/dx = 6, 8, 11, by eight probes 22.4, 29.4 and 12.3 %; on the analytic tank's rings,
    the same all round, the two agree within 1.3 points (benchmarks/results/cylinder_impulsive
    and cylinder_impulsive_mesh)."""
    return 2.0 * math.pi * np.arange(PROBES) / PROBES


def pulse(a0: float, length: float, duration: float, step: float = PULSE_STEP):
    """(t, A_g): a0 sin²(π t/T_p) for t <= T_p, zero after, on samples ``step`` apart."""
    t = np.arange(0.0, duration + step, step)
    a = np.where(t <= length, a0 * np.sin(np.pi * t / length) ** 2, 0.0)
    return t, a


def cylinder_surface(radius: float, height: float, facets: int):
    """(vertices, triangles) of a closed upright cylinder about the z axis, 0 <= z <= height:
    a regular ``facets``-gon (its faces within R (1 − cos(π/facets)) of the circle), the floor
    and the lid fans about their centres."""
    th = 2.0 * np.pi * np.arange(facets) / facets
    ring = np.column_stack([radius * np.cos(th), radius * np.sin(th)])
    v = np.vstack([np.column_stack([ring, np.zeros(facets)]),
                   np.column_stack([ring, np.full(facets, height)]),
                   [[0.0, 0.0, 0.0], [0.0, 0.0, height]]])  # fmt: skip
    i, j = np.arange(facets), (np.arange(facets) + 1) % facets
    side = np.vstack([np.column_stack([i, j, j + facets]),
                      np.column_stack([i, j + facets, i + facets])])  # fmt: skip
    bottom = np.column_stack([np.full(facets, 2 * facets), j, i])
    top = np.column_stack([np.full(facets, 2 * facets + 1), i + facets, j + facets])
    return v, np.vstack([side, bottom, top])


def tank_table(tank: str, spacing: float, out: Path, facets: int) -> tuple[dict, float]:
    """The [tank] of the study: the cylinder (``tank = "cylinder"``, its liquid on rings) or
    the same cylinder as a closed surface mesh of ``facets`` sides written into ``out`` as STL
    (``"mesh"``, its liquid on the Cartesian lattice); and the spacing of the liquid's outer
    column (the ring spacing, or the lattice's)."""
    from fsi.fluid.geometry import CylinderTank, fitted

    if tank == "cylinder":
        table = {"shape": "cylinder", "radius": R, "height": 2.0 * H, "fill_depth": H}
        return table, CylinderTank(R, 2.0 * H).lattice(spacing, H).dx
    import meshio

    path = out / f"cylinder_{facets}.stl"
    if not path.exists():
        v, t = cylinder_surface(R, 2.0 * H, facets)
        meshio.write(str(path), meshio.Mesh(v, [("triangle", t)]))
    table = {"shape": "mesh", "mesh_file": str(path), "fill_depth": H}
    return table, fitted(2.0 * R, spacing)[1]


def impulsive_scene(spacing, duration, record, tank="cylinder", facets=128, **numerics_fields):
    """The study's scene: the rigid cylinder (`tank_table`) under the pulse ``record`` (CSV t,
    a [m/s²]), pressure probes around the liquid's outer column (`probe_angles`)."""
    from fsi import scene

    table, dr = tank_table(tank, spacing, Path(record).parent, facets)
    xr = R - 0.5 * dr
    probes = []
    for z in ZETAS:
        for k, th in enumerate(probe_angles()):
            at = [xr * math.cos(th), xr * math.sin(th), z * H]
            probes.append({"name": f"p{z}_{k}", "kind": "pressure", "position": at})
    data = {
        "scene": {"name": "cylinder_impulsive", "dimension": 3, "duration": duration},
        "tank": table,
        "fluid": {"numerics": {"spacing": spacing, **numerics_fields}},
        "excitation": {"kind": "record", "record": str(record), "direction": "x"},
        "probe": probes,
    }
    return scene.from_dict(data)


def fit(y, *shapes) -> tuple[np.ndarray, float]:
    """Least-squares coefficients of y ≈ Σ c_k shape_k and the residual's rms over y's rms."""
    a = np.column_stack(shapes)
    c, *_ = np.linalg.lstsq(a, y, rcond=None)
    return c, float(np.sqrt(np.mean((y - a @ c) ** 2) / np.mean(y**2)))


def convective_modes(t, ts, acc, shift=1.0, zeta=0.0) -> np.ndarray:
    """A_cn(t) (len(t), MODES) of the theory's oscillators (`tank_theory`) under the pulse
    (samples ``ts``, ``acc``), the first mode's frequency times ``shift``, damping ``zeta``."""
    omegas = theory.convective_omegas(R, H, G, MODES)
    omegas[0] *= shift
    out = np.empty((len(t), MODES))
    for k, w in enumerate(omegas):
        u = oscillator_history(np.ascontiguousarray(acc), PULSE_STEP, float(w), zeta)[:, 0]
        out[:, k] = np.interp(t, ts, -w * w * u)
    return out


def sloshing_of_the_run(t, shear, ts, acc, after) -> tuple[float, float]:
    """(ω1'/ω1, ζ1) of the SPH liquid's own first mode: the theory's convective shear with the
    first frequency shifted and damped, fitted to the measured shear after the pulse (t >
    ``after``, A_g = 0: the convective part alone), over a grid of 0.2 % (0.85–1.15) and
    0.25 % (0–10 %). (The spacing moves f1 by −3.3 % at R/dx = 6, `fsi study
    cylinder_sloshing`: with the theory's own ω1 the free sloshing drifts out of phase and the
    fit would pass it to α.)"""
    m = RHO * math.pi * R * R * H
    mc = m * theory.convective_mass_ratios(H / R, MODES)
    free = t > after
    best = (math.inf, 1.0, 0.0)
    for shift in np.arange(0.85, 1.15, 0.002):
        for zeta in np.arange(0.0, 0.1001, 0.0025):
            qc = convective_modes(t[free], ts, acc, shift, zeta) @ mc
            _, res = fit(shear[free], qc)
            if res < best[0]:
                best = (res, float(shift), float(zeta))
    return best[1], best[2]


@dataclass
class TankLoads:
    """The base shear Q = −F_x of the liquid on the tank and, at each height of ``zetas``,
    the dynamic wall pressure's cos θ part, −(2/N) Σ_k p(θ_k) cos θ_k over the N probes
    around the liquid's outer column (a quantity to record)."""

    zetas: tuple

    def __call__(self, model) -> list:
        from fsi.observers import fluid_of

        s = fluid_of(model)
        force, _ = s.tank_load()
        v = s.probe_values()
        c = np.cos(probe_angles())
        p = [np.array([v[f"p{z}_{k}"] for k in range(len(c))]) for z in self.zetas]
        return [float(-force[0]), *(float(-2.0 / len(c) * (c @ pz)) for pz in p)]


def case(cells: int, a0: float, out: Path, tank="cylinder", facets=128, **numerics_fields):
    """One pulse run at R/dx = ``cells`` (its record written into ``out``): the loads every
    4 ms."""
    from fsi.observers import AtEnd, Recorder
    from fsi.studies.cylinder_sloshing import RingSpacing

    f1 = cylinder_sloshing_frequency(R, H, G)
    length = 0.5 / f1
    duration = length + 1.2 / f1
    ts, acc = pulse(a0, length, duration)
    out.mkdir(parents=True, exist_ok=True)
    record = out / f"pulse_R{cells}.csv"
    np.savetxt(record, np.column_stack([ts, acc]), delimiter=",", header="t [s], a [m/s2]")
    sc = impulsive_scene(R / cells, duration, record, tank, facets, **numerics_fields)
    marks = tuple(np.arange(1, int(duration / SAMPLE) + 1) * SAMPLE)
    return common.case(f"R{cells}", sc, lambda: [
        Recorder("loads", TankLoads(tuple(ZETAS)), every=0, at=marks),
        AtEnd("rings", RingSpacing()),
    ])  # fmt: skip


def result(cells: int, a0: float, scene, summary: dict) -> dict:
    """The measured impulsive mass and C_i of a case (module docstring)."""
    f1 = cylinder_sloshing_frequency(R, H, G)
    length = 0.5 / f1
    ts, acc = pulse(a0, length, scene.duration)
    dr = summary["observers"]["rings"]["value"]
    xi = 1.0 - 0.5 * dr / R
    spacing = scene.fluid.numerics.spacing
    rec = summary["observers"]["loads"]
    rows = np.column_stack([rec["t"], np.array(rec["values"])])
    t = rows[:, 0]
    ag = np.interp(t, ts, acc)
    m = RHO * math.pi * R * R * H
    gamma = H / R
    shift, zeta = sloshing_of_the_run(t, rows[:, 1], ts, acc, length)
    ac = convective_modes(t, ts, acc, shift, zeta)
    qc = ac @ (m * theory.convective_mass_ratios(gamma, MODES))
    (alpha, beta), resid = fit(rows[:, 1], ag, qc)
    mi = theory.impulsive_mass_ratio(gamma)
    qi_ref, qc_ref = theory.base_shear(acc, PULSE_STEP, R, H, RHO, G, MODES)  # the theory's own
    peak_ref = float(np.max(qi_ref + qc_ref))
    ci_ref = theory.impulsive_pressure_coefficient(xi, np.array(ZETAS), gamma)
    peak = float(theory.impulsive_pressure_coefficient(xi, 0.0, gamma))
    ci, cb = [], []
    for k, z in enumerate(ZETAS):
        pc = ac @ theory.convective_pressure_coefficients(xi, z, R, H, MODES)
        (a_k, b_k), _ = fit(rows[:, 2 + k], ag, RHO * pc)
        ci.append(a_k / (RHO * H))
        cb.append(b_k)
    ci = np.array(ci)
    return {
        "R_over_dx": cells,
        "tank": scene.tank.shape,
        "spacing": spacing,
        "ring_spacing": dr,
        "n_fluid": summary["n_fluid"],
        "n_boundary": summary["n_boundary"],
        "steps": summary["steps"],
        "a0": a0,
        "pulse_s": length,
        "mi_over_m_theory": mi,
        "mi_over_m": alpha / m,
        "error_mi": alpha / m / mi - 1.0,
        "peak_shear": float(rows[:, 1].max()),
        "peak_shear_theory": peak_ref,
        "error_peak_shear": float(rows[:, 1].max()) / peak_ref - 1.0,
        "beta_convective": beta,
        "f1_shift": shift,
        "zeta1": zeta,
        "shear_fit_residual": resid,
        "xi": xi,
        "zeta": list(ZETAS),
        "ci_theory": ci_ref.tolist(),
        "ci": ci.tolist(),
        "ci_beta": cb,
        "ci_error_of_peak": ((ci - ci_ref) / peak).tolist(),
        "ci_max_error_of_peak": float(np.abs(ci - ci_ref).max() / peak),
        "wall_time_s": summary["loop_time_s"],
        "setup_time_s": summary["setup_time_s"],
        "t": t.tolist(),
        "shear": rows[:, 1].tolist(),
        "shear_impulsive_theory": (m * mi * ag).tolist(),
        "shear_convective_theory": qc.tolist(),
    }


def main(argv: list[str] | None = None) -> int:
    ap = study_parser(__name__, "R/dx = 6 only", cases=True)
    ap.add_argument("--radius-cells", type=numbers(int), default="6,8,11",
                    help="comma list of R/dx")  # fmt: skip
    ap.add_argument("--amplitude-g", type=float, default=0.05, help="a0 of the pulse [g]")
    ap.add_argument("--tank", choices=("cylinder", "mesh"), default="cylinder",
                    help="the analytic cylinder (liquid on rings) or the same cylinder as a "
                    "closed surface mesh (liquid on the lattice)")  # fmt: skip
    ap.add_argument("--facets", type=int, default=128, help="the mesh's sides (--tank mesh)")
    numerics.add_arguments(ap, preset="scene")
    args = ap.parse_args(argv)
    cells = [6] if args.quick else args.radius_cells
    num = numerics.from_args(args)
    gamma = H / R
    mi = theory.impulsive_mass_ratio(gamma)
    f1 = cylinder_sloshing_frequency(R, H, G)
    print(f"impulsive response of a rigid cylinder, R = {R} m, H = {H} m, m_i/m = {mi:.4f} "
          f"(eq. 5), pulse a0 = {args.amplitude_g} g over T1/2 = {0.5 / f1:.3f} s, "
          f"tank {args.tank}{f' ({args.facets} facets)' if args.tank == 'mesh' else ''}, "
          f"{num}")  # fmt: skip
    print(
        f"{'R/dx':>5} {'fluid':>7} {'mi/m':>7} {'error':>8} {'beta':>6} "
        + " ".join(f"{'Ci ' + str(z) + ' SPH/th':>11}" for z in ZETAS)
        + f" {'max':>6} {'peak Q':>7} {'f1 SPH/th':>9} {'wall [s]':>8}"
    )
    a0 = args.amplitude_g * G
    args.out.mkdir(parents=True, exist_ok=True)
    cases = [case(c, a0, args.out, args.tank, args.facets, **num) for c in cells]
    rows = []
    for c, k, summary in zip(cells, cases, common.run(cases, args), strict=True):
        r = result(c, a0, k.scene, summary)
        rows.append(r)
        cis = " ".join(f"{a:.3f}/{b:.3f}" for a, b in zip(r["ci"], r["ci_theory"], strict=True))
        print(f"{c:5d} {r['n_fluid']:7d} {r['mi_over_m']:7.4f} {r['error_mi']:+8.2%} "
              f"{r['beta_convective']:6.3f} {cis} {r['ci_max_error_of_peak']:6.2%} "
              f"{r['error_peak_shear']:+7.2%} {r['f1_shift']:9.3f} "
              f"{r['wall_time_s']:8.1f}", flush=True)  # fmt: skip
    table = [{k: v for k, v in r.items() if not isinstance(v, list)} for r in rows]
    for t, r in zip(table, rows, strict=True):
        for z, a, b in zip(ZETAS, r["ci"], r["ci_theory"], strict=True):
            t[f"ci_{z}"], t[f"ci_theory_{z}"] = a, b
    write_tables(args.out, "cylinder_impulsive", {"rows": rows, "mi_over_m_theory": mi}, table)
    with figure(args.out / "cylinder_impulsive.png", 1, 2, figsize=(10, 3.8)) as (ax, bx):
        r = rows[-1]
        t = np.asarray(r["t"])
        qi, qc = np.asarray(r["shear_impulsive_theory"]), np.asarray(r["shear_convective_theory"])
        ax.plot(t, r["shear"], "k", lw=1, label=f"SPH, R/dx = {r['R_over_dx']}")
        ax.plot(t, qi + qc, "C0--", label="m_i A_g + Σ m_cn A_cn")
        ax.plot(t, qi, "C1:", label="impulsive m_i A_g")
        ax.set(xlabel="t [s]", ylabel="base shear Q [N]", title="pulse a0 sin²(2πt/T1)")
        ax.legend(fontsize=8)
        zz = np.linspace(0.0, 1.0, 101)
        bx.plot(theory.impulsive_pressure_coefficient(r["xi"], zz, gamma), zz, "C0",
                label="C_i(ξ, ζ), eq. (A.2)")  # fmt: skip
        for q in rows:
            bx.plot(q["ci"], q["zeta"], "o", label=f"SPH, R/dx = {q['R_over_dx']}")
        bx.set(xlabel="C_i = p_i / (ρ H A_g cos θ)", ylabel="ζ = z/H",
               title=f"impulsive wall pressure, ξ = {r['xi']:.3f}")  # fmt: skip
        bx.legend(fontsize=8)
    return 0
