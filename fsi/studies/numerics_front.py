"""Speed against error of the fluid numerics: each candidate scheme on sloshing, rest, dam break.

Each candidate (the named presets of `fsi.studies.numerics` and the cheaper schemes of
`CANDIDATES`) runs, at the seed's spacing dx = 0.02 m of the paper's 2D tank (L = 0.8 m,
H = 0.3 m):

- ``slosh``: the free first mode from a 2 mm cosine surface, 22 s (20 periods;
  `fsi.studies.sloshing_refinement`):
  the period error against linear theory ω² = g k tanh(k H) (f1 = 0.898 Hz) and the damping
  ratio ζ against the laminar Stokes-layer estimate for water (0.043 %);
- ``forced``: sloshing from rest at ω/ω1 = 0.8 for 10 s, linear peak run-up 1 % of H
  (`fsi.studies.forced_response`): the peak error of the antisymmetric gauge part against the
  modal potential solution (the target's measure), and beside it ("modal") the peak error of
  the particles' own wall elevation over the odd modes 1 … 9 against the theory's same sum.
  The peak run-up is 3 mm, 0.15 dx: the gauge reads a surface that far inside a spacing
  through its kernel sums, a reading whose error depends on h, whereas the modal elevation is
  a volume integral of the particles' positions (the two differ by −8 to +14 points across
  the candidates at dx = 0.02 m);
- ``hydrostatic``: the tank at rest for 2 s: the pressure probe at 0.1 H (mean over the last
  second) against hydrostatics ρ0 g (H − z) (`fsi.scene.cases.hydrostatic_scene`, the probe of
  tests/fluid/test_hydrostatic.py);
- ``dam_break``: the Martin & Moyce column (a = 0.1 m, a/dx = 20) to T = t √(2g/a) = 3.5: the
  worst front error against Martin & Moyce (1952, a = 2.25 in) for 1 ≤ T ≤ 3
  (`fsi.studies.dam_break.compare`); it is also the dam-break case of `fsi study stability`;
- ``violent`` and ``high_frequency``: the violent cases of `fsi.studies.stability`
  (a0 = 0.5 g at f1 for 3 s, at 10 f1 for 1 s). A candidate is stable when the dam break and
  the high-frequency case run to their end with no fluid particle in or beyond the wall layers
  (`fsi.guard`: none may enter a wall), and the violent sloshing ends without a NaN or a
  collapsed Δt: the tank is open at the top, so it may stop when the liquid leaves over the
  walls (its end time and the particles over the walls are reported).

Where the low-dissipation schemes (laminar viscosity, MLS, no δ-SPH) let liquid into a wall,
at 10 f1, it is the contact line: the fluid particles at the free surface by a side wall
(z = 0.25–0.30 m, fill 0.30 m), none from the bulk. The wall then acts as a wavemaker of
a0/ω² = 1.5 mm stroke whose waves (λ = g/(2π f²) = 1.9 cm) the spacing cannot carry, so the
contact line climbs the wall in pulses (up to 0.46 m/s) and drifts towards it, while the wall
particles and the liquid there both have pressures near zero: the pushes of the wall and of
the liquid on such a particle (each up to 48 m/s²) cancel to a few m/s², no more than the
body force of ±4.9 m/s², nothing holds it off the wall, and it crosses the face, by up to
0.17 dx at h = 3 dx (0.21 dx at 2.5 dx, 0.06 dx at 2 dx: the Wendland gradient vanishes at
r ≪ h, so a wall of larger h is softer at the scale of a spacing). Candidates
that answer it (`fsi.fluid.equations`, the wall terms): Monaghan's α in the fluid–wall pairs
alone (``wall_alpha``; it also damps the flow along the walls), mDBC's pressure from a ghost
node (``wall = "mdbc"``) and Monaghan's (1994) repulsive wall force (``wall_repulsion``,
conservative, within r0 = 0.75 dx of a wall particle only).

With the repulsive force the laminar MLS scheme's forced peak error goes from −5.5 % at
h = 2 dx to +5.4 % at 2.5 dx; the candidates between (2.2–2.45 dx) do not interpolate. At
h = 2.2–2.3 dx the wall lattice is an anti-spring on the first fluid column
(K/ω1² = −0.13 to −0.20 at d = H/2 and dx = 0.02 m, `fsi.studies.wall_lattice`; at 2 and
2.4 dx every column's K is ≥ 0, at most 0.06 and 0.04, at 2.5 dx |K| ≤ 0.014), and there the
free mode grows (2.2 dx) or is damped ten times the water's (2.25–2.3 dx). And at 2.4–2.5 dx
the damping and the forced peak of one scheme move with Δt: the candidates ``…-cfl<x>`` run
the three closest schemes again at cfl 0.28, 0.29, 0.31 instead of 0.3, which leaves the
scheme as it is, and the study prints each scheme's spread over its four runs and how many of
them meet every target (`spreads`): a target met inside that spread is a draw of Δt, not a
property of the scheme.

The targets (the free mode within 0.5 % of the period and 3× the physical damping, forced
peak within 5 %, stable) are checked per candidate. The cost is the CPU time
(time.process_time of the worker, one Numba thread) of each case's time loop and its
particle interactions; the front is the set of candidates no other beats in both error and
CPU time (a fitted ζ ≤ 0, an amplitude that grows, misses the damping target and is left out
of that front). Writes numerics_front.json/.csv/.png into --out; every case is an ordinary run
folder OUT/<candidate>-<case> of the sweep.

    fsi study numerics_front --out runs/numerics-front [--quick] [--candidates scene,linear,...]
        [--workers 1]
"""

