"""Coupled validation cases built as scenes (the tests and the studies share them).

Hydrostatic water column on an elastic plate (Fourey, Hermange, Le Touzé & Oger 2017, Comput.
Phys. Commun.; also a SPHinXsys case; ``shared/reference/added_mass.md``): an aluminium strip,
span L = 1 m, t = 0.05 m, E = 67.5 GPa, ν = 0.34, ρs = 2700 kg/m³, clamped at both ends, as the
deformable bottom of a 2D tank holding H = 2 m of water.
"""

from __future__ import annotations

import copy
import math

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


#: the deformable bottom of a small cylindrical tank (scenes/cylindrical_tank_bottom.toml):
#: R, tank height, water depth, bottom thickness [m], steel E [Pa], ν, ρs [kg/m³]
BOTTOM = {"R": 1.0, "height": 1.3, "H": 1.0, "t": 0.02, "E": 2.1e11, "nu": 0.3, "rho": 7850.0}


def cylinder_bottom_scene(*args, **kwargs) -> scenes.Scene:
    """The scene of :func:`cylinder_bottom_data`."""
    return scenes.from_dict(cylinder_bottom_data(*args, **kwargs))


def cylinder_bottom_data(
    spacing: float = 0.125,
    duration: float = 0.1,
    *,
    rim: str = "clamped",
    elements: int = 256,
    grading: float = 1.0,
    time_step: float = 1e-3,
    initial_state: str = "hydrostatic",
) -> dict:
    """The scene data of the cylindrical tank of :data:`BOTTOM` with its bottom deformable (a
    steel disc held at its rim by ``rim``, the side wall rigid), water H = 1 m deep, R/dx = 8
    by default; a probe "w" of the centre's deflection."""
    c = BOTTOM
    return {
        "scene": {"name": "cylindrical_tank_bottom", "dimension": 3, "duration": duration},
        "tank": {"shape": "cylinder", "radius": c["R"], "height": c["height"],
                 "fill_depth": c["H"]},
        "fluid": {"density": RHO_W, "gravity": G,
                  "numerics": {"spacing": spacing, "kernel": "wendland"}},
        "wall": [{"side": "bottom", "thickness": c["t"], "elements": elements, "grading": grading,
                  "material": {"E": c["E"], "nu": c["nu"], "density": c["rho"]},
                  "supports": {"rim": rim}}],
        "structure": {"numerics": {"analysis": "dynamic", "time_step": time_step}},
        "coupling": {"initial_state": initial_state},
        "probe": [{"name": "w", "kind": "displacement", "shell": "bottom",
                   "position": [0.0, 0.0, -c["t"] / 2], "component": "z"}],
        "output": {"interval": 10.0},
    }  # fmt: skip


def circular_plate_reference(q: float, rim: str = "clamped") -> float:
    """Centre deflection [m] of the :data:`BOTTOM` disc (radius a = R) under the uniform
    pressure q [Pa]: Kirchhoff's q a⁴/(64 D) clamped, q a⁴ (5 + ν)/(64 D (1 + ν)) simply
    supported (Timoshenko & Woinowsky-Krieger 1959, Theory of Plates and Shells, §15),
    D = E t³/(12(1 − ν²)), plus Mindlin's shear deflection q a²/(4 κ G t), κ = 5/6, the same
    for both supports (the exact Reissner–Mindlin solutions of the axisymmetric plate: Wang,
    Reddy & Lee 2000, Shear Deformable Beams and Plates, ch. 5 — w^M = w^K + (ℳ^K(0) −
    ℳ^K(a))/(κ G t), the moment sum ℳ^K falling by q a²/4 from the centre to the rim)."""
    c = BOTTOM
    a, t, nu = c["R"], c["t"], c["nu"]
    D = c["E"] * t**3 / (12 * (1 - nu**2))
    kirchhoff = q * a**4 / (64 * D) * (1.0 if rim == "clamped" else (5 + nu) / (1 + nu))
    return kirchhoff + q * a**2 / (4 * 5 / 6 * c["E"] / (2 * (1 + nu)) * t)


def cylinder_joined_data(
    spacing: float = 0.125,
    duration: float = 0.1,
    *,
    ring: str = "soft_simply_supported",
    bottom_elements: int = 256,
    wall_elements: int = 512,
    time_step: float = 1e-3,
) -> dict:
    """:func:`cylinder_bottom_data` with the side wall deformable too, of the bottom's steel
    and thickness, clamped nowhere: the two are one folded shell held at their junction ring
    by ``ring`` (the bottom's rim and the wall's bottom edge), the wall free at its top."""
    data = cylinder_bottom_data(
        spacing, duration, rim=ring, elements=bottom_elements, time_step=time_step
    )
    wall = {**copy.deepcopy(data["wall"][0]), "side": "wall", "elements": wall_elements,
            "supports": {"bottom": ring, "top": "free"}}  # fmt: skip
    data["wall"].append(wall)
    data["scene"]["name"] = "cylindrical_tank_joined"
    return data


def joined_tank_reference(q: float, head: float, ring: str) -> float:
    """Centre deflection [m] of the bottom of the :data:`BOTTOM` tank whose side wall and
    bottom are one shell, of mid-surface radius a = R + t/2, held at their ring (u = 0) and
    tied there: the bottom under the uniform pressure q [Pa], the wall under ρ g (head − z)
    from its base (``head`` [m] of water above the base of the mid-surface).

    Clamped ring: the clamped plate, as :func:`circular_plate_reference` at radius a. Pinned
    ring (``soft_simply_supported``): the corner turns by one angle and carries a moment X
    (the force method of Timoshenko & Woinowsky-Krieger 1959, ch. 15, for a tank's wall on its
    bottom plate). The simply supported plate alone turns its rim by s0 = −q a³/(8 D (1 + ν))
    (w downward), and X adds X a/(D (1 + ν)) (§15, uniform edge moment); the wall, a long
    cylinder pinned at its base under the hydrostatic pressure, turns its base by
    θ0 = γ a² (β head − 1)/(E t) (outward as z rises), and X takes X/(2 β D) off it (the
    symmetric edge solutions there: w = w_m − w_m(0) e^(−βz) cos βz with
    w_m = γ a² (head − z)/(E t), and X/(2 β² D) e^(−βz) sin βz; β⁴ = 3(1 − ν²)/(a t)²). The
    corner is rigid, θ0 − X/(2βD) = s0 + X a/(D(1 + ν)); the centre deflection is the simply
    supported plate's less X a²/(2 D (1 + ν)), plus Mindlin's shear term q a²/(4 κ G t).
    Neglected: the shear strain of both at the ring and the pressure's change over the wall's
    lowest t/2 (O(t/a): 0.2 % measured at t/a = 0.02)."""
    c = BOTTOM
    t, nu, E = c["t"], c["nu"], c["E"]
    a = c["R"] + t / 2
    D = E * t**3 / (12 * (1 - nu**2))
    shear = q * a**2 / (4 * 5 / 6 * E / (2 * (1 + nu)) * t)
    if ring == "clamped":
        return q * a**4 / (64 * D) + shear
    beta = (3 * (1 - nu**2)) ** 0.25 / math.sqrt(a * t)
    theta0 = RHO_W * G * a**2 / (E * t) * (beta * head - 1)
    s0 = -q * a**3 / (8 * D * (1 + nu))
    X = (theta0 - s0) / (1 / (2 * beta * D) + a / (D * (1 + nu)))
    return q * a**4 * (5 + nu) / (64 * D * (1 + nu)) - X * a**2 / (2 * D * (1 + nu)) + shear
