"""The hard simple support of a curved edge (the twist penalty of
`fsi.structure.shell.ShellModel.twist_form`) on the simply supported circular plate: mesh
refinement against the references, the twist left at the rim, and the penalty's β.

The plate: the bottom disc's O-grid (`fsi.structure.meshing.disc`, Q2, 'reduced' element),
a = 1 m, steel, t = a/50 and a/100, under q₁ (r/a) cos φ (the load of a tank bottom under a
lateral acceleration) and under uniform q, against `fsi.structure.analytic`'s
`circular_ss_linear_load` (Timoshenko & Woinowsky-Krieger §20, plus a shear term) and
`circular_ss_uniform` (§15, Mindlin). Printed per case: w / w_ref − 1 at r = a/4, a/2, 3a/4
(φ = 0), the largest |θ·n_e| at the rim nodes over max |θ|, the dofs and the CPU time of the
build and solve; then the β sweep at 256 cells (a/t = 50, linear load), the deflection
against the reference and against the β = 1e8 one. Written to --out/hard_rim.json.

    python benchmarks/hard_rim.py [--out benchmarks/results/hard_rim]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import ufl

from fsi.structure import analytic, meshing
from fsi.structure.shell import ShellModel

E, NU, RHO, A, Q1 = 210e9, 0.3, 7800.0, 1.0, 1.0e3
RADII = np.array([0.25, 0.5, 0.75]) * A
SUPPORTS = ("simply_supported", "soft_simply_supported")


def case(elements: int, t: float, rim: str, load: str) -> dict:
    t0 = time.process_time()
    n_circ, n_radial = meshing.disc_counts(elements)
    m = ShellModel(meshing.disc(A, n_circ, n_radial), E, NU, RHO, t, supports={"rim": rim})
    x = ufl.SpatialCoordinate(m.mesh)
    q = Q1 * x[0] / A if load == "linear" else Q1 + 0 * x[0]
    w = m.solve_static(m.traction_form(ufl.as_vector([0, 0, q])))
    uz = m.deflection(w, np.c_[RADII, 0 * RADII, 0 * RADII])[:, 2]
    if load == "linear":
        ref = analytic.circular_ss_linear_load(E, NU, t, A, Q1, RADII)
    else:
        ref = analytic.circular_ss_uniform(E, NU, t, A, Q1, RADII)
    n = m.edge_normal_field("rim").x.array.reshape(-1, 3)
    _, dmap = m.V.sub(1).collapse()
    th = w.x.array[np.asarray(dmap)].reshape(-1, 3)
    on = np.linalg.norm(n, axis=1) > 0.5
    twist = np.abs(np.sum(th[on] * n[on], axis=1)).max() / np.abs(th).max()
    return {
        "elements": elements,
        "a_over_t": round(A / t),
        "rim": rim,
        "load": load,
        "error": (uz / ref - 1).tolist(),
        "w": uz.tolist(),
        "twist": float(twist),
        "dofs": m.num_dofs(),
        "cpu_s": time.process_time() - t0,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results/hard_rim"))
    args = ap.parse_args()
    rows = []
    print("a/t  load     rim    cells  dofs   w/w_ref - 1 at a/4, a/2, 3a/4      twist   cpu s")
    for a_t in (50, 100):
        for load in ("linear", "uniform"):
            for el in (64, 256, 1024):
                for rim in SUPPORTS:
                    r = case(el, A / a_t, rim, load)
                    rows.append(r)
                    err = " ".join(f"{e:+.2e}" for e in r["error"])
                    print(f"{a_t:3d}  {load:7s}  {rim[:4]}  {el:5d}  {r['dofs']:5d}  {err}"
                          f"  {r['twist']:.1e}  {r['cpu_s']:.1f}", flush=True)  # fmt: skip
    sweep = []
    print("\nβ sweep (a/t = 50, linear load, 256 cells): w/w_ref - 1, and w/w(β = 1e8) - 1")
    for beta in (1e2, 1e3, 1e4, 1e5, 1e6, 1e8):
        ShellModel.TWIST_PENALTY = beta
        sweep.append({"beta": beta, **case(256, A / 50, "simply_supported", "linear")})
    ShellModel.TWIST_PENALTY = 1.0e4
    w_inf = np.array(sweep[-1]["w"])
    for s in sweep:
        s["change_to_1e8"] = (np.array(s["w"]) / w_inf - 1).tolist()
        err = " ".join(f"{e:+.2e}" for e in s["error"])
        chg = np.abs(s["change_to_1e8"]).max()
        print(f"  β = {s['beta']:.0e}: {err}   |Δw| to β = 1e8 {chg:.1e}   twist {s['twist']:.1e}")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "hard_rim.json").write_text(json.dumps({"cases": rows, "beta": sweep}, indent=1))
    print(f"written to {args.out / 'hard_rim.json'}")


if __name__ == "__main__":
    main()
