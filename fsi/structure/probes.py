"""Displacement probes of the structure: u (one component or its magnitude) at a point of a
part, interpolated in the cell that holds the point; a point off the mesh falls back to the
nearest displacement node (with a warning)."""

from __future__ import annotations

import logging

import numpy as np
from dolfinx import fem

log = logging.getLogger(__name__)


def displacement_array(part) -> np.ndarray:
    """The part's current mixed-space array: the integrator's d, else the static result, else
    zeros."""
    if part.integrator is not None:
        return part.integrator.d.array
    w = part.result.get("w")
    return w.x.array if w is not None else np.zeros(part.model.V.dofmap.index_map.size_local)


def _setup(part) -> list:
    """Per probe: (name, component, position, cells containing the point) on a cached collapsed
    displacement Function."""
    m = part.model
    Vu, dmap = m.V.sub(0).collapse()
    part._u_probe = (fem.Function(Vu), np.asarray(dmap))
    out = []
    for p in part.probes:
        cells = m._cells_at(np.array([p.position], dtype=float))[0]
        if p.component != "magnitude" and p.component not in m.components:
            raise ValueError(f"probe {p.name!r}: component {p.component!r} not in this model")
        if len(cells) == 0:
            log.warning("probe %s at %s is off the shell: nearest node", p.name, p.position)
        out.append((p.name, p.component, np.asarray(p.position, float), cells[:1]))
    part._probes = out
    return out


def probe_values(parts) -> dict[str, float]:
    """Every displacement probe of the parts: name -> value [m]."""
    vals = {}
    for part in parts:
        probes = part._probes
        if probes is None:
            probes = _setup(part)
        if not probes:
            continue
        u, dmap = part._u_probe
        u.x.array[:] = displacement_array(part)[dmap]
        cmap = part.model.components
        for name, comp, x, cells in probes:
            if len(cells):
                v = np.atleast_1d(u.eval(x[None, :], cells))
            else:
                X = u.function_space.tabulate_dof_coordinates()
                i = int(np.argmin(np.linalg.norm(X - x, axis=1)))
                v = u.x.array.reshape(len(X), -1)[i]
            vals[name] = float(np.linalg.norm(v)) if comp == "magnitude" else float(v[cmap[comp]])
    return vals
