"""Pictures of a finished run, made from what it left on disk (no solver is built again).

:func:`load_run` reads ``OUT/scene.resolved.toml``, ``summary.json``, ``probes.csv``, the
particle series ``particles/particles.pvd`` and the shell series ``shell/<part>.pvd`` (written
beside each ``.xdmf`` by :class:`fsi.structure.solver.ShellSeries`). A :class:`View` then draws
any snapshot:

- 3D: pyvista, off-screen (EGL or OSMesa; no display needed). The fluid particles (``kind`` 0)
  as shaded points coloured by a field (``pressure``, ``speed`` = |velocity|, ``density``); the
  rigid tank as translucent faces from the tank size in the scene (its boundary particles,
  ``kind`` 1, are not drawn); each shell as its surface warped by ``s`` times the displacement
  and coloured by |u| (plastic walls, whose series hold ``equivalent_plastic_strain``: by the
  equivalent plastic strain ε̄p, so that the yielded zone shows; an elastic cell is drawn in the
  colour of zero), with ``s`` and max |u| printed on the picture.
- 2D (the x-z plane): matplotlib, the fluid particles and the tank outline, the beams warped the
  same way (plastic beams: their yielded nodes marked, coloured by ε̄p).

The colour range and the warp scale are fixed over a whole run (taken over all snapshots), so
the pictures of one run compare with each other and an animation does not flicker.

:func:`key_instants` chooses the paper's pictures (Figs. 11, 17, 18): the initial state, for each
elevation probe the snapshot nearest its maximum (from ``probes.csv``) with the snapshot before
and the one after, for each displacement probe the snapshot nearest its largest magnitude, and
the final state.
"""

from __future__ import annotations

import json
import math
import sys
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fsi.io.atomic import atomic_path
from fsi.io.vtk import read_pvd

#: fields a picture may be coloured by; "speed" is |velocity|
FIELDS = ("pressure", "speed", "density")
#: named cameras: (azimuth about z from -y, elevation) in degrees; or give "AZ,EL"
CAMERAS = {"iso": (-35.0, 25.0), "front": (0.0, 0.0), "side": (90.0, 0.0), "top": (0.0, 90.0)}
#: the largest drawn deflection of a shell, as a fraction of its size (sets the warp scale)
WARP_FRACTION = 0.1


@dataclass
class Run:
    """What a finished run left in its output directory."""

    directory: Path
    scene: dict
    summary: dict
    probes: dict[str, np.ndarray]  # "t" and one column per probe
    particles: list[tuple[float, Path]]
    shells: dict[str, list[tuple[float, Path]]] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return self.scene.get("scene", {}).get("name", self.directory.name)

    @property
    def dimension(self) -> int:
        return int(self.scene.get("scene", {}).get("dimension", 3))

    @property
    def tank(self) -> dict | None:
        return self.scene.get("tank")

    @property
    def times(self) -> np.ndarray:
        """The snapshot times: of the particles, or of the first shell for a structure alone."""
        series = self.particles or next(iter(self.shells.values()), [])
        return np.array([t for t, _ in series])


def load_run(out_dir: str | Path) -> Run:
    out = Path(out_dir)
    resolved = out / "scene.resolved.toml"
    if not resolved.is_file():
        raise FileNotFoundError(f"{out} is not a run's output directory: no scene.resolved.toml")
    scene = tomllib.loads(resolved.read_text())
    summary_path = out / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.is_file() else {}
    probes: dict[str, np.ndarray] = {}
    csv = out / "probes.csv"
    if csv.is_file() and csv.stat().st_size:
        names = csv.read_text().split("\n", 1)[0].strip().split(",")
        data = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
        probes = {n: data[:, j] for j, n in enumerate(names)} if data.size else {}
    pvd = out / "particles" / "particles.pvd"
    particles = read_pvd(pvd) if pvd.is_file() else []
    shells = {p.stem: read_pvd(p) for p in sorted((out / "shell").glob("*.pvd"))}
    shells = {k: v for k, v in shells.items() if v and not k.endswith("_modes")}
    return Run(out, scene, summary, probes, particles, shells)


