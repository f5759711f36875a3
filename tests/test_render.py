"""Pictures of a finished run (fsi.io.render, fsi.io.animation), made at small size off-screen.

The runs are written with the real writers (fsi.io.RunOutput) from data whose content is known:
a hydrostatic block of water (p = ρ g (H - z), so the pressure colours span the whole map from
the surface to the bottom), boundary particles around it, and an elevation gauge whose maximum
is at a chosen snapshot. The 3D pictures are drawn in a child process (make_pictures: VTK cannot
render in this process once DOLFINx is imported) and checked on the files: image size, the
colour map's pixels, the frame count.
"""

from __future__ import annotations

import subprocess
import sys
import types

import numpy as np
import pytest
from PIL import Image

from fsi import scene as scenes
from fsi.io import PvdSeries, RunOutput
from fsi.io.animation import ffmpeg, frame_indices, frame_rate, write_mp4
from fsi.io.render import (
    Snapshots,
    View,
    _round_scale,
    fluid_frame,
    key_instants,
    load_run,
    warp_scale,
)
from fsi.io.report import make_pictures

RHO, G, DX = 1000.0, 9.81, 0.025
L, W, H, FILL = 0.4, 0.2, 0.3, 0.15
TIMES = [0.0, 0.1, 0.2, 0.3, 0.4]
PEAK = 2  # the gauge's maximum is at TIMES[PEAK] + 0.01


def _scene(dim: int) -> scenes.Scene:
    return scenes.from_dict(
        {
            "scene": {"name": f"block{dim}d", "dimension": dim, "duration": TIMES[-1]},
            "tank": {"length": L, "width": W if dim == 3 else 0.0, "height": H, "fill_depth": FILL},
            "fluid": {"density": RHO, "numerics": {"spacing": DX}},
            "probe": [
                {"name": "gauge_a", "kind": "elevation", "position": [0.39, W / 2, 0.0]},
                {"name": "p_bottom", "kind": "pressure", "position": [0.2, W / 2, 0.01]},
            ],
            "output": {"interval": 0.1},
        }
    )


def _particles(dim: int, t: float):
    """A lattice of fluid particles (hydrostatic pressure, the surface tilted by t) and two
    layers of boundary particles below the bottom."""
    xs = np.arange(DX / 2, L, DX)
    ys = np.arange(DX / 2, W, DX) if dim == 3 else np.array([0.0])
    zs = np.arange(DX / 2, FILL, DX)
    X, Y, Z = (a.ravel() for a in np.meshgrid(xs, ys, zs, indexing="ij"))
    Z = Z * (1.0 + 0.5 * t * (X - L / 2) / L)
    fluid = np.c_[X, Y, Z]
    bx, by, bz = np.meshgrid(xs, ys, [-DX / 2, -3 * DX / 2], indexing="ij")
    wall = np.c_[bx.ravel(), by.ravel(), bz.ravel()]
    points = np.r_[fluid, wall]
    n_f, n_b = len(fluid), len(wall)
    pressure = np.r_[RHO * G * (FILL - Z), np.full(n_b, 1e6)]  # walls: far off the map
    fields = {
        "velocity": np.c_[np.full(n_f + n_b, t), np.zeros((n_f + n_b, 2))],
        "density": np.full(n_f + n_b, RHO),
        "pressure": pressure,
        "kind": np.r_[np.zeros(n_f, np.int32), np.ones(n_b, np.int32)],
    }
    return points, fields


def write_run(directory, dim: int):
    """A finished run on disk, as the runner leaves it."""
    scene = _scene(dim)
    out = RunOutput(directory, scene)
    for t in np.arange(0.0, TIMES[-1] + 1e-9, 0.01):
        gauge = FILL + 0.01 * np.exp(-(((t - TIMES[PEAK] - 0.01) / 0.05) ** 2))
        out.probe_row(t, {"gauge_a": gauge, "p_bottom": RHO * G * FILL})
        if any(abs(t - ts) < 1e-9 for ts in TIMES):
            out.particles(t, *_particles(dim, t))
    out.finish({"status": "complete", "model": "fluid", "dimension": dim})
    return directory


