"""Structural preflight for ``fsi check``: build every part as the run would, and find a
singular stiffness before any solve.

Building a part (mesh, space, supports) is what refuses an unsupported option deep in the
structure code (a hard simple support on a fold of the mesh, ``mitc`` on distorted cells, a
mesh file that does not load); here each refusal becomes a :class:`SceneError` naming
the ``[[shell]]`` / ``[[wall]]`` field.

Singular stiffness. The linear shell (beam) energy vanishes exactly for the infinitesimal rigid
motions, u = a + b × (x − c), θ = b (6 in 3D; in the x–z plane of a beam u = a + φ e_y × (x − c),
β = φ: 3). K with the supports is singular iff a combination r of these modes satisfies every
Dirichlet condition, i.e. iff the matrix R whose columns are the modes' values at the
constrained dofs has rank < number of modes (rank revealed by its singular values, relative
tolerance 1e-8). This costs one interpolation per mode, no assembly.
"""

from __future__ import annotations

import functools

import numpy as np
from dolfinx import fem

from fsi.scene import SceneError

_MODE_NAMES_3D = ("x", "y", "z", "rx", "ry", "rz")
_MODE_NAMES_2D = ("x", "z", "ry")


def _rigid_modes(model) -> tuple[list[np.ndarray], tuple[str, ...]]:
    """The rigid-body modes of ``model`` as dof vectors (its mixed space)."""
    x = model.mesh.geometry.x
    c = x.mean(axis=0)
    beam = model.V.sub(1).num_sub_spaces == 0
    modes = []
    if beam:  # U = (u_x, u_z), β
        fields = [
            (lambda p: np.vstack([np.ones(p.shape[1]), 0 * p[0]]), 0.0),
            (lambda p: np.vstack([0 * p[0], np.ones(p.shape[1])]), 0.0),
            (lambda p: np.vstack([p[2] - c[2], -(p[0] - c[0])]), 1.0),
        ]
        for u, beta in fields:
            w = fem.Function(model.V)
            w.sub(0).interpolate(u)
            w.sub(1).interpolate(lambda p, b=beta: np.full(p.shape[1], b))
            modes.append(w.x.array.copy())
        return modes, _MODE_NAMES_2D
    for i in range(6):
        e = np.zeros(3)
        e[i % 3] = 1.0
        w = fem.Function(model.V)
        if i < 3:
            w.sub(0).interpolate(lambda p, e=e: np.outer(e, np.ones(p.shape[1])))
        else:
            w.sub(0).interpolate(lambda p, e=e: np.cross(e, (p.T - c)).T)
            w.sub(1).interpolate(lambda p, e=e: np.outer(e, np.ones(p.shape[1])))
        modes.append(w.x.array.copy())
    return modes, _MODE_NAMES_3D


def free_rigid_modes(model) -> list[str]:
    """Names of rigid-body motions (or combinations, by their leading mode) left free."""
    modes, names = _rigid_modes(model)
    dofs = [bc.dof_indices()[0] for bc in model.bcs]
    fixed = np.unique(np.concatenate(dofs)) if dofs else np.zeros(0, dtype=np.int32)
    R = np.array(modes).T[fixed]  # (constrained dofs, modes)
    if R.shape[0] == 0:
        return list(names)
    _, s, vt = np.linalg.svd(R, full_matrices=True)
    scale = np.abs(np.array(modes)).max()
    rank = int(np.sum(s > 1e-8 * scale * max(1.0, np.sqrt(R.shape[0]))))
    null = vt[rank:]  # the free combinations
    return [names[int(np.argmax(np.abs(v)))] for v in null]


def preflight(scene) -> dict:
    """Build the structure of ``scene``; SceneError for what a run would refuse. Returns sizes."""
    from fsi.structure import parts as ps

    try:
        element = ps.element_name(scene)
    except NotImplementedError as err:
        field = "geometry" if scene.structure.geometry != "linear" else "shear_integration"
        raise SceneError(f"{_where(scene)}field 'structure.numerics.{field}': {err}") from None
    builders = []
    for i, sh in enumerate(scene.shells):
        build = ps.beam_shell_part if scene.dimension == 2 else ps.shell_part
        builders.append((f"shell[{i}]", sh, build, "edges"))
    joined = ps.joined(scene)  # a cylinder tank's wall and bottom: one folded shell
    bottom = next((w for w in scene.walls if w.side == "bottom"), None)
    for i, w in enumerate(scene.walls):
        if joined and w.side == "bottom":
            continue
        if joined and w.side == "wall":
            build = functools.partial(_tank_shell, bottom)
        else:
            wall = ps.beam_wall_part if scene.dimension == 2 else ps.wall_part
            build = functools.partial(wall, fake_fluid=False)
        builders.append((f"wall[{i}]", w, build, "supports"))
    if scene.wet_parts:  # the parts wet on both faces (2D beams, 3D flat shells)
        from .wet_parts import part as wet_part

        builders += [(f"wet_part[{i}]", w, wet_part, "supports")
                     for i, w in enumerate(scene.wet_parts)]  # fmt: skip
    dofs = 0
    for path, obj, build, support_field in builders:
        try:
            part = build(obj, scene, element)
        except Exception as err:  # noqa: BLE001 (any failure to build is the scene's refusal)
            what = f"{type(err).__name__}: {err}" if not str(err) else str(err)
            mesh = getattr(obj, "mesh_file", None)
            if mesh is not None and type(err).__name__ in ("Exception", "IndexError", "KeyError"):
                what = f"the mesh file {mesh} cannot be read as a gmsh surface mesh ({what})"
            raise SceneError(f"{_where(scene)}field '{path}': cannot be built: {what}") from None
        free = free_rigid_modes(part.model)
        if free:
            supports = dict(getattr(obj, support_field))
            raise SceneError(
                f"{_where(scene)}field '{path}.{support_field}' = {supports}:"
                f" the supports leave {len(free)} rigid-body motion(s) free ({', '.join(free)}),"
                " so the stiffness is singular; clamp or simply support enough edges"
            )
        dofs += part.model.num_dofs()
    return {"dofs": dofs}


def _tank_shell(bottom, wall, scene, element):
    """The folded shell of a cylinder tank's ``wall`` and ``bottom``, built as the other
    parts are, from (the [[wall]], scene, element)."""
    from . import parts as ps

    return ps.tank_shell_part(wall, bottom, scene, element, fake_fluid=False)


def _where(scene) -> str:
    return f"{scene.source}: " if scene.source else ""