from __future__ import annotations

import copy
import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from fsi.fluid.boundaries import layers_needed
from fsi.studies import common, dam_break, forced_response, sloshing_refinement, stability
from fsi.studies.common import study_parser, write_tables
from fsi.studies.numerics import PRESETS

L, H, G, RHO0 = 0.8, 0.3, 9.81, 1000.0
A = 0.1  # the dam-break column's width [m]


def _scheme(h_ratio, viscosity="laminar", density="delta", **more) -> dict:
    """[fluid.numerics] fields of a candidate: Wendland kernel, the viscosity (laminar: the
    liquid's ν, no artificial viscosity; artificial: α = 0.01), the density treatment (δ-SPH
    δ = 0.1 or MLS re-initialisation every 30 steps) and further fields (``wall_alpha``: the
    walls' own α; ``wall_repulsion`` 0.01: D = 0.01 c0² = g H of the repulsive wall force)."""
    num = {"kernel": "wendland", "h_ratio": h_ratio, "viscosity": viscosity}
    num["alpha"] = 0.0 if viscosity == "laminar" else 0.01
    if density == "delta":
        num |= {"density_diffusion": 0.1, "reinit": "none"}
    else:
        num |= {"density_diffusion": 0.0, "reinit": "mls"}
    return num | more


CANDIDATES = {
    "scene": dict(PRESETS["scene"]),
    "defaults": {"kernel": "cubic"},  # `fsi.scene.FluidNumerics` as it is (seed scenes: Wendland)
    "linear": dict(PRESETS["linear"]),
    "h3-laminar-mls": _scheme(3.0, density="mls"),
    "h2-laminar-delta": _scheme(2.0),
    "h2-laminar-mls": _scheme(2.0, density="mls"),
    "h2-laminar-delta-mdbc": _scheme(2.0, wall="mdbc"),
    "h2-laminar-delta-shifting": _scheme(2.0, shifting=1.0),
    "h2-laminar-delta-verlet": _scheme(2.0, integrator="symplectic"),
    "h2-laminar-delta-mdbc-verlet": _scheme(2.0, wall="mdbc", integrator="symplectic"),
    "h2.5-laminar-mls": _scheme(2.5, density="mls"),
    "h2.5-laminar-delta-verlet": _scheme(2.5, integrator="symplectic"),
    "h3-laminar-mls-verlet": _scheme(3.0, density="mls", integrator="symplectic"),
    "h2-cubic-laminar-delta": _scheme(2.0, kernel="cubic"),
    "h1.5-laminar-delta": _scheme(1.5),
    "h1.5-laminar-delta-mdbc": _scheme(1.5, wall="mdbc"),
    "h1.5-artificial-delta": _scheme(1.5, viscosity="artificial"),
    "h3-laminar-mls-wall-alpha0.05": _scheme(3.0, density="mls", wall_alpha=0.05),
    "h3-laminar-mls-mdbc": _scheme(3.0, density="mls", wall="mdbc"),
    "h3-laminar-mls-repulsion": _scheme(3.0, density="mls", wall_repulsion=0.01),
    "h2.5-laminar-mls-repulsion": _scheme(2.5, density="mls", wall_repulsion=0.01),
    "h2-laminar-mls-repulsion": _scheme(2.0, density="mls", wall_repulsion=0.01),
    # h between 2 and 2.5 dx, where the forced peak error changes sign (see the docstring)
    "h2.2-laminar-mls-repulsion": _scheme(2.2, density="mls", wall_repulsion=0.01),
    "h2.25-laminar-mls-repulsion": _scheme(2.25, density="mls", wall_repulsion=0.01),
    "h2.25-laminar-delta-repulsion": _scheme(2.25, wall_repulsion=0.01),
    "h2.3-laminar-mls-repulsion": _scheme(2.3, density="mls", wall_repulsion=0.01),
    "h2.4-laminar-mls-repulsion": _scheme(2.4, density="mls", wall_repulsion=0.01),
    "h2.45-laminar-mls-repulsion": _scheme(2.45, density="mls", wall_repulsion=0.01),
}
# the spread of the measures: the three closest schemes again at a Δt 3-7 % off (cfl 0.28,
# 0.29, 0.31 instead of 0.3), a perturbation that leaves the scheme as it is
CANDIDATES |= {
    f"h{h:g}-laminar-mls-repulsion-cfl{cfl:g}": _scheme(
        h, density="mls", wall_repulsion=0.01, cfl=cfl
    )
    for h in (2.4, 2.45, 2.5)
    for cfl in (0.28, 0.29, 0.31)
}