def _chroma(rgb: np.ndarray) -> np.ndarray:
    """(r, g) / (r + g + b): the colour without its brightness, which the lighting changes."""
    rgb = np.asarray(rgb, dtype=float)
    return rgb[..., :2] / np.maximum(rgb.sum(axis=-1, keepdims=True), 1.0)


def map_fraction(img: np.ndarray, cmap: str, lo: float = 0.0, hi: float = 1.0) -> float:
    """Fraction of the pixels above the colour bars (the bottom 12 % of a 3D render) whose
    colour is one of the map's colours in [lo, hi] (chromaticity within 0.03; grey, white and
    black pixels, max - min channel < 30, never count)."""
    img = img[: int(0.88 * img.shape[0])]
    px = img.reshape(-1, 3).astype(float)
    px = px[np.ptp(px, axis=1) > 30]
    import matplotlib

    lut = matplotlib.colormaps[cmap](np.linspace(lo, hi, 64))[:, :3] * 255
    d = np.linalg.norm(_chroma(px)[:, None, :] - _chroma(lut)[None, :, :], axis=2).min(axis=1)
    return float(np.sum(d < 0.03)) / (img.shape[0] * img.shape[1])


@pytest.fixture(scope="module")
def run3d(tmp_path_factory):
    out = write_run(tmp_path_factory.mktemp("run3d") / "out", 3)
    return out, make_pictures(out, size=(240, 180), quiet=True)


def test_key_instants_are_the_peak_triplet_between_initial_and_final(tmp_path):
    run = load_run(write_run(tmp_path / "out", 2))
    picks = key_instants(run)
    assert [k for _, k in picks] == [0, PEAK - 1, PEAK, PEAK + 1, len(TIMES) - 1]
    assert picks[2][0] == "gauge_a max" and picks[0][0] == "initial"
    assert picks[1][0] == "gauge_a before" and picks[3][0] == "gauge_a after"


def test_fluid_frame_keeps_the_fluid_particles_only(tmp_path):
    run = load_run(write_run(tmp_path / "out", 3))
    points, values = fluid_frame(run.particles[0][1], "pressure")
    n_fluid = int((np.arange(DX / 2, L, DX).size) * np.arange(DX / 2, W, DX).size * 6)
    assert len(points) == n_fluid and values.max() < 1e5  # no boundary particle (p = 1e6)
    _, speed = fluid_frame(run.particles[3][1], "speed")
    assert np.allclose(speed, TIMES[3])  # |velocity| = t


def test_warp_scale_is_a_round_number_drawing_a_tenth_of_the_size():
    class F:
        points = np.array([[0.0, 0, 0], [2.0, 1, 0]])
        displacement = np.array([[0, 0, 0.0], [0, 0, 4e-4]])

    scale, umax = warp_scale([F()])
    assert umax == pytest.approx(4e-4)
    assert scale == 500.0  # 0.1 * 2 m / 4e-4 m = 500, a round number already
    assert _round_scale(370.0) == 200.0 and _round_scale(99.0) == 50.0
    F.displacement = np.array([[0, 0, 0.0], [0, 0, 1.0]])  # large: drawn as it is
    assert warp_scale([F()])[0] == 1.0


def test_3d_renders_show_the_pressure_map_at_the_requested_size(run3d):
    out, pictures = run3d
    assert pictures["errors"] == []
    assert [p.split("/")[1][:2] for p in pictures["renders"]] == ["00", "01", "02", "03", "04"]
    assert "gauge_a_max" in pictures["renders"][2]
    for name in pictures["renders"]:
        img = np.asarray(Image.open(out / name).convert("RGB"))
        assert img.shape == (180, 240, 3), name
        # hydrostatic pressure spans the map: its dark (surface) and bright (bottom) ends show
        assert map_fraction(img, "viridis", 0.0, 0.25) > 0.002, name
        assert map_fraction(img, "viridis", 0.75, 1.0) > 0.002, name