def key_instants(run: Run) -> list[tuple[str, int]]:
    """(label, snapshot index) of the initial state, of each elevation probe's maximum with the
    snapshots just before and after it, of each displacement probe's largest magnitude, and of
    the final state, in time order; a snapshot that
    is several of these appears once with their labels joined."""
    times = run.times
    if not len(times):
        return []
    picks = [("initial", 0)]
    t = run.probes.get("t")
    for p in run.scene.get("probe", []):
        values = run.probes.get(p["name"])
        kind = p.get("kind")
        if kind not in ("elevation", "displacement") or values is None:
            continue
        if not np.isfinite(values).any():
            continue
        if kind == "elevation":
            k = int(np.argmin(np.abs(times - t[np.nanargmax(values)])))
            for label, j in (("before", k - 1), ("max", k), ("after", k + 1)):
                if 0 <= j < len(times):
                    picks.append((f"{p['name']} {label}", j))
        else:
            k = int(np.argmin(np.abs(times - t[np.nanargmax(np.abs(values))])))
            picks.append((f"{p['name']} peak", k))
    picks.append(("final", len(times) - 1))
    labels: dict[int, list[str]] = {}
    for label, k in picks:
        labels.setdefault(k, []).append(label)
    return [(", ".join(labels[k]), k) for k in sorted(labels)]


# ---- snapshot data -----------------------------------------------------------------------------
def _read(path: Path):
    import meshio

    return meshio.read(path)


def fluid_frame(path: Path, colour: str) -> tuple[np.ndarray, np.ndarray]:
    """(points, values) of the fluid particles (kind 0) of one particle snapshot."""
    m = _read(path)
    kind = np.asarray(m.point_data.get("kind", np.zeros(len(m.points))))
    fluid = kind == 0
    return m.points[fluid], _field(m.point_data, colour)[fluid]


def _field(data: dict, colour: str) -> np.ndarray:
    if colour == "speed":
        return np.linalg.norm(np.asarray(data["velocity"]), axis=1)
    if colour not in data:
        raise ValueError(f"no field {colour!r} in the snapshot; choose one of {', '.join(FIELDS)}")
    return np.asarray(data[colour], dtype=float)


#: the shell series' point field of a plastic part (fsi.structure.plastic_shell)
PLASTIC = "equivalent_plastic_strain"


@dataclass
class ShellFrame:
    points: np.ndarray  # (N, 3) undeformed
    displacement: np.ndarray  # (N, 3)
    cells: list  # meshio cell blocks
    plastic: np.ndarray | None = None  # (N,) equivalent plastic strain (plastic parts)


def shell_frame(path: Path) -> ShellFrame:
    m = _read(path)
    u = np.asarray(m.point_data.get("displacement", np.zeros_like(m.points)), dtype=float)
    ep = m.point_data.get(PLASTIC)
    return ShellFrame(m.points, u, m.cells, None if ep is None else np.asarray(ep, dtype=float))


def _clim(values: list[np.ndarray]) -> tuple[float, float]:
    """The colour range over all frames: 1st to 99th percentile (a few outliers do not wash out
    the map), widened to a non-empty interval."""
    v = np.concatenate([np.ravel(x) for x in values]) if values else np.zeros(1)
    v = v[np.isfinite(v)]
    lo, hi = (np.percentile(v, [1.0, 99.0]) if v.size else (0.0, 1.0)).tolist()
    if hi - lo <= 1e-12 * max(abs(hi), 1.0):
        lo, hi = lo - 0.5 * max(abs(lo), 1.0), hi + 0.5 * max(abs(hi), 1.0)
    return float(lo), float(hi)


def warp_scale(frames: list[ShellFrame]) -> tuple[float, float]:
    """(s, max |u|): the warp scale s that draws the largest deflection over all ``frames`` at
    ``WARP_FRACTION`` of the shell's size (s >= 1: a large deflection is drawn as it is)."""
    umax = max((float(np.linalg.norm(f.displacement, axis=1).max()) for f in frames), default=0.0)
    if umax <= 0.0:
        return 1.0, 0.0
    size = max(float(np.ptp(f.points, axis=0).max()) for f in frames)
    return max(1.0, _round_scale(WARP_FRACTION * size / umax)), umax


def _round_scale(s: float) -> float:
    """1, 2 or 5 times a power of ten, at most s (a scale a reader can take in)."""
    e = math.floor(math.log10(s))
    m = s / 10**e
    return float((5 if m >= 5 else 2 if m >= 2 else 1) * 10**e)


