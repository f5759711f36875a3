"""report.html (fsi.io.report) and the shell series that the pictures read.

A small dynamic plate (the real ShellSolver through the runner, which makes the pictures at the
end) and the synthetic hydrostatic run of test_render: the shell series opens with meshio and
holds the displacement the probe read; the renders show the warped shell in the displacement
colour map; the report parses as HTML, is self-contained and names every probe and plot.
"""

from __future__ import annotations

import base64
import copy
import io
import json
from html.parser import HTMLParser

import meshio
import numpy as np
import pytest
from conftest import PLATE
from PIL import Image
from test_render import map_fraction, write_run

from fsi import run as runner
from fsi import scene as scenes
from fsi.io import read_pvd
from fsi.io.plots import probe_plots
from fsi.io.render import load_run
from fsi.io.report import make_pictures, study_report

# the shared plate (conftest.PLATE) in Newmark dynamics under a step load, snapshots every 2 steps
PLATE_DYNAMIC = copy.deepcopy(PLATE)
PLATE_DYNAMIC["scene"] = {"name": "plate_dyn", "dimension": 3, "duration": 0.02}
PLATE_DYNAMIC["shell"][0].update(
    nx=4, ny=4, edges={e: "simply_supported" for e in ("x0", "x1", "y0", "y1")}
)
PLATE_DYNAMIC["load"] = [{"kind": "uniform", "pressure": 1000.0, "time": "step"}]
PLATE_DYNAMIC["structure"] = {"numerics": {"analysis": "dynamic", "time_step": 0.002}}
PLATE_DYNAMIC["output"] = {"interval": 0.004}


class Page(HTMLParser):
    """Collects the text of tags, the images' sources and every link a page makes."""

    def __init__(self):
        super().__init__()
        self.stack, self.text, self.images, self.links = [], {}, [], []

    def handle_starttag(self, tag, attrs):
        self.stack.append(tag)
        a = dict(attrs)
        if tag == "img":
            self.images.append(a["src"])
        self.links += [a[k] for k in ("href", "src") if k in a and tag != "img"]

    def handle_endtag(self, tag):
        while self.stack and self.stack.pop() != tag:
            pass

    def handle_data(self, data):
        if self.stack:
            self.text.setdefault(self.stack[-1], []).append(data)


def parse(path) -> Page:
    page = Page()
    page.feed(path.read_text())
    page.close()
    return page


@pytest.fixture(scope="module")
def plate_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("plate") / "out"
    summary = runner.run(scenes.from_dict(PLATE_DYNAMIC), out)
    return out, summary


def test_shell_series_opens_with_meshio_and_holds_the_probed_displacement(plate_run):
    out, summary = plate_run
    series = read_pvd(out / "shell" / "plate.pvd")
    assert [t for t, _ in series] == pytest.approx([0.0, 0.004, 0.008, 0.012, 0.016, 0.02])
    probes = np.loadtxt(out / "probes.csv", delimiter=",", skiprows=1)
    for t, path in series:
        mesh = meshio.read(path)
        assert mesh.cells[0].type == "quad" and len(mesh.cells[0].data) == 16  # nx = ny = 4
        centre = int(np.argmin(np.linalg.norm(mesh.points - [0.5, 0.5, 0.0], axis=1)))
        u = mesh.point_data["displacement"]
        row = int(np.argmin(np.abs(probes[:, 0] - t)))
        # the probe reads the same field at the same node (solver.probe_values): equal, to the
        # 9 significant digits of probes.csv
        assert u[centre, 2] == pytest.approx(probes[row, 1], rel=1e-8, abs=1e-15)
    # a simply supported plate: the edges do not move (to round-off); the centre moves most
    mesh = meshio.read(series[2][1])
    mag = np.linalg.norm(mesh.point_data["displacement"], axis=1)
    assert mag.max() > 0 and mag[centre] == pytest.approx(mag.max())
    edge = np.isclose(mesh.points[:, 0], 0.0)
    assert np.abs(mesh.point_data["displacement"][edge, 2]).max() < 1e-12 * mag.max()