def test_a_deformable_wall_is_drawn_warped_in_the_displacement_colours(tmp_path):
    """A [[wall]] on x-: its shell series (as ShellSeries writes it) replaces the rigid face; it
    bulges out by t * 1 mm * sin(pi y / W) sin(pi z / H), so it is all |u| = 0 at first."""
    out = write_run(tmp_path / "out", 3)
    with open(out / "scene.resolved.toml", "a") as f:
        f.write('\n[[wall]]\nside = "x-"\nthickness = 0.01\n')
    ys, zs = np.meshgrid(np.linspace(0, W, 9), np.linspace(0, H, 7), indexing="ij")
    points = np.c_[np.zeros(ys.size), ys.ravel(), zs.ravel()]
    i = np.arange(ys.size).reshape(ys.shape)
    quads = np.c_[i[:-1, :-1].ravel(), i[1:, :-1].ravel(), i[1:, 1:].ravel(), i[:-1, 1:].ravel()]
    series = PvdSeries(out / "shell", "x-")
    for t in TIMES:
        bulge = 1e-3 * t * np.sin(np.pi * points[:, 1] / W) * np.sin(np.pi * points[:, 2] / H)
        u = np.c_[-bulge, np.zeros_like(bulge), np.zeros_like(bulge)]
        series.add(t, points, {"displacement": u}, cells=[("quad", quads)])
    pictures = make_pictures(out, size=(240, 180), quiet=True)
    assert pictures["errors"] == []

    def reddish(name):  # plasma's upper half (magenta to yellow), seen through: red leads
        img = np.asarray(Image.open(out / name).convert("RGB")).astype(int)
        img = img[: int(0.88 * img.shape[0])]  # above the colour bars
        return float(np.mean(img[..., 0] - np.maximum(img[..., 1], img[..., 2]) > 30))

    # viridis, the tank's faces and the text have no such colour: only the bulging wall does
    assert reddish(pictures["renders"][0]) == 0.0  # t = 0: |u| = 0 everywhere, dark blue
    assert reddish(pictures["renders"][-1]) > 0.002


def test_animation_has_a_frame_a_snapshot_with_the_time_on_it(run3d):
    out, pictures = run3d
    gif = Image.open(out / pictures["animation"])
    assert gif.n_frames == len(TIMES) == pictures["frames"]
    assert gif.size == (240, 180)
    gif.seek(0)
    first = np.asarray(gif.convert("RGB")).copy()
    gif.seek(1)
    second = np.asarray(gif.convert("RGB"))
    title = (slice(0, 18), slice(0, 240))  # the title "... t = 0.000 s" changes
    assert np.any(first[title] != second[title])
    assert map_fraction(second, "viridis") > 0.01


def test_summary_records_the_pictures_and_their_cost(run3d):
    import json

    out, pictures = run3d
    summary = json.loads((out / "summary.json").read_text())
    assert summary["pictures"]["renders"] == pictures["renders"]
    assert set(summary["pictures"]["time_s"]) >= {"renders", "animation", "report", "total"}


def test_2d_view_draws_the_fluid_with_the_colour_map(tmp_path):
    run = load_run(write_run(tmp_path / "out", 2))
    with View(Snapshots(run, "pressure"), size=(320, 200)) as view:
        img = view.image(PEAK, "max")
    assert img.shape == (200, 320, 3)
    assert map_fraction(img, "viridis", 0.0, 0.25) > 0.002
    assert map_fraction(img, "viridis", 0.75, 1.0) > 0.002


def test_frames_are_evenly_spaced_and_keep_the_ends():
    assert frame_indices(5, 10) == [0, 1, 2, 3, 4]
    idx = frame_indices(1001, 120)
    assert len(idx) == 120 and idx[0] == 0 and idx[-1] == 1000
    assert frame_rate(np.arange(0, 10, 0.1)) == pytest.approx(10.0)
    assert frame_rate(np.arange(0, 1, 0.01)) == 12.0 and frame_rate(np.arange(0, 99, 1.0)) == 4.0


