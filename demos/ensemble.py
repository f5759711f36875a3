# # A 3-record ensemble on the paper's tank: sloshing height across records and intensities
#
# **Problem.** The paper's rigid tank, in its 2D section (L = 0.8 m, water H = 0.3 m deep,
# 0.7 m high), is shaken along x by three ground-motion records, each at three intensities
# (scale factors 0.5, 1 and 2 of a record normalised to a peak ground acceleration of
# 1 m/s², about 0.1 g). The response asked for is the peak free-surface height above the still
# water at the right wall, A_max, which a designer compares with the freeboard: its median
# and 16/84 % values across the records at each intensity, and the fraction of records whose
# A_max exceeds a freeboard of 5 cm (an empirical fragility curve).
#
# **Records.** Three accelerograms, written here as plain CSV files (t [s], a [m/s²]) over the
# run's duration and scaled to PGA = 1 m/s²: the first seconds of El Centro 1940 N-S as shipped
# with fsi (`fsi.motion.records`, 0.02 s, its PGA of 0.319 g at 2.04 s inside the window), and
# two synthetic motions: white noise of seeds 1 and 2, band-passed to 0.4-2.5 Hz around the
# first sloshing frequency f1 = 0.898 Hz (4th-order Butterworth, zero phase, scipy.signal)
# under a smooth envelope (0.5 s cosine ramps). (Any records work the same way:
# `--grid excitation.record=a.csv,b.csv,c.csv`.)
#
# **Model.** `fsi sweep` runs the 9 cases, one run folder each, on a Dask LocalCluster of one
# single-threaded worker process per core, and gathers them (`sweep.csv`, `ensemble.csv`,
# `report.html`). The fluid is the scene default SPH (h = 1.5 dx, α = 0.01, MLS) at
# dx = 0.02 m: 600 particles of liquid, about 20 s of one core per case.
#
# **Reference.** Linear potential theory of the forced rectangular tank
# (`fsi.fluid.linear_theory`, eqs. 2 and 4): each odd mode n obeys
# η_n'' + 2ζω_n η_n' + ω_n² η_n = ω_n² S_n a(t), S_n = 4L/(g n²π²), and the wall elevation
# is η(L, t) = −Σ η_n. It is integrated exactly for the piecewise-linear record
# (`scipy.signal.lsim`, 40 odd modes), with the damping ratio ζ = 2 % that the scene's
# numerics give the first mode at this spacing (scenes/rigid_tank.toml: ζ = 2.1 % measured).
#
# **Claims checked at the end.** Every case completes; at the lowest intensity (A_max about
# a tenth of the depth) the SPH median of A_max is within 25 % of the linear median (at the
# higher ones the motion is no longer small and the crests may part from linear theory: the
# table shows by how much); the median grows with the intensity; the fraction over the
# freeboard never falls as the intensity rises. (`--quick`: two intensities, 2 s records,
# dx = 0.025 m.)

# +
import argparse
import json
import math
import os
from pathlib import Path

import numpy as np
from scipy import signal

from fsi import cli
from fsi.fluid.linear_theory import (
    frequency,
    modal_gain,
    odd_modes,
    sloshing_frequency,
    wall_elevation,
)
from fsi.io import toml_writer
from fsi.motion import records as records_io

ap = argparse.ArgumentParser(description=__doc__)
ap.add_argument("--quick", action="store_true", default=os.environ.get("FSI_QUICK") == "1")
ap.add_argument("--out", type=Path, default=Path("runs/ensemble"))
ap.add_argument("--workers", type=int, help="worker processes (default: one per core)")
args, _ = ap.parse_known_args()
# -

# The tank, the records and the intensities.

L, H, g = 0.8, 0.3, 9.81
f1 = sloshing_frequency(L, H, g)
duration = 2.0 if args.quick else 5.0
spacing = 0.025 if args.quick else 0.02
scales = [0.5, 1.0] if args.quick else [0.5, 1.0, 2.0]
freeboard = 0.05
dt = 0.01
print(f"f1 = {f1:.3f} Hz; records of {duration} s; scale factors {scales}; dx = {spacing} m")

# The three records.

args.out.mkdir(parents=True, exist_ok=True)
quake = records_io.read("fsi:elcentro_1940_ns.csv", units="g")
t_eq = quake.times
inside = t_eq <= duration + 1e-9
motions = {"elcentro_1940_ns.csv": (t_eq[inside], quake.acc[inside])}
t = np.arange(0.0, duration + dt / 2, dt)
sos = signal.butter(4, [0.4, 2.5], btype="bandpass", fs=1 / dt, output="sos")
ramp = np.clip(np.minimum(t, duration - t) / 0.5, 0.0, 1.0)
envelope = 0.5 - 0.5 * np.cos(math.pi * ramp)
for seed in (1, 2):
    noise = np.random.default_rng(seed).standard_normal(t.size)
    motions[f"noise_{seed}.csv"] = (t, signal.sosfiltfilt(sos, noise) * envelope)
records = {}
for name, (ts, a) in motions.items():
    a = a / np.abs(a).max()  # PGA = 1 m/s2
    np.savetxt(args.out / name, np.column_stack([ts, a]), delimiter=",", header="t [s], a [m/s2]")
    records[name] = (ts, a)