def test_plate_renders_show_the_warped_shell_in_the_displacement_colours(plate_run):
    out, summary = plate_run
    pictures = summary["pictures"]
    assert pictures["errors"] == []
    peak = next(r for r in pictures["renders"] if "peak" in r)  # the probe's largest |u|
    img = np.asarray(Image.open(out / peak).convert("RGB"))
    assert img.shape == (600, 800, 3)
    assert map_fraction(img, "plasma", 0.75, 1.0) > 0.005  # the centre: near max |u|
    assert map_fraction(img, "plasma", 0.0, 0.25) > 0.005  # the supported edges: |u| = 0
    gif = Image.open(out / pictures["animation"])
    assert gif.n_frames == 6 and gif.size[0] <= 480


def test_run_report_is_self_contained_and_names_every_probe_and_plot(plate_run, tmp_path):
    for out in (plate_run[0], _fluid_run_with_plots(tmp_path)):
        run = load_run(out)
        page = parse(out / "report.html")
        cells = " ".join(page.text.get("td", []))
        captions = " ".join(page.text.get("figcaption", []))
        for probe in run.scene["probe"]:
            assert probe["name"] in cells, probe["name"]
        plots = sorted(p.name for p in (out / "plots").glob("*.png"))
        assert plots, "the run wrote no plots"
        for plot in plots:
            assert plot in captions, plot
        summary = json.loads((out / "summary.json").read_text())
        for caption in summary["pictures"]["captions"].values():  # "label: t = ... s"
            assert caption in captions, caption
        n_images = len(plots) + len(summary["pictures"]["renders"]) + 1  # + the animation
        assert len(page.images) == n_images
        assert all(src.startswith("data:image/") for src in page.images)  # embedded
        assert page.links == []  # nothing outside the page
        for src in page.images:  # each embedded image decodes
            Image.open(io.BytesIO(base64.b64decode(src.split(",", 1)[1]))).verify()
        headings = page.text["h2"]
        for h in ("Probes", "Plots", "Renders", "Animation", "Scene (resolved)", "Software"):
            assert h in headings, h
        assert "numpy" in cells and "Wall time and cost split" in headings


def _fluid_run_with_plots(tmp_path):
    out = write_run(tmp_path / "fluid", 3)
    run = load_run(out)
    rows = np.c_[run.probes["t"], run.probes["gauge_a"], run.probes["p_bottom"]].tolist()
    scene = scenes.load(out / "scene.resolved.toml")
    probe_plots(rows, scene.probes, out / "plots", scene.tank.fill_depth)
    make_pictures(out, size=(160, 120), quiet=True)
    return out


def test_report_is_written_even_when_drawing_fails(tmp_path, monkeypatch):
    out = write_run(tmp_path / "out", 3)
    monkeypatch.setenv("PYTHONPATH", "/nonexistent")  # still finds fsi: make_pictures adds it
    pictures = make_pictures(out, size=(64, 48), camera="no-such-camera", quiet=True)
    assert pictures["renders"] == [] and any("camera" in e for e in pictures["errors"])
    page = parse(out / "report.html")
    assert any("Pictures incomplete" in t for t in page.text.get("p", []))


def test_study_report_puts_the_figures_first(tmp_path):
    from fsi.io.atomic import write_csv, write_json
    from fsi.io.plots import pyplot, save_figure

    plt = pyplot()
    for name in ("a_table_view", "error_vs_cost"):
        fig, ax = plt.subplots(figsize=(2, 2))
        ax.plot([1, 2], [2, 1])
        save_figure(fig, tmp_path / f"{name}.png", dpi=40)
    write_csv(tmp_path / "rows.csv", [{"n": 2, "error": 0.1}, {"n": 4, "error": 0.025}])
    write_json(tmp_path / "result.json", {"rate": 2.0})
    page = parse(study_report(tmp_path, "demo"))
    assert page.text["figcaption"] == ["error_vs_cost.png", "a_table_view.png"]
    assert "0.025" in page.text["td"] and "rows.csv" in page.text["h2"]
