"""Coupled validation cases built as scenes (the tests and the studies share them).

Hydrostatic water column on an elastic plate (Fourey, Hermange, Le Touzé & Oger 2017, Comput.
Phys. Commun.; also a SPHinXsys case; ``shared/reference/added_mass.md``): an aluminium strip,
span L = 1 m, t = 0.05 m, E = 67.5 GPa, ν = 0.34, ρs = 2700 kg/m³, clamped at both ends, as the
deformable bottom of a 2D tank holding H = 2 m of water.
"""

from __future__ import annotations

import fsi.scene as scenes

RHO_W, G = 1000.0, 9.81
PLATE = {"L": 1.0, "t": 0.05, "E": 67.5e9, "nu": 0.34, "rho": 2700.0, "H": 2.0}


def fourey_scene(
    spacing: float = 0.05,
    duration: float = 0.3,
    *,
    plate_density: float = PLATE["rho"],
    time_step: float = 5e-4,
    scheme: str = "staggered",
    initial_state: str = "hydrostatic",
) -> scenes.Scene:
    """The plate as the bottom wall (mid-line t/2 below the tank floor), a mid-span probe;
    ``initial_state`` "undeformed" releases the flat plate under the water column."""
    p = PLATE
    return scenes.from_dict(
        {
            "scene": {"name": "fourey", "dimension": 2, "duration": duration},
            "tank": {"length": p["L"], "height": p["H"] + 0.3, "fill_depth": p["H"]},
            "fluid": {"density": RHO_W, "gravity": G,
                      "numerics": {"spacing": spacing, "kernel": "wendland"}},
            "wall": [{"side": "bottom", "thickness": p["t"], "elements": 20,
                      "material": {"E": p["E"], "nu": p["nu"], "density": plate_density},
                      "supports": {"left": "clamped", "right": "clamped"}}],
            "structure": {"numerics": {"analysis": "dynamic", "time_step": time_step}},
            "coupling": {"scheme": scheme, "initial_state": initial_state},
            "probe": [{"name": "w", "kind": "displacement", "shell": "bottom",
                       "position": [p["L"] / 2, 0.0, -p["t"] / 2], "component": "z"}],
            "output": {"interval": 10.0},
        }
    )  # fmt: skip


def fourey_reference(plate_density: float = PLATE["rho"]) -> tuple[float, float]:
    """Mid-span deflection [m] of the clamped–clamped strip under q = ρ g H + ρs g t, plane
    strain D = E t³/(12(1 − ν²)): Euler–Bernoulli q L⁴/(384 D) (6.86e-5 m, the value usually
    quoted) and Timoshenko, adding the shear term q L²/(8 k G t), k = 5/6 — the beam of 2D
    scenes is a Timoshenko beam, so the second is the model's exact answer."""
    p = PLATE
    q = RHO_W * G * p["H"] + plate_density * G * p["t"]
    D = p["E"] * p["t"] ** 3 / (12 * (1 - p["nu"] ** 2))
    w_eb = q * p["L"] ** 4 / (384 * D)
    shear = q * p["L"] ** 2 / (8 * 5 / 6 * p["E"] / (2 * (1 + p["nu"])) * p["t"])
    return w_eb, w_eb + shear


#: the `cylinder_tank` study's steel tank (fsi.studies.cylinder_tank): R, wall height, water
#: depth, wall thickness [m], steel E [Pa], ν, ρs [kg/m³]
CYLINDER = {"R": 5.0, "height": 10.0, "H": 8.0, "t": 0.01, "E": 2.1e11, "nu": 0.3, "rho": 7850.0}


def cylinder_tank_scene(*args, **kwargs) -> scenes.Scene:
    """The scene of :func:`cylinder_tank_data`."""
    return scenes.from_dict(cylinder_tank_data(*args, **kwargs))


def cylinder_tank_data(
    spacing: float = 5.0 / 6.0,
    duration: float = 0.05,
    *,
    elements: int = 512,
    grading: float = 1.0,
    time_step: float = 2e-4,
    scheme: str = "staggered",
    initial_state: str = "hydrostatic",
    load: str = "pressure",
    newmark_gamma: float | None = None,
    sound_speed: float | None = None,
    excitation: dict | None = None,
) -> dict:
    """The scene data of the cylindrical steel tank with its side wall deformable (clamped at
    the base, free at the top, the bottom rigid), water H = 8 m deep; ``spacing`` R/6 by
    default; ``load`` the scene's coupling.load; ``newmark_gamma`` γ with β = (γ + ½)²/4
    (None: the coupled default)."""
    c = CYLINDER
    numerics = {"spacing": spacing, "kernel": "wendland"}
    if sound_speed is not None:
        numerics["sound_speed"] = sound_speed
    data = {
        "scene": {"name": "cylinder_flexible", "dimension": 3, "duration": duration},
        "tank": {"shape": "cylinder", "radius": c["R"], "height": c["height"],
                 "fill_depth": c["H"]},
        "fluid": {"density": RHO_W, "gravity": G, "numerics": numerics},
        "wall": [{"side": "wall", "thickness": c["t"], "elements": elements, "grading": grading,
                  "material": {"E": c["E"], "nu": c["nu"], "density": c["rho"]},
                  "supports": {"bottom": "clamped", "top": "free"}}],
        "structure": {"numerics": {"analysis": "dynamic", "time_step": time_step}},
        "coupling": {"scheme": scheme, "initial_state": initial_state, "load": load},
        "output": {"interval": 10.0},
    }  # fmt: skip
    if newmark_gamma is not None:
        data["structure"]["numerics"].update(
            newmark_gamma=newmark_gamma, newmark_beta=(newmark_gamma + 0.5) ** 2 / 4
        )
    if excitation is not None:
        data["excitation"] = excitation
    return data
