"""The analyses of ``scene.structure.analysis`` on the parts of a scene
(:mod:`fsi.structure.parts`):

- ``static``: K w = f for the scene loads (linear: one LU solve, prefix ``fsi_static_``;
  nonlinear geometry: Newton with 10 load increments, :mod:`fsi.structure.newton`; plastic:
  Newton with ``load_steps`` increments and cut-back, :func:`fsi.structure.plastic_shell.
  solve_static`); writes OUT/shell/<part>.xdmf (+ .h5) with displacement and rotation (P1) and
  the stress resultants (membrane forces, bending moments, shear forces; local cell frame);
- ``modal``: ``structure.modes`` frequencies (SLEPc, :mod:`fsi.structure.modal`) and mode
  shapes (OUT/shell/<part>_modes.xdmf, "time" = mode number);
- ``dynamic``: the integrator of each part (:func:`integrator`) started from its static state
  (:func:`initial_state`); the time loop is :mod:`fsi.driver`'s, one `ShellSolver.advance` a
  step.
"""

from __future__ import annotations

import time

import numpy as np

from fsi.io.shell import write_frames

from . import loads as loads_mod
from .dynamics import Newmark
from .modal import natural_modes


def run(scene, parts, out) -> dict:
    """The static or modal analysis of every part: the run summary."""
    analysis = scene.structure.analysis
    t0 = time.perf_counter()
    summary = {"dofs": sum(p.model.num_dofs() for p in parts), "parts": {}}
    if analysis == "static":
        from .probes import probe_values

        for part in parts:
            summary["parts"][part.name] = static(part, scene, out)
        out.probe_row(0.0, probe_values(parts))
    elif analysis == "modal":
        for part in parts:
            summary["parts"][part.name] = modal(part, scene, out)
    elif analysis == "dynamic":
        raise ValueError("a dynamic analysis runs in the time loop of fsi.driver")
    else:
        raise ValueError(f"unknown analysis {analysis!r}")
    first = summary["parts"][parts[0].name] if summary["parts"] else {}
    for k in ("max_deflection", "centre_deflection", "frequencies_hz"):
        if k in first:
            summary[k] = first[k]
    summary["structure_time_s"] = time.perf_counter() - t0
    return summary


def static(part, scene, out) -> dict:
    """The static state of a part under its scene loads, written; its description."""
    m = part.model
    t0 = time.perf_counter()
    L, pts = loads_mod.load_terms(m, part.loads)
    if part.plastic is not None:
        return _static_plastic(part, scene, out, L, pts, t0)
    w = m.solve_static(L, pts)
    part.result["w"] = w
    info = describe(part, w)
    info["solve_time_s"] = time.perf_counter() - t0
    write_frames(m, out.shell_dir, [(0.0, w)], f"{part.name}.xdmf")
    return info


def _static_plastic(part, scene, out, L, pts, t0) -> dict:
    """The scene loads × λ, λ = 1/load_steps … 1, by Newton with cut-back
    (:func:`fsi.structure.plastic_shell.solve_static`)."""
    from .plastic_shell import solve_static

    s = scene.structure
    lams = np.linspace(0.0, 1.0, s.load_steps + 1)[1:]
    w, recs, solver = solve_static(
        part.model,
        part.plastic,
        L,
        lams,
        point_loads=pts,
        rtol=s.newton_rtol,
        atol=s.newton_atol,
        max_it=s.newton_max_it,
    )
    solver.destroy()
    w.name = "static"
    part.result["w"] = w
    info = describe(part, w)
    info["solve_time_s"] = time.perf_counter() - t0
    info["newton_iterations"] = [r.iterations for r in recs]
    info["max_equivalent_plastic_strain"] = part.plastic.max_equivalent_plastic_strain()
    info["yielded_layers"] = part.plastic.plastic_fraction()
    info["dissipated_energy_J"] = part.plastic.dissipated_energy()
    write_frames(part.model, out.shell_dir, [(0.0, w)], f"{part.name}.xdmf")
    return info