PERIOD_TARGET = 0.005  # |T/T_theory − 1|
DAMPING_TARGET = 3.0  # ζ / ζ_Stokes-layer of water
FORCED_TARGET = 0.05  # |peak/peak_theory − 1|


def fields(name: str) -> dict:
    """A candidate's [fluid.numerics] fields with the boundary layers its kernel needs."""
    num = dict(CANDIDATES[name])
    num["boundary_layers"] = layers_needed(num.get("wall", "dbc"), num.get("h_ratio", 1.5))
    return num


@dataclass
class CpuClock:
    """The CPU time [s] (time.process_time) of the time loop, from its start to its end."""

    name: str = "cpu"

    def start(self, model, scene, out) -> None:
        self._t0 = time.process_time()

    def after_step(self, model) -> None:
        pass

    def finish(self, model) -> dict:
        return {"seconds": time.process_time() - self._t0}


def _timed(case, name):
    """The case renamed, with a CpuClock beside its observers."""
    observers = case.observers

    def build():
        return [*(observers() if observers else []), CpuClock()]

    return dataclasses.replace(case, name=name, observers=build)


def sizes(quick: bool) -> dict:
    """Spacings and durations: the seed's dx = 0.02 m (``--quick``: 0.04 m, shorter)."""
    if quick:
        return {"dx": 0.04, "slosh_s": 3.0, "forced_s": 2.0, "rest_s": 1.0, "dam_ratio": 10}
    return {"dx": 0.02, "slosh_s": 22.0, "forced_s": 10.0, "rest_s": 2.0, "dam_ratio": 20}


