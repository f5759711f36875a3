"""The coupled cost of a curved wall against a flat one, per wet wall particle and per step.

Two coupled tanks of the same liquid, the same wet wall and the same shell, the one wall
flat, the other curved:

- ``flat``: a box L x W (L W = π R², W = 2π R), water H deep, its side x+ (W wide) a deformable
  steel wall, the others rigid;
- ``curved``: the upright cylinder of radius R, water H deep, its side wall deformable
  (fsi.coupling.cases.cylinder_tank_data's kind of tank).

Both walls are 2π R wide and ``height`` tall, of t = 10 mm steel clamped at the base, free at
the top, about ``--elements`` quadrilaterals (the flat one Q1 geometry, the curved one
quadratic), P2 displacement and rotation; the particles at the same spacing, so the wet
particles (the wall's boundary particles, bound to it), the fluid particles and the
structural dofs nearly match. Each model is built, its hydrostatic initial state computed and
two steps taken (compilation, factorisation); then the two take turns, ``--steps`` coupled
steps each, in the order A B B A per round, for ``--rounds`` rounds, in one process.

Each step's CPU time (``time.process_time``) is split as the coupling splits it
(`fsi.coupling.scheme`, whose timers are read on the process clock here), and its transfer
further by wrapping the partners' calls:

- ``structure``: the Newmark step (`Structure.advance`), less the load assembly;
- ``load``: assembling the pressure load −Q·P (`ShellSolver._pressure_vector`) and setting the
  pressure (`Structure.set_pressure`);
- ``motion``: the wall particles' and pressure points' positions from the shell state
  (`Structure.surface_state`: eq. 25, one sparse product per binding) and placing the
  particles (`Fluid.set_wall_motion`);
- ``sampling``: the wet-face pressure (`Fluid.sample_pressure`, eq. 27);
- ``fluid``: the fluid's sub-steps, less the calls above made inside them.

Printed beside the sizes: the once-only cost of binding the wall particles and pressure points
to the wall and of the hydrostatic initial state's transfer (`CoupledScheme.setup_s`), per wet
particle.

Everything runs on one thread (Numba, OpenMP and BLAS set to 1 before they load): the process
clock then charges each category its own work, not the spin of idle threads beside it. The
figures are the medians over the turns of µs per structure step per wet particle, and the
median over the rounds of the ratio curved / flat (each kind's two turns of the round). Run
from the repository root:

    .venv/bin/python benchmarks/curved_wall_cost.py [--quick] [--spacing 0.1] [--out DIR]

writes DIR/curved_wall_cost_dx<spacing>.json (sizes, figures, load) and turns_dx<spacing>.csv
(the CPU seconds of every turn by category); DIR is benchmarks/results/curved_wall_cost.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import statistics
import time
from pathlib import Path

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # before Numba and the BLAS load (module docstring)

CATEGORIES = ("structure", "load", "motion", "sampling", "fluid")
TRANSFER = ("load", "motion", "sampling")


def scene_data(kind: str, radius: float, height: float, depth: float, spacing: float,
               elements: int, time_step: float) -> dict:  # fmt: skip
    """The flat or the curved tank (module docstring) as scene data."""
    wall = {"thickness": 0.01, "elements": elements,
            "material": {"E": 2.1e11, "nu": 0.3, "density": 7850.0},
            "supports": {"bottom": "clamped", "top": "free"}}  # fmt: skip
    if kind == "curved":
        tank = {"shape": "cylinder", "radius": radius, "height": height, "fill_depth": depth}
        wall["side"] = "wall"
    else:
        width = 2 * math.pi * radius
        tank = {"length": math.pi * radius**2 / width, "width": width, "height": height,
                "fill_depth": depth}  # fmt: skip
        wall["side"] = "x+"
        wall["supports"] = {**wall["supports"], "left": "free", "right": "free"}
    return {
        "scene": {"name": f"curved_wall_cost_{kind}", "dimension": 3, "duration": 10.0},
        "tank": tank,
        "fluid": {"density": 1000.0, "gravity": 9.81,
                  "numerics": {"spacing": spacing, "kernel": "wendland"}},
        "wall": [wall],
        "structure": {"numerics": {"analysis": "dynamic", "time_step": time_step}},
        "coupling": {"initial_state": "hydrostatic"},
        "output": {"interval": 10.0},
    }  # fmt: skip


class Clock:
    """CPU seconds per category, from wrapped calls; nested calls are charged to the inner
    category only (its time is taken off the outer one)."""

    def __init__(self):
        self.spent = dict.fromkeys(CATEGORIES, 0.0)
        self._stack: list[list] = []

    def wrap(self, obj, name: str, category: str) -> None:
        inner = getattr(obj, name)

        def timed(*args, **kwargs):
            frame = [category, time.process_time(), 0.0]
            self._stack.append(frame)
            try:
                return inner(*args, **kwargs)
            finally:
                self._stack.pop()
                total = time.process_time() - frame[1]
                self.spent[category] += total - frame[2]
                if self._stack:
                    self._stack[-1][2] += total

        setattr(obj, name, timed)


class Model:
    """One coupled tank with its clock."""

    def __init__(self, kind: str, data: dict):
        import types

        import fsi.coupling.scheme as scheme_mod
        import fsi.scene as scenes
        from fsi.driver import CoupledModel

        # the scheme's own timers (fluid, structure, transfer) on the process clock
        scheme_mod.time = types.SimpleNamespace(perf_counter=time.process_time)
        self.kind = kind
        self.model = CoupledModel(scenes.from_dict(data))
        sch = self.model.scheme
        self.clock = Clock()
        st, fl = sch.structure, sch.fluid
        self.clock.wrap(st, "_pressure_vector", "load")
        self.clock.wrap(st, "set_pressure", "load")
        self.clock.wrap(st, "surface_state", "motion")
        self.clock.wrap(fl, "set_wall_motion", "motion")
        self.clock.wrap(fl, "sample_pressure", "sampling")
        self.wet = int(sum(len(w.ids) for w in sch.wet))
        self.points = int(sum(len(w.pressure_points.x0) for w in sch.wet))
        self.fluid_particles = int((fl.kind == 0).sum())
        self.boundary_particles = int((fl.kind != 0).sum())
        self.dofs = int(st.num_dofs())
        self.cells = int(st.parts[0].model.mesh.topology.index_map(2).size_local)
        # once, at the start: binding the wall particles and pressure points (WetSide.build)
        # and the hydrostatic initial state's sampling and motions, on the process clock
        self.setup_transfer = float(sch.setup_s.get("transfer", 0.0))
        self.setup_structure = float(sch.setup_s.get("structure", 0.0))

    def run(self, steps: int) -> dict:
        """CPU seconds per category over ``steps`` coupled steps, and the fluid sub-steps."""
        sch = self.model.scheme
        before = dict(sch.timers)
        spent0 = dict(self.clock.spent)
        n0 = sch.fluid.n_steps
        c0 = time.process_time()
        for _ in range(steps):
            self.model.step()
        total = time.process_time() - c0
        t = {k: sch.timers[k] - before[k] for k in sch.timers}
        d = {k: self.clock.spent[k] - spent0[k] for k in CATEGORIES}
        # the scheme's structure timer holds the load assembly inside the Newmark step, and
        # its fluid timer the sampling and motion made inside the sub-steps (module docstring)
        out = {
            "structure": t["structure"] - d["load"],
            "load": d["load"],
            "motion": d["motion"],
            "sampling": d["sampling"],
        }
        out["fluid"] = total - sum(out.values())
        out["total"] = total
        out["substeps"] = sch.fluid.n_steps - n0
        return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--radius", type=float, default=1.0)
    ap.add_argument("--height", type=float, default=1.3)
    ap.add_argument("--depth", type=float, default=1.0)
    ap.add_argument("--spacing", type=float, default=0.1)
    ap.add_argument("--elements", type=int, default=512)
    ap.add_argument("--time-step", type=float, default=5e-4)
    ap.add_argument("--steps", type=int, default=40, help="coupled steps a turn")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="3 rounds of 5 steps")
    ap.add_argument("--out", default="benchmarks/results/curved_wall_cost")
    a = ap.parse_args(argv)
    if a.quick:
        a.steps, a.rounds = 5, 3
    load0 = os.getloadavg()
    models = {}
    for kind in ("flat", "curved"):
        c0 = time.process_time()
        data = scene_data(kind, a.radius, a.height, a.depth, a.spacing, a.elements, a.time_step)
        m = models[kind] = Model(kind, data)
        m.run(2)  # compilation, factorisation
        print(f"{kind}: built and 2 steps in {time.process_time() - c0:.1f} s CPU: "
              f"{m.wet} wet particles, {m.points} pressure points, {m.fluid_particles} fluid "
              f"+ {m.boundary_particles} boundary particles, {m.cells} cells, {m.dofs} dofs; "
              f"binding and initial transfer {m.setup_transfer:.3f} s "
              f"({m.setup_transfer / m.wet * 1e6:.0f} µs per wet particle), static state "
              f"{m.setup_structure:.3f} s", flush=True)  # fmt: skip
    rows = []
    for r in range(a.rounds):
        for kind in ("flat", "curved", "curved", "flat"):
            res = models[kind].run(a.steps)
            rows.append({"round": r, "kind": kind, "steps": a.steps, **res})
    # µs per structure step per wet particle, per turn: {kind: {category: [...]}}
    names = (*CATEGORIES, "transfer", "total")
    for row in rows:
        row["transfer"] = sum(row[k] for k in TRANSFER)
    per = {kind: {k: [] for k in names} for kind in models}
    by_round = {kind: {k: [[] for _ in range(a.rounds)] for k in names} for kind in models}
    for row in rows:
        for k in names:
            us = row[k] / row["steps"] / models[row["kind"]].wet * 1e6
            per[row["kind"]][k].append(us)
            by_round[row["kind"]][k][row["round"]].append(us)
    ratios = {  # the median over the rounds of (curved's two turns) / (flat's two turns)
        k: statistics.median(
            sum(c) / sum(f)
            for c, f in zip(by_round["curved"][k], by_round["flat"][k], strict=True)
            if sum(f) > 0
        )
        for k in names
    }
    load1 = os.getloadavg()
    print(f"\nload {load0[0]:.2f} -> {load1[0]:.2f}; {a.rounds} rounds x (A B B A) x {a.steps} "
          "steps; µs CPU per structure step per wet particle (median over turns)")  # fmt: skip
    print(f"{'category':10s} {'flat':>9s} {'curved':>9s} {'curved/flat':>12s}")
    summary = {}
    for k in names:
        f, c = statistics.median(per["flat"][k]), statistics.median(per["curved"][k])
        summary[k] = {"flat_us": f, "curved_us": c, "ratio": ratios[k]}
        print(f"{k:10s} {f:9.3f} {c:9.3f} {ratios[k]:12.3f}")
    sub = {k: statistics.mean(w["substeps"] / w["steps"] for w in rows if w["kind"] == k)
           for k in models}  # fmt: skip
    print("fluid sub-steps per structure step: "
          + ", ".join(f"{k} {v:.2f}" for k, v in sub.items()))  # fmt: skip
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    sizes = {k: {"wet_particles": m.wet, "pressure_points": m.points,
                 "fluid_particles": m.fluid_particles,
                 "boundary_particles": m.boundary_particles, "cells": m.cells, "dofs": m.dofs,
                 "substeps_per_step": sub[k], "setup_transfer_s": m.setup_transfer,
                 "setup_structure_s": m.setup_structure} for k, m in models.items()}  # fmt: skip
    tag = f"dx{a.spacing:g}"
    (out / f"curved_wall_cost_{tag}.json").write_text(json.dumps({
        "date": time.strftime("%Y-%m-%d %H:%M:%S %Z"), "load_before": load0, "load_after": load1,
        "args": vars(a), "sizes": sizes, "us_per_step_per_wet_particle": summary,
    }, indent=1))  # fmt: skip
    with open(out / f"turns_{tag}.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {out}/curved_wall_cost_{tag}.json, {out}/turns_{tag}.csv")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