# ---- views -------------------------------------------------------------------------------------
class Snapshots:
    """The snapshots ``frames`` (indices into ``run.times``; default all) of a run read once,
    with the colour range of ``colour`` (or the given ``clim``: to compare runs in one range)
    and the shells' warp scale over all of them."""

    def __init__(
        self,
        run: Run,
        colour: str = "pressure",
        frames: list[int] | None = None,
        clim: tuple[float, float] | None = None,
    ):
        if colour not in FIELDS:
            raise ValueError(f"colour field {colour!r}: one of {', '.join(FIELDS)}")
        self.run, self.colour = run, colour
        self.frames = list(range(len(run.times))) if frames is None else list(frames)
        self.fluid = {}
        if run.particles:
            self.fluid = {k: fluid_frame(run.particles[k][1], colour) for k in self.frames}
        times = run.times
        self.shells = {}  # each shell's snapshot nearest in time to each of ``frames``
        for name, series in run.shells.items():
            t_shell = np.array([t for t, _ in series])
            nearest = {k: int(np.argmin(np.abs(t_shell - times[k]))) for k in self.frames}
            self.shells[name] = {k: shell_frame(series[j][1]) for k, j in nearest.items()}
        self.clim = tuple(clim) if clim else _clim([v for _, v in self.fluid.values()])
        all_shells = [f for frames_ in self.shells.values() for f in frames_.values()]
        self.scale, self.umax = warp_scale(all_shells)
        self.ulim = (0.0, self.umax if self.umax > 0 else 1.0)
        # plastic shells are coloured by ε̄p, from 0 (elastic) to its largest over the run
        plastic = [f.plastic for f in all_shells if f.plastic is not None]
        self.plastic = bool(plastic)
        pmax = max((float(p.max()) for p in plastic), default=0.0)
        self.plim = (0.0, pmax if pmax > 0 else 1e-3)


class View:
    """Draws the snapshots of a run, one after the other, with one colour range and warp scale
    (those of ``data``); ``frames``: the ones it draws (default: all of ``data``);
    ``antialias`` False halves the time of a 3D frame (software OpenGL; for animations).

    ``image(k, label)`` returns snapshot ``k`` as an RGB array (H, W, 3); ``save(k, path)``
    writes it as PNG (atomically). Use as a context manager, or call :meth:`close`.
    """

    def __init__(
        self,
        data: Snapshots,
        *,
        camera: str = "iso",
        size: tuple[int, int] = (800, 600),
        frames: list[int] | None = None,
        antialias: bool = True,
    ):
        self.data, self.run, self.colour = data, data.run, data.colour
        self.antialias = antialias
        self.fluid, self.shells = data.fluid, data.shells
        self.frames = data.frames if frames is None else list(frames)
        if missing := set(self.frames) - set(data.frames):
            raise IndexError(f"snapshots {sorted(missing)} were not read")
        self.clim, self.scale, self.umax, self.ulim = data.clim, data.scale, data.umax, data.ulim
        self.plastic, self.plim = data.plastic, data.plim
        self.size = (int(size[0]), int(size[1]))
        self.camera = camera
        _camera_angles(camera)  # a bad name fails here, before anything is drawn
        self._impl = (_View3D if self.run.dimension == 3 else _View2D)(self)

    def time(self, k: int) -> float:
        return float(self.run.times[k])

    def image(self, k: int, label: str = "") -> np.ndarray:
        if k not in self.frames:
            raise IndexError(f"snapshot {k} was not loaded (loaded: {self.frames})")
        return self._impl.image(k, label)

    def save(self, k: int, path: Path, label: str = "") -> Path:
        from PIL import Image

        img = Image.fromarray(self.image(k, label))
        with atomic_path(path) as tmp:
            img.save(tmp, format="png")
        return Path(path)

    def close(self) -> None:
        self._impl.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # common text
    def title(self, k: int, label: str) -> str:
        return f"{self.run.name}   t = {self.time(k):.3f} s" + (f"   ({label})" if label else "")

    def warp_text(self) -> str:
        return f"shell displacement drawn x {self.scale:g} (max {self.umax:.3g} m)"

    def colour_label(self) -> str:
        return {"pressure": "pressure [Pa]", "speed": "speed [m/s]", "density": "density [kg/m3]"}[
            self.colour
        ]


def _quiet_vtk() -> None:
    """VTK tries an X display first and logs a warning when there is none before it falls back
    to EGL or OSMesa: keep its log to errors."""
    from vtkmodules.vtkCommonCore import vtkLogger

    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_ERROR)


_U = "displacement [m]"
_EP = "equivalent plastic strain"