def cases_of(name: str, quick: bool, out) -> list:
    """The cases of one candidate (see the module docstring), named <candidate>-<case>."""
    from fsi import scene as scenes
    from fsi.observers import Probe, Recorder
    from fsi.scene.cases import dam_break_scene, hydrostatic_scene
    from fsi.sweep import Case

    num, sz = fields(name), sizes(quick)
    dx = sz["dx"]
    slosh = sloshing_refinement.case(dx, sz["slosh_s"], **num)
    forced = forced_response.case(0.8, dx, sz["forced_s"], 0.01 * H, workdir=out, **num)
    rest = hydrostatic_scene(dim=2, length=L, depth=H, spacing=dx, duration=sz["rest_s"], **num)
    since = sz["rest_s"] - 1.0 if sz["rest_s"] > 1.0 else 0.5 * sz["rest_s"]
    probe = Probe(("p_0.1H", "p_0.5H"))
    tscale = math.sqrt(2 * G / A)
    dam = dam_break_scene(a=A, spacing=A / sz["dam_ratio"], duration=3.5 / tscale, **num)
    front = dam_break.Front(A)
    at_rest = common.case("", rest, lambda: [Recorder("p", probe, every=5, since=since)])
    released = common.case("", dam, lambda: [Recorder("front", front, every=5, initial=True)])
    out_cases = [
        _timed(slosh, f"{name}-slosh"),
        _timed(forced, f"{name}-forced"),
        _timed(at_rest, f"{name}-hydrostatic"),
        _timed(released, f"{name}-dam_break"),
    ]
    violent = stability.fluid_cases(quick)
    for key, label in (("violent_sloshing", "violent"), ("high_frequency", "high_frequency")):
        d = copy.deepcopy(violent[key])
        d["fluid"]["numerics"] |= num
        out_cases.append(_timed(Case("", scenes.from_dict(d)), f"{name}-{label}"))
    return out_cases


def _cost(summary: dict) -> dict:
    """CPU s of the loop, steps and particle interactions of a case."""
    return {
        "cpu_s": summary["observers"]["cpu"]["seconds"],
        "steps": summary["steps"],
        "interactions": summary["interactions_per_s"] * summary["run_time_s"],
        "neighbours": summary["neighbours_per_particle"],
        "particles": summary["particles"],
    }


def _stable(summary: dict, spills: bool) -> bool:
    """A hard case ran to its end with no fluid particle in or beyond the wall layers; one
    that ``spills`` (the violent sloshing: the tank is open at the top, `fsi.guard`) may also
    stop when the liquid leaves over the walls, and counts the particles flying over them as
    no failure, but not a NaN or a collapsed Δt."""
    g = summary.get("guard", {})
    if spills:
        return summary["status"] == "complete" or (
            summary.get("diverged", {}).get("reason") == "left_domain"
        )
    return (summary["status"] == "complete" and not g.get("max_particles_in_walls")
            and not g.get("max_particles_outside"))  # fmt: skip


def _verdict(summary: dict) -> str:
    """A hard case's status, and the fluid particles found in and beyond the walls."""
    g = summary.get("guard", {})
    reason = summary.get("diverged", {}).get("reason", "")
    return (f"{summary['status']}{' ' + reason if reason else ''}, "
            f"{g.get('max_particles_in_walls')} in walls, "
            f"{g.get('max_particles_outside')} beyond")  # fmt: skip


def hydrostatic_error(summary: dict) -> float:
    """p(0.1 H) over the recorded end of the rest, mean, against ρ0 g 0.9 H."""
    values = np.array(summary["observers"]["p"]["values"])
    return float(values[:, 0].mean() / (RHO0 * G * 0.9 * H) - 1.0)


def dam_break_error(summary: dict) -> float:
    """The worst front error against Martin & Moyce (a = 2.25 in) for 1 ≤ T ≤ 3."""
    rec = summary["observers"]["front"]
    T = np.array(rec["t"]) * math.sqrt(2 * G / A)
    rows = dam_break.compare(T, np.array(rec["values"]), dam_break.MARTIN_MOYCE_225, (1.0, 3.0))
    return max(abs(r[3]) for r in rows) if rows else float("nan")


