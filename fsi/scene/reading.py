"""Reading a scene: TOML text or a plain dict of sections to a validated :class:`Scene`, the
excitation resolved (``amplitude_g``, ``frequency_ratio``), the loads attached to their shells,
the dependent defaults filled in and the derived values computed, once.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path
from typing import Any

from .derived import Derived, derive, fill_implied
from .schema import (
    Coupling,
    Excitation,
    Fluid,
    FluidNumerics,
    Load,
    Obstacle,
    Output,
    Probe,
    Scene,
    SceneError,
    SceneInfo,
    Shell,
    StructureNumerics,
    Tank,
    Wall,
    read_record,
)
from .validation import Ctx, as_array, as_float, as_table, build, check_keys, check_scene


def load(path: str | Path) -> Scene:
    """Read, validate and resolve a TOML scene file."""
    path = Path(path)
    if path.is_dir():
        raise SceneError(f"{path}: is a folder, not a scene file (give the .toml file in it)")
    if not path.is_file():
        raise SceneError(f"{path}: scene file not found")
    try:
        data = tomllib.loads(path.read_bytes().decode("utf-8"))
    except UnicodeDecodeError as err:
        raise SceneError(
            f"{path}: not a UTF-8 text file (byte {err.start}: {err.reason}); a scene is TOML "
            "text in UTF-8"
        ) from None
    except tomllib.TOMLDecodeError as err:
        raise SceneError(f"{path}: not valid TOML: {err}") from None
    except OSError as err:
        raise SceneError(f"{path}: cannot read it ({err.strerror})") from None
    return from_dict(data, source=path.resolve())


_TOP = {
    "scene": "scene",
    "tank": "tank",
    "fluid": "fluid",
    "excitation": "excitation",
    "wall": "walls",
    "obstacle": "obstacles",
    "shell": "shells",
    "load": None,
    "structure": "structure",
    "coupling": "coupling",
    "probe": "probes",
    "output": "output",
}


def from_dict(data: dict, source: Path | None = None) -> Scene:
    """Build and validate a scene from the TOML structure (a dict of sections)."""
    ctx = Ctx(Path(source) if source else None)
    check_keys(ctx, data, _TOP, "")
    info = build(ctx, SceneInfo, data.get("scene", {}), "scene")
    tank = build(ctx, Tank, data["tank"], "tank") if "tank" in data else None
    if tank is not None and tank.shape == "mesh":
        tank = _mesh_height(ctx, tank)
    fluid = None
    if "fluid" in data:
        fdata = dict(as_table(ctx, data["fluid"], "fluid"))
        numerics = fdata.pop("numerics", None)
        fluid = build(ctx, Fluid, fdata, "fluid")
        if numerics is None:
            raise ctx.fail(
                "fluid.numerics", None, "a [fluid.numerics] table with spacing is required"
            )
        num = build(ctx, FluidNumerics, numerics, "fluid.numerics")
        fluid = dataclasses.replace(fluid, numerics=num)
    walls = tuple(
        build(ctx, Wall, w, f"wall[{i}]") for i, w in enumerate(as_array(ctx, data, "wall"))
    )
    obstacles = tuple(
        build(ctx, Obstacle, o, f"obstacle[{i}]")
        for i, o in enumerate(as_array(ctx, data, "obstacle"))
    )
    shells = [
        build(ctx, Shell, s, f"shell[{i}]") for i, s in enumerate(as_array(ctx, data, "shell"))
    ]
    shells = _attach_loads(ctx, shells, as_array(ctx, data, "load"))
    sdata = as_table(ctx, data.get("structure", {}), "structure")
    check_keys(ctx, sdata, {"numerics": 1}, "structure")
    structure = build(ctx, StructureNumerics, sdata.get("numerics", {}), "structure.numerics")
    coupling = build(ctx, Coupling, data.get("coupling", {}), "coupling")
    probes = tuple(
        build(ctx, Probe, p, f"probe[{i}]") for i, p in enumerate(as_array(ctx, data, "probe"))
    )
    output = build(ctx, Output, data.get("output", {}), "output")
    scene = Scene(
        scene=info,
        tank=tank,
        fluid=fluid,
        walls=walls,
        obstacles=obstacles,
        shells=tuple(shells),
        structure=structure,
        coupling=coupling,
        probes=probes,
        output=output,
        source=ctx.source,
    )
    fluid_table = data.get("fluid", {})
    written = {
        "scene": data.get("scene", {}),
        "tank": data.get("tank", {}),
        "fluid": fluid_table,
        "fluid.numerics": fluid_table.get("numerics", {}),
        "structure.numerics": sdata.get("numerics", {}),
        "coupling": data.get("coupling", {}),
        "output": data.get("output", {}),
    }
    scene = fill_implied(scene, {path: set(table) for path, table in written.items()})
    check_scene(ctx, scene)
    derived = derive(scene)
    written = data.get("excitation", {})
    excitation = _build_excitation(ctx, written, derived, scene)
    return dataclasses.replace(
        scene, excitation=excitation, derived=derived, written_excitation=dict(written)
    )


def _mesh_height(ctx: Ctx, tank: Tank) -> Tank:
    """A mesh tank's height is its surface's vertical extent (given, it must agree)."""
    from fsi.fluid.geometry import MeshError, read_surface

    if tank.mesh_file is None:
        raise ctx.fail("tank.mesh_file", None, "a closed surface mesh is required for shape 'mesh'")
    if not tank.mesh_file.is_file():
        raise ctx.fail("tank.mesh_file", str(tank.mesh_file), "file not found")
    try:
        surface = read_surface(str(tank.mesh_file))
    except MeshError as err:
        raise ctx.fail("tank.mesh_file", str(tank.mesh_file), f"the surface {err}") from None
    extent = float(surface.hi[2] - surface.lo[2])
    if tank.height is not None and abs(tank.height - extent) > 1e-6 * extent:
        raise ctx.fail(
            "tank.height", tank.height, f"a mesh tank's height is its mesh's, {extent:g} m"
        )
    return dataclasses.replace(tank, height=extent)


def _attach_loads(ctx: Ctx, shells: list[Shell], loads: list[dict]) -> list[Shell]:
    built = [build(ctx, Load, ld, f"load[{i}]") for i, ld in enumerate(loads)]
    names = [s.name for s in shells]
    if len(set(names)) != len(names):
        raise ctx.fail("shell.name", names, "each [[shell]] needs a distinct name")
    per_shell: dict[str, list[Load]] = {n: [] for n in names}
    for i, ld in enumerate(built):
        target = ld.shell
        if target is None:
            if len(shells) != 1:
                raise ctx.fail(
                    f"load[{i}].shell", None, f"name the shell it acts on, one of {names}"
                )
            target = names[0]
        if target not in per_shell:
            raise ctx.fail(f"load[{i}].shell", target, f"must be the name of a shell: {names}")
        per_shell[target].append(dataclasses.replace(ld, shell=target))
    return [dataclasses.replace(s, loads=tuple(per_shell[s.name])) for s in shells]


def _build_excitation(ctx: Ctx, table: Any, derived: Derived, scene: Scene) -> Excitation:
    table = dict(as_table(ctx, table, "excitation"))
    if "amplitude_g" in table:
        if "amplitude" in table:
            raise ctx.fail(
                "excitation.amplitude_g",
                table["amplitude_g"],
                "give amplitude or amplitude_g, not both",
            )
        g = scene.fluid.gravity if scene.fluid else 9.81
        a_g = as_float(ctx, table.pop("amplitude_g"), "excitation.amplitude_g")
        if a_g < 0 or (a_g == 0 and table.get("kind") == "harmonic"):
            raise ctx.fail("excitation.amplitude_g", a_g, "must be > 0 (in units of g)")
        if g <= 0:
            raise ctx.fail(
                "excitation.amplitude_g", a_g, "needs fluid.gravity > 0: give amplitude in m/s2"
            )
        table["amplitude"] = a_g * g
    if "frequency_ratio" in table:
        ratio = as_float(ctx, table.pop("frequency_ratio"), "excitation.frequency_ratio")
        if "frequency" in table:
            raise ctx.fail(
                "excitation.frequency_ratio", ratio, "give frequency or frequency_ratio, not both"
            )
        if ratio <= 0:
            raise ctx.fail(
                "excitation.frequency_ratio",
                ratio,
                "must be > 0 (ratio to the first sloshing mode)",
            )
        if derived.f1 is None:
            raise ctx.fail(
                "excitation.frequency_ratio",
                ratio,
                "needs a box or cylindrical [tank] and a [fluid] to define f1 (no sloshing "
                "frequency is known for a mesh tank): give excitation.frequency in Hz",
            )
        f = ratio * derived.f1
        if not (math.isfinite(f) and f > 0):
            t = scene.tank
            raise ctx.fail(
                "excitation.frequency_ratio",
                ratio,
                f"the first sloshing frequency f1 = {derived.f1:g} Hz of this tank (fluid.gravity"
                f" = {scene.fluid.gravity:g} m/s2, tank.length = {t.length} m, tank.fill_depth"
                f" = {t.fill_depth:g} m) gives no frequency: give excitation.frequency in Hz",
            )
        table["frequency"] = f
    exc = build(ctx, Excitation, table, "excitation")
    if exc.kind == "harmonic":
        if exc.frequency <= 0:
            raise ctx.fail(
                "excitation.frequency", exc.frequency, "must be > 0 Hz for a harmonic excitation"
            )
        if exc.amplitude <= 0:
            raise ctx.fail(
                "excitation.amplitude", exc.amplitude, "must be > 0 m/s2 for a harmonic excitation"
            )
    if exc.kind == "record":
        if exc.record is None:
            raise ctx.fail(
                "excitation.record", None, "a CSV file (t, a) is required for kind = 'record'"
            )
        if not exc.record.is_file():
            raise ctx.fail("excitation.record", str(exc.record), "file not found")
        try:
            read_record(str(exc.record))
        except (ValueError, SceneError) as err:
            raise ctx.fail(
                "excitation.record", str(exc.record), f"unreadable accelerogram: {err}"
            ) from None
    if scene.dimension == 2 and exc.direction != "x":
        raise ctx.fail(
            "excitation.direction", exc.direction, "a 2D scene lies in the x-z plane: only 'x'"
        )
    return exc