def _tank_bounds(tank: dict):
    """(lo, hi) of the tank's inner region: a box, a cylinder about the z axis, a mesh."""
    shape = tank.get("shape", "box")
    if shape == "cylinder":
        R = tank["radius"]
        return [-R, -R, 0.0], [R, R, tank["height"]]
    if shape == "mesh":
        from fsi.fluid.geometry import read_surface

        surf = read_surface(str(tank["mesh_file"]))
        return surf.lo.tolist(), surf.hi.tolist()
    return [0.0, 0.0, 0.0], [tank["length"], tank.get("width", 0.0), tank["height"]]


def _obstacles(run) -> list:
    """The shapes (`fsi.fluid.geometry`) of the run's [[obstacle]]s."""
    from fsi.fluid.geometry import obstacle_shape
    from fsi.scene.schema import Obstacle

    out = []
    spacing = run.scene.get("fluid", {}).get("numerics", {}).get("spacing", 0.01)
    for table in run.scene.get("obstacle", []):
        kw = {k: tuple(v) if isinstance(v, list) else v for k, v in table.items()}
        if kw.get("mesh_file") is not None:
            kw["mesh_file"] = Path(kw["mesh_file"])
        out.append(obstacle_shape(Obstacle(**kw), run.dimension, spacing))
    return out


def _mesh_polydata(pv, path):
    from fsi.fluid.geometry import read_surface

    surf = read_surface(str(path))
    tris = np.column_stack([np.full(len(surf.triangles), 3), surf.triangles]).ravel()
    return pv.PolyData(surf.vertices, faces=tris)


def _obstacle_surfaces(run, pv) -> list:
    """Closed surfaces of the obstacles for the 3D view."""
    from fsi.fluid.geometry import CylinderObstacle, MeshObstacle

    out = []
    for ob in _obstacles(run):
        if isinstance(ob, CylinderObstacle):
            out.append(pv.Cylinder(center=tuple(ob.c), direction=(0, 0, 1), radius=ob.radius,
                                   height=ob.height, resolution=48))  # fmt: skip
        elif isinstance(ob, MeshObstacle):
            tris = np.column_stack([np.full(len(ob.mesh.triangles), 3), ob.mesh.triangles])
            out.append(pv.PolyData(ob.mesh.vertices, faces=tris.ravel()))
        else:
            c = ob.corners()  # (±, ±, ±) along the box's axes: the six faces as quads
            quads = [
                (0, 1, 3, 2),
                (4, 6, 7, 5),
                (0, 4, 5, 1),
                (2, 3, 7, 6),
                (0, 2, 6, 4),
                (1, 5, 7, 3),
            ]
            out.append(pv.PolyData(c, faces=np.array([[4, *q] for q in quads]).ravel()))
    return out


def _bar(title: str, x: float) -> dict:
    """A horizontal colour bar along the bottom, starting at ``x`` (fraction of the width)."""
    return {
        "title": title,
        "color": "black",
        "position_x": x,
        "position_y": 0.02,
        "width": 0.38,
        "height": 0.07,
        "fmt": "%.3g",
        "title_font_size": 12,
        "label_font_size": 11,
        "n_labels": 4,
    }


def _camera_angles(camera: str) -> tuple[float, float]:
    if camera in CAMERAS:
        return CAMERAS[camera]
    try:
        az, el = (float(x) for x in camera.split(","))
    except ValueError:
        raise ValueError(
            f"camera {camera!r}: one of {', '.join(CAMERAS)}, or 'AZIMUTH,ELEVATION' in degrees"
        ) from None
    return az, el