def row(name: str, cases: list, done: list, quick: bool) -> dict:
    """A candidate's figures from its cases' summaries (in `cases_of`'s order)."""
    by = {c.name.removeprefix(name + "-"): (c, s) for c, s in zip(cases, done, strict=True)}
    c, s = by["slosh"]
    slosh = sloshing_refinement.result(c.scene, s)
    sz = sizes(quick)
    forced = forced_response.result(0.8, sz["dx"], sz["forced_s"], 0.01 * H, 0.5,
                                    by["forced"][1])  # fmt: skip
    num = CANDIDATES[name]
    r = {
        "candidate": name,
        "h_ratio": num.get("h_ratio", 1.5),
        "kernel": num.get("kernel", "cubic"),
        "viscosity": num.get("viscosity", "artificial"),
        "density": "delta" if num.get("density_diffusion", 0.0) > 0 else num.get("reinit", "mls"),
        "wall": num.get("wall", "dbc"),
        "wall_alpha": num.get("wall_alpha", 0.0),
        "wall_repulsion": num.get("wall_repulsion", 0.0),
        "shifting": num.get("shifting", 0.0),
        "integrator": num.get("integrator", "predictor_corrector"),
        "cfl": num.get("cfl", 0.3),
        "period_error": slosh["error"],
        "zeta": slosh["zeta"],
        "zeta_water": slosh["zeta_viscous"],
        "forced_peak_error": forced["peak_error"],
        "forced_modal_error": forced["modal_peak_error"],
        "hydrostatic_error": hydrostatic_error(by["hydrostatic"][1]),
        "dam_break_error": dam_break_error(by["dam_break"][1]),
    }
    hard = ("dam_break", "violent", "high_frequency")
    r["stable"] = all(_stable(by[k][1], spills=k == "violent") for k in hard)
    r["violent_t_end"] = by["violent"][1]["time"]
    r["stability"] = "; ".join(f"{k}: {_verdict(by[k][1])}" for k in hard)
    for key, (_, summary) in by.items():
        for field, value in _cost(summary).items():
            r[f"{key}_{field}"] = value
    r["cpu_s"] = sum(r[f"{k}_cpu_s"] for k in by)
    r["us_per_step"] = 1e6 * r["slosh_cpu_s"] / r["slosh_steps"]
    r["cost_3d"] = cost_3d(num)
    r["meets"] = {
        "period": abs(r["period_error"]) <= PERIOD_TARGET,
        "damping": 0.0 < r["zeta"] <= DAMPING_TARGET * r["zeta_water"],
        "forced": abs(r["forced_peak_error"]) <= FORCED_TARGET,
        "stable": r["stable"],
    }
    r["meets_all"] = all(r["meets"].values())
    r["misses"] = ",".join(k for k, ok in r["meets"].items() if not ok)
    r["meets_all_modal"] = (
        all(ok for k, ok in r["meets"].items() if k != "forced")
        and abs(r["forced_modal_error"]) <= FORCED_TARGET
    )
    return r


def cost_3d(num: dict) -> float:
    """The pair-loop work of a step in 3D relative to the scene preset's: the neighbours grow
    as (h/dx)³ and the one-evaluation integrator halves the evaluations a step (Δt is the same,
    eq. (12)); the work of the wall treatment is left out (mDBC: measured in 2D)."""
    evaluations = 0.5 if num.get("integrator") == "symplectic" else 1.0
    return (num.get("h_ratio", 1.5) / 1.5) ** 3 * evaluations