print(
    "records: "
    + ", ".join(f"{n} ({ts[-1]:.2f} s at {ts[1] - ts[0]:.3g} s)" for n, (ts, _) in records.items())
)

# The scene: the rigid tank in 2D with one record; the sweep replaces the record and its scale.

scene = {
    "scene": {"name": "tank_ensemble", "dimension": 2, "duration": duration},
    "tank": {"length": L, "height": 0.7, "fill_depth": H},
    "fluid": {"density": 1000.0, "viscosity": 1.0e-6, "numerics": {"spacing": spacing}},
    "excitation": {"kind": "record", "record": "elcentro_1940_ns.csv", "record_scale": 1.0},
    "probe": [
        {"name": "gauge_right", "kind": "elevation", "position": [L, 0.0, 0.0]},
        # the liquid's load on the whole tank: base shear and overturning moment (EN 1998-4 M')
        {"name": "base_shear", "kind": "force", "component": "x"},
        {"name": "overturning", "kind": "moment", "component": "y"},
    ],
    "output": {"interval": 0.5},
}
scene_file = args.out / "tank_ensemble.toml"
scene_file.write_text(toml_writer.dumps(scene))

# `fsi sweep` over the records and the scale factors (what one types at the shell, called here
# in-process), with the freeboard as a limit.

argv = ["-q", "sweep", str(scene_file), "--out", str(args.out / "sweep")]
argv += ["--grid", "excitation.record=" + ",".join(records)]
argv += ["--grid", "excitation.record_scale=" + ",".join(f"{s:g}" for s in scales)]
argv += ["--limit", f"gauge_right.A_max={freeboard}"]
argv += ["--workers", str(args.workers)] if args.workers else []
print("fsi " + " ".join(argv[1:]))
code = cli.main(argv)
assert code == 0, f"fsi sweep: exit {code}: some cases did not complete (see sweep.csv)"
stats = json.loads((args.out / "sweep" / "ensemble.json").read_text())["by_intensity"]

# The linear reference for each record and scale: the modal equations (2) integrated exactly
# for the piecewise-linear input, η(L, t) = −Σ η_n (4), A_max = max_t η(L, t).

zeta = 0.02
modes = odd_modes(40)


def linear_wall_elevation(a: np.ndarray, t: np.ndarray, zeta: float) -> np.ndarray:
    eta = np.zeros_like(t)
    for n in modes:
        wn = frequency(int(n), L, H, g)
        gain = wn * wn * float(modal_gain(n, L, g))
        _, y, _ = signal.lsim(([gain], [1.0, 2 * zeta * wn, wn * wn]), a, t)
        eta -= y
    return eta


# The integration is checked first against the closed form (3) for a harmonic input.

th = np.linspace(0.0, 3.0, 3001)
closed = wall_elevation(th, 0.5, 2 * math.pi * 0.8, L, H, g, n_modes=40, zeta=zeta)
gap = np.abs(linear_wall_elevation(0.5 * np.sin(2 * math.pi * 0.8 * th), th, zeta) - closed).max()
assert gap < 1e-3 * np.abs(closed).max(), f"modal integration off eq. (3) by {gap:.3g} m"
linear = {
    s: [linear_wall_elevation(s * a, ts, zeta).max() for ts, a in records.values()] for s in scales
}

# The table: SPH median and 16-84 % band against the linear median, and the fraction of
# records over the freeboard.

print(" scale   SPH median [16 %, 84 %] of A_max   linear median   ratio   > freeboard")
medians, fractions = [], []
for entry in stats:
    s = entry["intensity"]["excitation.record_scale"]
    st = entry["responses"]["gauge_right.A_max"]
    lin = float(np.median(linear[s]))
    medians.append(st["median"])
    fractions.append(st["exceeds"]["fraction"])
    print(f" {s:5.2f}   {st['median']:.4f} m [{st['p16']:.4f}, {st['p84']:.4f}]"
          f"        {lin:.4f} m      {st['median'] / lin:5.2f}   {fractions[-1]:.2f}")  # fmt: skip
    assert st["n"] == len(records), f"scale {s}: {st['n']} of {len(records)} records complete"
    if s == min(scales):
        err = st["median"] / lin - 1
        assert abs(err) < 0.25, f"scale {s}: SPH median {err:+.0%} from linear theory (limit 25 %)"
assert all(np.diff(medians) > 0), f"median A_max does not grow with the intensity: {medians}"
assert all(np.diff(fractions) >= 0), f"fraction over the freeboard falls: {fractions}"
# The tank's load across the records: base shear and overturning moment (per metre of width).

for entry in stats:
    r = entry["responses"]
    shear, moment = r["base_shear.peak"], r["overturning.peak"]
    print(f" scale {entry['intensity']['excitation.record_scale']:5.2f}: base shear median "
          f"{shear['median']:.1f} N/m [{shear['p16']:.1f}, {shear['p84']:.1f}], overturning "
          f"{moment['median']:.1f} N m/m [{moment['p16']:.1f}, {moment['p84']:.1f}]")  # fmt: skip
print(f"report: {args.out / 'sweep' / 'report.html'}")
print("claims hold: every case complete, the SPH median within 25 % of linear theory at the")
print("lowest intensity, the median and the fraction over the freeboard rising with intensity")