class _View3D:
    def __init__(self, view: View):
        if "dolfinx.cpp" in sys.modules:
            raise RuntimeError(
                "VTK cannot render in a process that has imported DOLFINx 0.5 (it loads its C++"
                " libraries with RTLD_GLOBAL and VTK then aborts): draw in a child process, as"
                " fsi.io.report.make_pictures and `fsi view` do"
            )
        import pyvista as pv

        _quiet_vtk()
        self.v, self.pv = view, pv
        run = view.run
        p = self.plotter = pv.Plotter(off_screen=True, window_size=list(view.size))
        if not view.antialias:
            p.ren_win.SetMultiSamples(0)
        p.set_background("white")
        bounds = self._bounds()
        self.walls = {w["side"] for w in run.scene.get("wall", [])}
        if run.tank:
            self._tank(run.tank)
        spacing = run.scene.get("fluid", {}).get("numerics", {}).get("spacing", 0.0)
        self.fluid_mesh = None
        if view.fluid:
            pts, vals = view.fluid[view.frames[0]]
            self.fluid_mesh = pv.PolyData(np.array(pts))
            self.fluid_mesh.point_data[view.colour] = vals
            p.add_mesh(
                self.fluid_mesh,
                scalars=view.colour,
                cmap="viridis",
                clim=view.clim,
                render_points_as_spheres=True,
                point_size=self._point_size(spacing, bounds),
                scalar_bar_args=_bar(view.colour_label(), 0.5),
            )
        self.shell_meshes = {}
        for name, frames in view.shells.items():
            f0 = frames[view.frames[0]]
            types = {"triangle": pv.CellType.TRIANGLE, "quad": pv.CellType.QUAD}
            types["line"] = pv.CellType.LINE
            mesh = pv.UnstructuredGrid({types[c.type]: c.data for c in f0.cells}, f0.points.copy())
            key = _EP if view.plastic else _U
            mesh.point_data[key] = np.zeros(len(f0.points))
            self.shell_meshes[name] = (mesh, f0.points)
            p.add_mesh(
                mesh,
                scalars=key,
                cmap="inferno" if view.plastic else "plasma",
                clim=view.plim if view.plastic else view.ulim,
                show_edges=True,
                edge_color="#4d4d4d",
                opacity=0.7 if view.fluid else 1.0,  # a tank wall: the water shows through
                scalar_bar_args=_bar(key, 0.05),
            )
        self.title = p.add_text("", position="upper_left", font_size=10, color="black")
        self._place_camera(bounds)

    def _bounds(self) -> np.ndarray:
        """(min xyz, max xyz) of the tank, the fluid and the shells."""
        run, v = self.v.run, self.v
        boxes = []
        if run.tank:
            boxes.append(np.array(_tank_bounds(run.tank)))
        for pts, _ in v.fluid.values():
            if len(pts):
                boxes.append(np.array([pts.min(0), pts.max(0)]))
                break
        for frames in v.shells.values():
            f = next(iter(frames.values()))
            boxes.append(np.array([f.points.min(0), f.points.max(0)]))
        if not boxes:
            return np.array([[0.0, 0, 0], [1.0, 1, 1]])
        b = np.concatenate(boxes)
        return np.array([b.min(0), b.max(0)])

    def _point_size(self, spacing: float, bounds: np.ndarray) -> float:
        """About one particle spacing on the screen (the scene fills about 70 % of the width)."""
        extent = float(np.linalg.norm(bounds[1] - bounds[0]))
        if spacing <= 0 or extent <= 0:
            return 5.0
        return float(np.clip(0.6 * self.v.size[0] * spacing / extent, 2.0, 30.0))

    def _tank(self, tank: dict) -> None:
        """The rigid faces (bottom and the sides without a [[wall]]) as translucent quads; a
        cylinder's wall and bottom, a mesh tank's surface; the obstacles in grey."""
        pv = self.pv
        face = {"color": "lightsteelblue", "opacity": 0.18, "show_edges": False}
        for surf in _obstacle_surfaces(self.v.run, pv):
            self.plotter.add_mesh(surf, color="#8c8c8c", opacity=0.6, show_edges=False)
        shape = tank.get("shape", "box")
        if shape == "cylinder":
            R, H = tank["radius"], tank["height"]
            wall = pv.Cylinder(center=(0, 0, 0.5 * H), direction=(0, 0, 1), radius=R, height=H,
                               resolution=96, capping=False)  # fmt: skip
            self.plotter.add_mesh(wall, **face)
            self.plotter.add_mesh(pv.Disc(center=(0, 0, 0), inner=0, outer=R, c_res=96), **face)
            for z in (0.0, H):
                ring = pv.Circle(radius=R, resolution=96).translate((0, 0, z))
                self.plotter.add_mesh(ring.extract_feature_edges(), color="#595959", line_width=1.5)
            return
        if shape == "mesh":
            self.plotter.add_mesh(_mesh_polydata(pv, tank["mesh_file"]), **face)
            return
        L, W, H = tank["length"], tank.get("width", 0.0), tank["height"]
        faces = {
            "bottom": [(0, 0, 0), (L, 0, 0), (L, W, 0), (0, W, 0)],
            "x-": [(0, 0, 0), (0, W, 0), (0, W, H), (0, 0, H)],
            "x+": [(L, 0, 0), (L, W, 0), (L, W, H), (L, 0, H)],
            "y-": [(0, 0, 0), (L, 0, 0), (L, 0, H), (0, 0, H)],
            "y+": [(0, W, 0), (L, W, 0), (L, W, H), (0, W, H)],
        }
        for side, quad in faces.items():
            if side in self.walls:
                continue
            mesh = pv.PolyData(np.array(quad, dtype=float), faces=[4, 0, 1, 2, 3])
            self.plotter.add_mesh(mesh, **face)
        self.plotter.add_mesh(pv.Box((0, L, 0, W, 0, H)).outline(), color="#595959", line_width=1.5)

    def _place_camera(self, bounds: np.ndarray) -> None:
        p = self.plotter
        az, el = _camera_angles(self.v.camera)
        centre = 0.5 * (bounds[0] + bounds[1])
        a, e = math.radians(az), math.radians(el)
        direction = np.array([math.sin(a) * math.cos(e), -math.cos(a) * math.cos(e), math.sin(e)])
        p.camera.focal_point = centre.tolist()
        p.camera.position = (centre + direction).tolist()
        p.camera.up = (0.0, 1.0, 0.0) if el >= 89.0 else (0.0, 0.0, 1.0)
        p.reset_camera()
        p.camera.zoom(1.0)

    def image(self, k: int, label: str) -> np.ndarray:
        v = self.v
        if self.fluid_mesh is not None:
            pts, vals = v.fluid[k]
            if len(pts) != self.fluid_mesh.n_points:  # particles left the domain: a new cloud
                self.fluid_mesh.copy_from(self.pv.PolyData(np.array(pts)))
            else:
                self.fluid_mesh.points = pts
            self.fluid_mesh.point_data[v.colour] = vals
        for name, (mesh, x0) in self.shell_meshes.items():
            f = v.shells[name][k]
            mesh.points = x0 + v.scale * f.displacement
            if v.plastic:  # a part without the field (elastic among plastic ones) stays at 0
                mesh.point_data[_EP] = f.plastic if f.plastic is not None else 0.0 * x0[:, 0]
            else:
                mesh.point_data[_U] = np.linalg.norm(f.displacement, axis=1)
        text = v.title(k, label) + (f"\n{v.warp_text()}" if v.shells else "")
        self.title.SetText(2, text)  # 2: the upper-left corner
        self.plotter.render()
        return np.asarray(self.plotter.screenshot(return_img=True))[..., :3]

    def close(self) -> None:
        self.plotter.close()


