"""The 2D degeneration: Timoshenko beam wall in the x–z plane (unit-width strip).

References (computed here): a cantilever wall of height L clamped at z = 0, free at z = L,
under the hydrostatic pressure q(z) = ρ g (H - z) for z < H (zero above). Per unit width,
D = E t³/(12(1-ν²)), shear stiffness S = k_s G t. At z = H (Euler–Bernoulli part from the
tabulated triangular-load cantilever, e.g. Roark's Formulas, Table 8.1 case 2e):
w_H = q0 H⁴/(30 D), slope θ_H = q0 H³/(24 D); above H the wall is straight:
w(L) = w_H + θ_H (L - H) + q0 H²/(6 S) (shear part ∫V/S). First cantilever frequency
f_1 = 1.8751² /(2π L²) √(D/(ρ t)) (Euler–Bernoulli; t/L small).
"""

import numpy as np
import pytest

from fsi.structure import loads, meshing
from fsi.structure.beam import BeamModel
from fsi.structure.modal import natural_modes

E, NU, RHO, T = 5.0e9, 0.3, 7860.0, 0.11034
L, H, RHO_W, G_ACC = 8.0, 4.0, 1000.0, 9.81


def wall_beam(n=16, element="reduced"):
    sm = meshing.line((5.0, 0, 0), (5.0, 0, L), n, ("bottom", "top"), normal=(-1.0, 0, 0))
    supports = {"bottom": "clamped", "top": "free"}
    return BeamModel(sm, E, NU, RHO, T, element=element, supports=supports)


@pytest.mark.parametrize("element", ["reduced", "mitc"])  # on a beam mitc is the reduced rule
def test_cantilever_wall_hydrostatic(element):
    m = wall_beam(element=element)
    p = loads.hydrostatic_pressure(m, RHO_W, G_ACC, H, "z")
    w = m.solve_static(loads.pressure_form(m, p))
    D = E * T**3 / (12 * (1 - NU**2))
    S = 5 / 6 * E / 2 / (1 + NU) * T
    q0 = RHO_W * G_ACC * H
    ref = q0 * H**4 / (30 * D) + q0 * H**3 / (24 * D) * (L - H) + q0 * H**2 / (6 * S)
    top = m.deflection(w, [[5.0, 0, L]])[0]
    print(f"top u_x = {top[0]:.6e} m, reference {ref:.6e} m, err {top[0] / ref - 1:+.3%}")
    # Outward (+x for the x+ wall). 16 P2 elements: the measured discretisation error is 4e-6,
    # so 1e-4 still catches a lost shear term (q0 H²/(6S) is 5e-4 of the total).
    assert abs(top[0] / ref - 1) < 1e-4
    assert abs(top[2]) < 1e-9 * abs(top[0]) + 1e-12


def test_cantilever_first_frequency():
    m = wall_beam()
    D = E * T**3 / (12 * (1 - NU**2))
    f1 = 1.875104**2 / (2 * np.pi * L**2) * np.sqrt(D / (RHO * T))
    freqs, _ = natural_modes(m, 2)
    print(f"f1 = {freqs[0]:.5f} Hz, Euler-Bernoulli {f1:.5f} Hz, err {freqs[0] / f1 - 1:+.3%}")
    assert abs(freqs[0] / f1 - 1) < 0.01


def test_unknown_support_condition_is_refused():
    sm = meshing.line((0, 0, 0), (1, 0, 0), 2, ("x0", "x1"), normal=(0, 0, 1))
    with pytest.raises(ValueError, match="condition"):
        BeamModel(sm, E, NU, RHO, T, supports={"x0": "clampd"})


def test_2d_scene_runs_beam_wall(tmp_path):
    """A 2D scene with a deformable wall: ShellSolver builds a beam with the hydrostatic load."""
    import fsi.scene as scenes
    from fsi.structure.solver import ShellSolver

    scene = scenes.from_dict(
        {
            "scene": {"name": "tank2d", "dimension": 2, "duration": 0.1},
            "tank": {"length": 5.0, "height": L, "fill_depth": H},
            "fluid": {"numerics": {"spacing": 0.2}},
            "wall": [
                {
                    "side": "x+",
                    "thickness": T,
                    "elements": 16,
                    "material": {"E": E, "nu": NU, "density": RHO},
                    "supports": {"bottom": "clamped", "top": "free"},
                }
            ],
            "probe": [
                {
                    "name": "top",
                    "kind": "displacement",
                    "shell": "x+",
                    "position": [5, 0, L],
                    "component": "x",
                },
            ],
        }
    )
    solver = ShellSolver(scene, fake_fluid=True)

    class Out:
        shell_dir = tmp_path
        rows = []

        def probe_row(self, t, values):
            self.rows.append((t, values))

    out = Out()
    summary = solver.run(out)
    D = E * T**3 / (12 * (1 - NU**2))
    S = 5 / 6 * E / 2 / (1 + NU) * T
    q0 = RHO_W * G_ACC * H
    ref = q0 * H**4 / (30 * D) + q0 * H**3 / (24 * D) * (L - H) + q0 * H**2 / (6 * S)
    assert abs(out.rows[0][1]["top"] / ref - 1) < 1e-4  # as in test_cantilever_wall_hydrostatic
    assert summary["dofs"] == 3 * (2 * 16 + 1)
    assert (tmp_path / "x+.xdmf").exists()


def test_2d_scene_shell_is_a_simply_supported_beam():
    """A [[shell]] in a 2D scene is a beam along x: midspan w = 5qL⁴/(384D) + qL²/(8S)."""
    import fsi.scene as scenes
    from fsi.structure.solver import ShellSolver

    lx, q = 2.0, 1.0e3
    scene = scenes.from_dict(
        {
            "scene": {"name": "beam", "dimension": 2},
            "shell": [
                {
                    "lx": lx,
                    "thickness": T,
                    "nx": 8,
                    "cell": "quadrilateral",
                    "material": {"E": E, "nu": NU, "density": RHO},
                }
            ],
            "load": [{"kind": "uniform", "pressure": q}],
            "probe": [{"name": "mid", "kind": "displacement", "position": [lx / 2, 0, 0]}],
        }
    )

    class Out:
        rows = []

        def __init__(self, d):
            self.shell_dir = d

        def probe_row(self, t, values):
            self.rows.append(values)

    import tempfile

    out = Out(tempfile.mkdtemp())
    ShellSolver(scene).run(out)
    D = E * T**3 / (12 * (1 - NU**2))
    S = 5 / 6 * E / 2 / (1 + NU) * T
    ref = 5 * q * lx**4 / (384 * D) + q * lx**2 / (8 * S)
    assert abs(-out.rows[0]["mid"] / ref - 1) < 1e-6