def front(points: list[tuple[float, float]]) -> list[int]:
    """Indices of the points (cost, error) that no other point beats in both, by cost."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    keep, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            keep.append(i)
            best = points[i][1]
    return keep


SPREAD_KEYS = ("period_error", "zeta", "forced_peak_error", "forced_modal_error")


def spreads(rows: list) -> dict:
    """For each scheme also run at other CFL numbers (the candidates <scheme>-cfl<x>): the
    least, median and largest of each error over its runs, and how many meet every target."""
    groups: dict[str, list] = {}
    for r in rows:
        groups.setdefault(r["candidate"].partition("-cfl")[0], []).append(r)
    out = {}
    for base, rs in groups.items():
        if len(rs) < 2:
            continue
        out[base] = {"cfl": sorted(r["cfl"] for r in rs), "runs": len(rs),
                     "meeting": sum(r["meets_all"] for r in rs)}  # fmt: skip
        for key in SPREAD_KEYS:
            v = sorted(r[key] for r in rs)
            out[base][key] = {"min": v[0], "median": float(np.median(v)), "max": v[-1]}
    return out


PANELS = (  # (key of the error, its case for the cost, label)
    ("period_error", "slosh", "|period error|, free first mode"),
    ("zeta", "slosh", "damping ratio ζ, free first mode"),
    ("forced_peak_error", "forced", "|peak error|, forced ω/ω1 = 0.8"),
    ("hydrostatic_error", "hydrostatic", "|p(0.1H) error|, at rest"),
    ("dam_break_error", "dam_break", "worst front error, dam break"),
)


def plot(path, rows: list) -> None:
    """Each error against the CPU s of its case, one marker per candidate (small, unlabelled:
    a scheme's runs at other CFL numbers, in its marker), the front drawn."""
    markers = "osD^v<>phX*P8"
    bases = list(dict.fromkeys(r["candidate"].partition("-cfl")[0] for r in rows))
    with common.figure(path, 2, 3, figsize=(14, 8)) as axes:
        flat = axes.ravel()
        for ax, (key, case, label) in zip(flat, PANELS, strict=False):
            shown = [i for i, r in enumerate(rows) if key != "zeta" or r[key] > 0.0]
            pts = [(rows[i][f"{case}_cpu_s"], abs(rows[i][key])) for i in shown]
            for i, (x, y) in zip(shown, pts, strict=True):
                base, variant, _ = rows[i]["candidate"].partition("-cfl")
                k = bases.index(base)
                face = f"C{k % 10}" if rows[i]["stable"] else "none"
                ax.plot(x, y, markers[k % len(markers)], color=f"C{k % 10}", mfc=face,
                        ms=4 if variant else 8,
                        label="_nolegend_" if variant else base)  # fmt: skip
            on = front(pts)
            ax.plot([pts[i][0] for i in on], [pts[i][1] for i in on], "k--",
                    drawstyle="steps-post", lw=0.8, label="front")  # fmt: skip
            growing = [r["candidate"] for r in rows if key == "zeta" and r[key] <= 0.0]
            if growing:
                ax.text(0.02, 0.02, "ζ ≤ 0 (amplitude grows): " + ", ".join(growing),
                        transform=ax.transAxes, fontsize=7)  # fmt: skip
            if key == "period_error":
                ax.axhline(PERIOD_TARGET, color="r", ls=":", label="target")
            elif key == "zeta":
                ax.axhline(rows[0]["zeta_water"], color="b", ls=":")
                label += " (blue: water)"
                ax.axhline(DAMPING_TARGET * rows[0]["zeta_water"], color="r", ls=":",
                           label="target")  # fmt: skip
            elif key == "forced_peak_error":
                ax.axhline(FORCED_TARGET, color="r", ls=":", label="target")
            ax.set(xscale="log", yscale="log", xlabel=f"CPU s ({case} case)", title=label)
        legend = flat[len(PANELS)]
        legend.axis("off")
        handles, labels = flat[0].get_legend_handles_labels()
        legend.legend(handles, labels, loc="center", fontsize=7, ncol=2,
                      title="hollow: fails the stability check\nsmall: the scheme at cfl "
                      "0.28, 0.29, 0.31", title_fontsize=8)  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = study_parser(__name__, "dx = 0.04 m, short runs", cases=True)
    ap.add_argument("--candidates", default=",".join(CANDIDATES),
                    help=f"comma list of {list(CANDIDATES)}")  # fmt: skip
    args = ap.parse_args(argv)
    names = [c.strip() for c in args.candidates.split(",") if c.strip()]
    bad = [c for c in names if c not in CANDIDATES]
    if bad:
        ap.error(f"unknown candidate(s) {bad}; choose from {list(CANDIDATES)}")
    args.out.mkdir(parents=True, exist_ok=True)
    per = {n: cases_of(n, args.quick, args.out) for n in names}
    done = common.run([c for n in names for c in per[n]], args)
    rows, k = [], 0
    for n in names:
        rows.append(row(n, per[n], done[k : k + len(per[n])], args.quick))
        k += len(per[n])
    sz = sizes(args.quick)
    print(f"fluid numerics, speed against error: dx = {sz['dx']} m, targets |period| <= "
          f"{PERIOD_TARGET:.1%}, zeta <= {DAMPING_TARGET:g} x {rows[0]['zeta_water']:.3%}, "
          f"|forced peak| <= {FORCED_TARGET:.0%}, stable")  # fmt: skip
    head = (f"{'candidate':36s} {'period':>7s} {'zeta':>7s} {'forced':>7s} {'modal':>7s} "
            f"{'hydro':>7s} "
            f"{'front':>7s} {'stable':>6s} {'viol t':>6s} {'CPU s':>7s} {'slosh s':>7s} "
            f"{'us/step':>7s} {'neigh':>5s} {'interact':>9s} {'3D':>4s}  misses")  # fmt: skip
    print(head)
    for r in rows:
        print(f"{r['candidate']:36s} {r['period_error']:+7.2%} {r['zeta']:7.3%} "
              f"{r['forced_peak_error']:+7.1%} {r['forced_modal_error']:+7.1%} "
              f"{r['hydrostatic_error']:+7.2%} "
              f"{r['dam_break_error']:7.1%} {'yes' if r['stable'] else 'NO':>6s} "
              f"{r['violent_t_end']:6.2f} {r['cpu_s']:7.1f} {r['slosh_cpu_s']:7.1f} "
              f"{r['us_per_step']:7.0f} {r['slosh_neighbours']:5.1f} "
              f"{r['slosh_interactions']:9.2e} {r['cost_3d']:4.1f}  "
              f"{r['misses'] or '-'}", flush=True)  # fmt: skip
    fronts = {}
    for key, case, _ in PANELS:
        shown = [r for r in rows if key != "zeta" or r[key] > 0.0]
        on = front([(r[f"{case}_cpu_s"], abs(r[key])) for r in shown])
        fronts[key] = [shown[i]["candidate"] for i in on]
        print(f"front of {key}: {', '.join(fronts[key])}")
    spread = spreads(rows)
    for base, sp in spread.items():
        cfl = ", ".join(f"{c:g}" for c in sp["cfl"])
        ranges = "; ".join(f"{k} {sp[k]['min']:+.3%} .. {sp[k]['max']:+.3%} "
                           f"(median {sp[k]['median']:+.3%})" for k in SPREAD_KEYS)  # fmt: skip
        print(f"spread of {base} over cfl {cfl}: {ranges}; meets every target in "
              f"{sp['meeting']} of {sp['runs']}")  # fmt: skip
    meeting = [r["candidate"] for r in rows if r["meets_all"]]
    for r in rows:
        if not r["stable"]:
            print(f"{r['candidate']} unstable: {r['stability']}")
    print(f"meeting every target: {', '.join(meeting) or 'none'}")
    modal = [r["candidate"] for r in rows if r["meets_all_modal"]]
    print(f"meeting every target with the forced peak of the modal elevation: "
          f"{', '.join(modal) or 'none'}")  # fmt: skip
    table = [{k: v for k, v in r.items() if k != "meets"} for r in rows]
    data = {"quick": args.quick, "sizes": sz, "candidates": {n: fields(n) for n in names},
            "rows": rows, "fronts": fronts, "meeting": meeting,
            "meeting_modal": modal, "spreads": spread}  # fmt: skip
    write_tables(args.out, "numerics_front", data, table)
    plot(args.out / "numerics_front.png", rows)
    return 0