def test_fsi_render_draws_another_time_field_and_camera(run3d, tmp_path):
    out, _ = run3d
    png = tmp_path / "speed.png"
    cmd = [sys.executable, "-m", "fsi.cli", "render", str(out), "--time", "0.29"]
    cmd += ["--field", "speed", "--camera", "20,30", "--size", "200x150", "--png", str(png)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    img = np.asarray(Image.open(png).convert("RGB"))
    assert img.shape == (150, 200, 3)
    assert map_fraction(img, "viridis") > 0.01  # speed = t: one colour, but on the map
    bad = subprocess.run(cmd[:5] + ["--camera", "sideways"], capture_output=True, text=True)
    assert bad.returncode == 2 and "camera 'sideways'" in bad.stderr
    # a given colour range is the one drawn: speed = t = 0.29 everywhere sits at 0.3 of the map
    # in 0..0.97 (blue-teal), at its high end in -10..0.29 (yellow)
    for rng, end, other in (
        ("0,0.97", (0.2, 0.4), (0.9, 1.0)),
        ("-10,0.29", (0.9, 1.0), (0.2, 0.4)),
    ):
        done = subprocess.run(cmd + [f"--range={rng}"], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        img = np.asarray(Image.open(png).convert("RGB"))
        assert map_fraction(img, "viridis", *end) > 10 * map_fraction(img, "viridis", *other), rng
    flipped = subprocess.run(cmd + ["--range=5,1"], capture_output=True, text=True)
    assert flipped.returncode == 2 and "low end must be below" in flipped.stderr


def test_view_refuses_3d_in_a_process_with_dolfinx(tmp_path, monkeypatch):
    run = load_run(write_run(tmp_path / "out", 3))
    monkeypatch.setitem(sys.modules, "dolfinx.cpp", types.ModuleType("dolfinx.cpp"))
    with pytest.raises(RuntimeError, match="child process"):
        View(Snapshots(run, "pressure", [0]), size=(64, 48))


def test_side_view_leaves_out_the_walls_behind_and_in_front_of_the_water(tmp_path, monkeypatch):
    from fsi.io import plots

    x, z = np.meshgrid(np.linspace(0.05, 0.95, 10), np.linspace(0.05, 0.45, 5))
    fluid = np.c_[x.ravel(), np.full(x.size, 0.25), z.ravel()]
    bx, bz = np.meshgrid(np.linspace(0, 1, 20), np.linspace(0, 1, 20))
    back = np.c_[bx.ravel(), np.full(bx.size, -0.05), bz.ravel()]  # y < 0: behind the water
    front = back + [0, 0.6, 0]  # y > the water's
    bottom = np.c_[bx.ravel(), np.full(bx.size, 0.25), np.full(bx.size, -0.05)]  # in its plane
    points = np.r_[fluid, back, front, bottom]
    kinds = np.r_[np.zeros(len(fluid)), np.ones(3 * len(back))]
    drawn = {}

    def keep(fig, path, dpi=120):  # the figure's boundary scatter, before it is saved
        drawn["walls"] = fig.axes[0].collections[0].get_offsets()
        return plots.pyplot().close(fig)

    monkeypatch.setattr(plots, "save_figure", keep)
    plots.particle_side_view(points, {"pressure": points[:, 2], "kind": kinds}, 0.0, tmp_path)
    assert np.allclose(drawn["walls"], bottom[:, [0, 2]])  # the bottom only


@pytest.mark.skipif(ffmpeg() is None, reason="no MP4 encoder (ffmpeg, or the video extra)")
def test_mp4_holds_every_frame_at_the_frame_rate(tmp_path):
    frames = [np.full((48, 63, 3), 40 * k, dtype=np.uint8) for k in range(5)]  # odd width
    path = write_mp4(tmp_path / "a.mp4", frames, 5.0, ffmpeg())
    probe = subprocess.run([ffmpeg(), "-i", str(path)], capture_output=True, text=True).stderr
    assert "h264" in probe and "64x48" in probe and "5 fps" in probe  # padded to even
    assert "Duration: 00:00:01.00" in probe  # 5 frames at 5 fps