def describe(part, w) -> dict:
    """Sizes and the deflection of the state ``w`` of a part: the largest (and where), the
    centre node's and, for a wall, the largest on its free top edge."""
    m = part.model
    u = w.x.array.reshape(-1)
    Vu, dmap = m.V.sub(0).collapse()
    U = u[np.asarray(dmap)].reshape(-1, Vu.dofmap.index_map_bs)
    X = Vu.tabulate_dof_coordinates()
    mag = np.linalg.norm(U, axis=1)
    i = int(np.argmax(mag))
    info = {
        "dofs": m.num_dofs(),
        "cells": int(m.mesh.topology.index_map(m.mesh.topology.dim).size_local),
        "cell": m.cell,
        "degree": m.degree,
        "element": m.element.name,
        "max_deflection": float(mag[i]),
        "max_deflection_at": X[i].tolist(),
    }
    centre = X.mean(axis=0)
    j = int(np.argmin(np.linalg.norm(X - centre, axis=1)))
    info["centre_deflection"] = U[j].tolist()
    info["centre"] = X[j].tolist()
    if "top" in part.sm.edges:  # walls: the free top edge
        zt = X[:, 2].max()
        top = np.abs(X[:, 2] - zt) < 1e-9 * max(1.0, zt)
        info["top_max_displacement"] = float(mag[top].max())
    return info


def modal(part, scene, out) -> dict:
    """The ``structure.modes`` lowest natural frequencies of a part, the modes written."""
    freqs, modes = natural_modes(part.model, scene.structure.modes)
    frames = [(float(k + 1), f) for k, f in enumerate(modes)]
    write_frames(part.model, out.shell_dir, frames, f"{part.name}_modes.xdmf")
    return {"dofs": part.model.num_dofs(), "frequencies_hz": freqs.tolist()}


def integrator(part, s) -> Newmark:
    """Newmark on the part (``s``: ``scene.structure``); a nonlinear part with β = 1/4,
    γ = 1/2 takes the energy-conserving step average (:mod:`fsi.structure.dynamics`: the plain
    trapezoidal rule gains energy and blows up in large-amplitude nonlinear vibration)."""
    conserving = part.model.nonlinear and (s.newmark_beta, s.newmark_gamma) == (0.25, 0.5)
    args = (s.time_step, s.newmark_beta, s.newmark_gamma, s.rayleigh_alpha, s.rayleigh_beta)
    args += (s.newton_rtol, s.newton_atol, s.newton_max_it)
    if part.plastic is not None:  # the return mapping inside Newmark's Newton loop
        from .plastic_shell import PlasticNewmark

        return PlasticNewmark(part.model, part.plastic, *args)
    return Newmark(part.model, *args, conserving=conserving)


def initial_state(part, scene):
    """The static state (a mixed Function, kept on the part as ``_w0``: its ``.vector`` wraps
    its memory) under the constant scene loads, the coupling pressure and the point forces set;
    None when the part carries none of them."""
    m = part.model
    const = [ld for ld in part.loads if getattr(ld, "time", "constant") == "constant"]
    if not (const or part.pressure is not None or part._point_forces is not None):
        return None
    L, pts = loads_mod.load_terms(m, const)
    if part.pressure is not None:
        L = L + loads_mod.pressure_form(m, part.pressure)
    if part._point_forces is not None:
        nz = np.flatnonzero(part._point_forces)
        pts = list(pts) + list(zip(nz.tolist(), part._point_forces[nz].tolist(), strict=True))
    if part.plastic is not None:  # the plastic static state, history committed
        from .collapse import plastic_initial_state

        part._w0 = plastic_initial_state(part, scene, L, pts)  # StaticCollapse: not carried
    else:
        part._w0 = m.solve_static(L, pts)
    return part._w0
