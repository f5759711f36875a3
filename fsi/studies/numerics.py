"""The fluid numerics options shared by the sloshing studies (refinement, forced response,
resonance): a preset and per-field overrides, turned into `[fluid.numerics]` fields.

    --preset linear   `fsi.fluid.cases.LINEAR_SLOSHING` (h = 3 dx, laminar, δ-SPH: no wall spring)
    --preset scene    the scene defaults of `fsi.scene.FluidNumerics` (h = 1.5 dx, α = 0.01, MLS)
    --h-ratio, --kernel, --viscosity, --alpha, --delta, --reinit, --wall, --wall-viscosity,
    --wall-alpha, --wall-repulsion, --shifting, --integrator, --packing   replace one field of
                      the preset
    --threads         Numba threads of a run (fluid.numerics.threads)
"""

from __future__ import annotations

import argparse

from fsi.fluid.boundaries import layers_needed
from fsi.fluid.cases import LINEAR_SLOSHING


def _boolean(text: str) -> bool:
    """true/false (or yes/no, 1/0) of a flag option."""
    t = text.strip().lower()
    if t in ("true", "yes", "1"):
        return True
    if t in ("false", "no", "0"):
        return False
    raise argparse.ArgumentTypeError(f"{text!r}: must be true or false")


PRESETS = {"linear": LINEAR_SLOSHING, "scene": {"kernel": "wendland"}}

# option -> (field of [fluid.numerics], type)
_FIELDS = {
    "h_ratio": ("h_ratio", float),
    "kernel": ("kernel", str),
    "viscosity": ("viscosity", str),
    "alpha": ("alpha", float),
    "delta": ("density_diffusion", float),
    "reinit": ("reinit", str),
    "wall": ("wall", str),
    "wall_viscosity": ("wall_viscosity", float),
    "wall_alpha": ("wall_alpha", float),
    "wall_repulsion": ("wall_repulsion", float),
    "shifting": ("shifting", float),
    "integrator": ("integrator", str),
    "packing": ("packing", _boolean),
    "threads": ("threads", int),
}


def add_arguments(ap: argparse.ArgumentParser, preset: str = "linear") -> None:
    """The preset and the override options (each None: the preset's value)."""
    ap.add_argument("--preset", default=preset, choices=sorted(PRESETS),
                    help=f"fluid numerics to start from (default {preset})")  # fmt: skip
    for opt, (field, kind) in _FIELDS.items():
        ap.add_argument("--" + opt.replace("_", "-"), dest=opt, type=kind, default=None,
                        help=f"fluid.numerics.{field}")  # fmt: skip


def from_args(args: argparse.Namespace, wall: str | None = None) -> dict:
    """[fluid.numerics] fields: the preset, the overrides given (``threads`` included), ``wall``
    if not None, and the boundary layers a full kernel support needs (`layers_needed`)."""
    num = dict(PRESETS[args.preset])
    for opt, (field, _) in _FIELDS.items():
        if getattr(args, opt) is not None:
            num[field] = getattr(args, opt)
    if wall is not None:
        num["wall"] = wall
    num["boundary_layers"] = layers_needed(num.get("wall", "dbc"), num.get("h_ratio", 1.5))
    return num


def overrides(args: argparse.Namespace) -> list[str]:
    """The field overrides given (``--threads`` aside), for a caller that cannot honour them to
    refuse."""
    return [f"--{opt.replace('_', '-')}" for opt in _FIELDS
            if opt != "threads" and getattr(args, opt) is not None]  # fmt: skip
