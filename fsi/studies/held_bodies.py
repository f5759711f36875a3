"""Bodies held in still water: the liquid's net force on them against Archimedes', with
the liquid packed against them before the run (`fsi.fluid.packing`) and without.

A body wholly in liquid at rest takes the buoyancy ρ g V upwards and no horizontal force
(Archimedes). The liquid starts on a Cartesian lattice clipped half a spacing Δ from every
solid; against a curved face the clipped lattice is a staircase, and the gaps it leaves are held
by the dynamic boundary, whose particles are then compressed. Three bodies, each held rigid
in the middle of a box 0.3 × 0.3 m filled 0.2 m deep:

- ``sphere``: radius 0.05 m about (0.15, 0.15, 0.10), a closed triangle surface (the
  icosahedron subdivided four times, 5120 triangles, written as STL), a `[[obstacle]]` of kind
  "mesh"; V the volume the triangles enclose (0.2 % under (4/3) π R³);
- ``column``: an upright cylinder of radius 0.05 m and height 0.1 m about the same centre,
  kind "cylinder" (its mantle is curved, its end faces lie along the lattice);
- ``shelf``: a plate 0.15 m long along x, 0.06 m wide and 0.02 m thick about the same centre,
  tilted by 30° about its length (normal (0, −sin 30°, cos 30°)), kind "plate": flat faces
  turned off the lattice, 2Δ apart at Δ = 10 mm.

The liquid takes the Wendland kernel of the shipped 3D scenes: under the cubic spline (the
schema's default) the still box leaves its lattice of itself after about 0.25 s at Δ = 10 mm
(its rms speed from 0.0025 to 0.021 √(g d) between 0.2 and 0.3 s, fastest within 2h of the
floor; under Wendland 0.0003 at 0.3 s), and the mean would be taken over that rearrangement.
The force is that of the liquid on the body's particles (`FluidSolver.wall_force`), sampled
every 5 ms and averaged over 0.1–0.4 s (the start's pressure waves gone). The rms speed of the
liquid over the first 20 ms, in √(g d), measures how near to rest the packing starts it; the
tank alone (``none``) is the reference of both.

``fsi study held_bodies [--spacings DX,...] [--bodies ...] [--out DIR]`` (default 10 mm, both
bodies, packed and not, and the tank alone; ``--quick``: the sphere, packed, 0.25 s) prints one
line a run and writes ``DIR/held_bodies.json``, adding to the rows there.
"""

from __future__ import annotations

import json
import math
import tempfile
import time
from pathlib import Path

import meshio
import numpy as np

import fsi.scene as scenes
from fsi.fluid.equations import FLUID
from fsi.fluid.geometry import check_surface

BODIES = ("none", "sphere", "column", "shelf")
LENGTH, DEPTH, RADIUS = 0.3, 0.2, 0.05
CENTRE = (0.15, 0.15, 0.10)
#: the shelf's (length, width, thickness) [m] and its tilt about its length [deg]
SHELF, TILT = (0.15, 0.06, 0.02), 30.0
DURATION, SAMPLE, MEAN_FROM = 0.4, 0.005, 0.1


