# # Free sloshing in a rigid tank: the first mode against linear theory
#
# **Problem.** Water of depth H = 0.3 m in a rigid tank L = 0.8 m long (2D, the x–z plane) is
# released at rest with its surface in the shape of the first sloshing mode,
# η(x, 0) = H + A cos(π x / L), A = 2 mm. The liquid then oscillates freely.
#
# **Model.** Weakly-compressible SPH (`fsi.fluid`): continuity (5), momentum (4) with the
# water's laminar viscosity (Lo & Shao 2002), the Tait equation (6) with c0 = 10 √(g H), δ-SPH
# density diffusion (δ = 0.1), dynamic boundary particles, predictor–corrector time stepping
# with Δt = 0.3 min(Δt_f, Δt_cv) (12); Wendland C2 kernel with h = 3 dx. These are the
# numerics `fsi.fluid.cases.LINEAR_SLOSHING`, chosen because at the scene default h = 1.5
# dx (or 2 dx) the wall particles' lattice acts as a spring on the liquid sliding along the
# walls (`fsi study wall_lattice`) and the tank sloshes 1.3-1.7 % fast at this spacing.
#
# **Reference.** Linear potential theory (Lamb 1932, §257): ω1² = g k tanh(k H), k = π / L,
# so f1 = 0.898 Hz and T1 = 1.113 s.
#
# **Claim checked at the end.** The period of the first mode, read as the modal amplitude
# η1 = (2/L) Σ V_b cos(π x_b / L) of the particles (`fsi.fluid.oscillation`), is within 0.5 %
# of T1, and the wave gauge at the right wall reads the 2 mm mode within a factor 1.5
# (`--quick`: the same spacing over 2.2 periods instead of 3.1; this quick run is the suite's
# check of it).

# +
import argparse
import os
import time

from fsi.fluid.cases import LINEAR_SLOSHING, fit_period
from fsi.fluid.linear_theory import sloshing_frequency
from fsi.fluid.oscillation import fit_damped_oscillation, modal_amplitude
from fsi.fluid.solver import FluidSolver
from fsi.scene.cases import sloshing_scene

ap = argparse.ArgumentParser(description=__doc__)
ap.add_argument("--quick", action="store_true", default=os.environ.get("FSI_QUICK") == "1")
args, _ = ap.parse_known_args()
# -

# The linear-theory frequency ω1 / 2π (`fsi.fluid.linear_theory`, the formula above).

L, H, g, A = 0.8, 0.3, 9.81, 0.002
f1 = sloshing_frequency(L, H, g)
print(f"linear theory: f1 = {f1:.4f} Hz, T1 = {1 / f1:.4f} s")

# The scene (the same dataclasses a TOML file gives), then the time loop: the modal amplitude
# and the gauge at x = L are sampled every 10 steps.

dx = 0.01
duration = 2.5 if args.quick else 3.5
scene = sloshing_scene(spacing=dx, duration=duration, amplitude=A, **LINEAR_SLOSHING)
t0 = time.perf_counter()
solver = FluidSolver(scene)
ts, eta, mode = [], [], []
while solver.time < duration:
    solver.step()
    if solver.n_steps % 10 == 0:
        ts.append(solver.time)
        eta.append(solver.probe_values()["eta_right"])
        mode.append(modal_amplitude(solver.pos, solver.mass, solver.rho, solver.kind == 0, L))
wall = time.perf_counter() - t0
print(f"{solver.n_fluid} fluid + {solver.n_boundary} boundary particles, {solver.n_steps} steps,"
      f" {wall:.1f} s")  # fmt: skip

# The period is fitted to the modal amplitude (a decaying cosine on a slowly drifting mean
# level) and compared; the gauge's amplitude is fitted the same way.

period = fit_damped_oscillation(ts, mode, f1)["period"]
_, amplitude = fit_period(ts, eta, f1)
error = period * f1 - 1
print(f"SPH: period {period:.4f} s (error {error:+.2%}), gauge amplitude {1e3 * amplitude:.2f} mm")
limit = 0.005
assert abs(error) < limit, f"sloshing period off by {error:+.2%} (limit {limit:.1%})"
assert 1e-3 < amplitude < 3e-3, f"gauge amplitude {amplitude * 1e3:.2f} mm for a 2 mm mode"
print("claim holds: the first-mode period and amplitude match linear theory")