class _View2D:
    """The x-z plane with matplotlib: fluid particles, tank outline, beams warped."""

    def __init__(self, view: View):
        from fsi.io.plots import pyplot

        plt = pyplot()
        self.v = view
        run = view.run
        dpi = 100
        self.fig, ax = plt.subplots(figsize=(view.size[0] / dpi, view.size[1] / dpi), dpi=dpi)
        self.ax = ax
        walls = {w["side"] for w in run.scene.get("wall", [])}
        if run.tank:
            L, H = run.tank["length"], run.tank["height"]
            sides = {"x-": ([0, 0], [H, 0]), "bottom": ([0, L], [0, 0]), "x+": ([L, L], [0, H])}
            for side, (xs, zs) in sides.items():
                if side not in walls:
                    ax.plot(xs, zs, color="0.3", lw=2.5, solid_capstyle="butt")
        for ob in _obstacles(run):  # 2D: the box and plate obstacles in the x-z plane
            xz = ob.corners()[:, [0, 2]]
            centre = xz.mean(axis=0)
            order = np.argsort(np.arctan2(xz[:, 1] - centre[1], xz[:, 0] - centre[0]))
            ax.fill(xz[order, 0], xz[order, 1], color="0.55", zorder=3)
        self.scatter = None
        spacing = run.scene.get("fluid", {}).get("numerics", {}).get("spacing", 0.0)
        if view.fluid:
            pts, vals = view.fluid[view.frames[0]]
            s = self._marker_area(spacing)
            self.scatter = ax.scatter(
                pts[:, 0], pts[:, 2], c=vals, s=s, cmap="viridis", vmin=view.clim[0],
                vmax=view.clim[1], linewidths=0,
            )  # fmt: skip
            self.fig.colorbar(self.scatter, ax=ax, label=view.colour_label(), shrink=0.8)
        self.lines = {}
        for name, frames in view.shells.items():
            f0 = frames[view.frames[0]]
            order = np.argsort(f0.points[:, 2] if np.ptp(f0.points[:, 2]) else f0.points[:, 0])
            (line,) = ax.plot(f0.points[order, 0], f0.points[order, 2], color="C3", lw=2)
            marks = None
            if view.plastic:  # the yielded nodes, coloured by ε̄p
                marks = ax.scatter(
                    f0.points[:, 0], f0.points[:, 2], c=np.zeros(len(f0.points)), s=12,
                    cmap="inferno", vmin=view.plim[0], vmax=view.plim[1], zorder=3,
                )  # fmt: skip
                self.fig.colorbar(marks, ax=ax, label=_EP, shrink=0.8)
            self.lines[name] = (line, order, f0.points, marks)
        if view.shells:
            ax.text(0.01, 0.01, view.warp_text(), transform=ax.transAxes, fontsize=8)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
        self._limits()
        self.fig.tight_layout()

    def _marker_area(self, spacing: float) -> float:
        """Marker area [pt^2] of about one particle spacing at the axes' scale."""
        self.fig.canvas.draw()
        x0, x1 = self.ax.get_xlim()
        bbox = self.ax.get_window_extent()
        if spacing <= 0 or x1 <= x0:
            return 4.0
        pts_per_m = bbox.width / (x1 - x0) * 72.0 / self.fig.dpi
        return float(np.clip((0.9 * spacing * pts_per_m) ** 2, 1.0, 400.0))

    def _limits(self) -> None:
        run, v = self.v.run, self.v
        xs, zs = [], []
        if run.tank:
            lo, hi = _tank_bounds(run.tank)
            xs += [lo[0], hi[0]]
            zs += [lo[2], hi[2]]
        for pts, _ in v.fluid.values():
            if len(pts):
                xs += [pts[:, 0].min(), pts[:, 0].max()]
                zs += [pts[:, 2].min(), pts[:, 2].max()]
        for frames in v.shells.values():
            for f in frames.values():
                w = f.points + v.scale * f.displacement
                xs += [w[:, 0].min(), w[:, 0].max()]
                zs += [w[:, 2].min(), w[:, 2].max()]
        pad = 0.03 * max(np.ptp(xs), np.ptp(zs), 1e-9)
        self.ax.set_xlim(min(xs) - pad, max(xs) + pad)
        self.ax.set_ylim(min(zs) - pad, max(zs) + pad)

    def image(self, k: int, label: str) -> np.ndarray:
        v = self.v
        if self.scatter is not None:
            pts, vals = v.fluid[k]
            self.scatter.set_offsets(pts[:, [0, 2]])
            self.scatter.set_array(vals)
        for name, (line, order, x0, marks) in self.lines.items():
            f = v.shells[name][k]
            w = x0 + v.scale * f.displacement
            line.set_data(w[order, 0], w[order, 2])
            if marks is not None:
                ep = f.plastic if f.plastic is not None else np.zeros(len(x0))
                yielded = ep > 0
                marks.set_offsets(w[yielded][:, [0, 2]])
                marks.set_array(ep[yielded])
        self.ax.set_title(v.title(k, label), fontsize=10)
        self.fig.canvas.draw()
        return np.asarray(self.fig.canvas.buffer_rgba())[..., :3].copy()

    def close(self) -> None:
        from fsi.io.plots import pyplot

        pyplot().close(self.fig)


def render(
    out_dir: str | Path,
    path: str | Path,
    *,
    time: float | None = None,
    colour: str = "pressure",
    camera: str = "iso",
    size: tuple[int, int] = (800, 600),
    clim: tuple[float, float] | None = None,
) -> Path:
    """One picture of a finished run at the snapshot nearest ``time`` (default: the last);
    ``clim``: the colour range (default: that of the snapshot, 1st to 99th percentile)."""
    run = load_run(out_dir)
    times = run.times
    if not len(times):
        raise ValueError(f"{out_dir}: no particle or shell snapshots to draw")
    k = len(times) - 1 if time is None else int(np.argmin(np.abs(times - time)))
    if clim is not None and not clim[0] < clim[1]:
        raise ValueError(f"colour range {clim}: the low end must be below the high end")
    with View(Snapshots(run, colour, [k], clim), camera=camera, size=size) as view:
        return view.save(k, Path(path))