def icosphere(radius: float, levels: int) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, outward triangles) of the icosahedron's faces split in four ``levels``
    times, the new vertices pushed out to the sphere."""
    t = 0.5 * (1.0 + math.sqrt(5.0))
    v = [np.array(p, dtype=float) for p in (
        (-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
        (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1))]  # fmt: skip
    v = [p / np.linalg.norm(p) for p in v]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]  # fmt: skip
    for _ in range(levels):
        middle: dict = {}  # edge (a, b) -> its midpoint's vertex
        split = []
        for a, b, c in faces:
            m = []
            for p, q in ((a, b), (b, c), (c, a)):
                key = (min(p, q), max(p, q))
                if key not in middle:
                    w = v[p] + v[q]
                    v.append(w / np.linalg.norm(w))
                    middle[key] = len(v) - 1
                m.append(middle[key])
            ab, bc, ca = m
            split += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = split
    return radius * np.array(v), np.array(faces)


def obstacle(body: str, workdir: Path) -> tuple[list, float]:
    """([[obstacle]] tables, V [m³]) of a body (module docstring)."""
    if body == "none":
        return [], 0.0
    if body == "sphere":
        v, f = icosphere(RADIUS, 4)
        v = v + np.array(CENTRE)
        path = workdir / "sphere.stl"
        meshio.write(str(path), meshio.Mesh(v, [("triangle", f)]))
        return [{"kind": "mesh", "mesh_file": str(path)}], check_surface(v, f).volume()
    if body == "shelf":
        a = math.radians(TILT)
        ob = {"kind": "plate", "centre": list(CENTRE), "size": [*SHELF[:2], 0.0],
              "normal": [0.0, -math.sin(a), math.cos(a)], "thickness": SHELF[2]}  # fmt: skip
        return [ob], math.prod(SHELF)
    height = 2.0 * RADIUS
    ob = {"kind": "cylinder", "centre": list(CENTRE), "radius": RADIUS, "height": height}
    return [ob], math.pi * RADIUS**2 * height


def scene(body: str, spacing: float, packed: bool, workdir: Path, duration: float = DURATION):
    """(scene, V [m³]) of a body held in the box (module docstring)."""
    obstacles, volume = obstacle(body, workdir)
    sc = scenes.from_dict({
        "scene": {"name": f"held_{body}", "dimension": 3, "duration": duration},
        "tank": {"length": LENGTH, "width": LENGTH, "height": 0.3, "fill_depth": DEPTH},
        "fluid": {"density": 1000.0, "numerics": {"spacing": spacing, "kernel": "wendland",
                                                  "packing": packed}},
        **({"obstacle": obstacles} if obstacles else {}),
    })  # fmt: skip
    return sc, volume


class HeldState:
    """The liquid's force on the particles ``ids`` (x, y, z) [N] and its rms speed [m/s], a
    quantity to record."""

    def __init__(self, ids):
        self.ids = ids

    def __call__(self, model) -> list:
        fl = model.fluid
        v = fl.vel[fl.kind == FLUID]
        rms = float(np.sqrt(np.mean(np.sum(v * v, axis=1))))
        return [*map(float, fl.wall_force(self.ids)), rms]


def run_case(body: str, spacing: float, packed: bool, workdir: Path, duration: float = DURATION):
    """The run's figures (module docstring) and its histories."""
    from fsi.driver import FluidModel, drive
    from fsi.observers import Recorder

    sc, volume = scene(body, spacing, packed, workdir, duration)
    start, cpu = time.perf_counter(), time.process_time()
    model = FluidModel(sc)
    setup = time.perf_counter() - start
    fl, rho, g = model.fluid, sc.fluid.density, sc.fluid.gravity
    held = body != "none"
    weight = rho * g * (volume if held else LENGTH * LENGTH * DEPTH)
    marks = tuple(k * SAMPLE for k in range(1, round(duration / SAMPLE) + 1))
    ids = fl.wall_particles("obstacle" if held else "bottom")
    rec = Recorder("held", HeldState(ids), every=0, at=marks)
    drive(model, sc, None, observers=[rec])
    t, v = np.asarray(rec.t), np.asarray(rec.values)
    f, rms = v[:, :3], v[:, 3] / math.sqrt(g * DEPTH)
    late = t >= MEAN_FROM - 1e-9
    # a body's buoyancy is upwards; the tank's floor carries the liquid's weight downwards
    vertical = f[late, 2] / (weight if held else -weight) - 1.0
    return {
        "body": body, "spacing_m": spacing, "packed": packed, "particles": int(len(fl.pos)),
        "moved": int(fl.n_packed), "volume_m3": volume, "reference_N": weight,
        "vertical_error_mean": float(vertical.mean()), "vertical_error_min": float(vertical.min()),
        "vertical_error_max": float(vertical.max()),
        "horizontal_mean": float(np.hypot(f[late, 0], f[late, 1]).mean() / weight),
        "rms_speed_20ms": float(rms[t <= 0.02 + 1e-9].max()),
        "rms_speed_late": float(rms[t >= t[-1] - 0.1 + 1e-9].mean()),
        "setup_s": setup, "cpu_s": time.process_time() - cpu, "times_s": t.tolist(),
        "force_N": f.tolist(), "rms_speed": rms.tolist(),
    }  # fmt: skip


def line(row: dict) -> str:
    """The printed line of a run's figures."""
    return (f"{row['body']:7s} dx = {row['spacing_m'] * 1e3:4.1f} mm "
            f"{'packed  ' if row['packed'] else 'unpacked'}"
            f" vertical {row['vertical_error_mean']:+.2%} "
            f"({row['vertical_error_min']:+.1%} … {row['vertical_error_max']:+.1%})"
            f" of {row['reference_N']:.3f} N, horizontal {row['horizontal_mean']:.2%};"
            f" rms speed {row['rms_speed_20ms']:.4f} (20 ms), "
            f"{row['rms_speed_late']:.4f} (last 0.1 s) √(g d); {row['particles']} "
            f"particles, {row['moved']} moved, set-up {row['setup_s']:.1f} s, "
            f"{row['cpu_s']:.0f} s CPU")  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    from fsi.io.atomic import write_json
    from fsi.studies.common import study_parser

    ap = study_parser(__name__, "the sphere, packed, over 0.25 s")
    ap.add_argument("--spacings", default="0.01", help="comma-separated [m]")
    ap.add_argument("--bodies", default=",".join(BODIES), help=f"comma-separated of {BODIES}")
    args = ap.parse_args(argv)
    bodies, duration = args.bodies.split(","), DURATION
    if args.quick:
        bodies, duration = ["sphere"], 0.25
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "held_bodies.json"
    rows = json.loads(path.read_text()) if path.exists() else []
    liquids = (True,) if args.quick else (False, True)  # packed or not; the tank alone: not
    runs = [(dx, body, packed) for dx in map(float, args.spacings.split(",")) for body in bodies
            for packed in ((False,) if body == "none" else liquids)]  # fmt: skip
    with tempfile.TemporaryDirectory(prefix="held_bodies_") as work:  # the sphere's STL
        for dx, body, packed in runs:
            row = run_case(body, dx, packed, Path(work), duration)
            key = (body, dx, packed)
            rows = [r for r in rows if (r["body"], r["spacing_m"], r["packed"]) != key] + [row]
            write_json(path, rows)
            print(line(row), flush=True)
    return 0
