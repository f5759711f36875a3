"""What the studies share: the seed scenes they build on, running their cases, and reading a
case's run folder back.

A study is a set of cases (a name, a scene, the observers that measure it) run through
`fsi.run.run`, i.e. through the one time loop `fsi.driver.drive`, each into an ordinary run
folder OUT/<name> (scene.resolved.toml, probes.csv, summary.json with the observers' results),
followed by the study's own arithmetic on what the cases measured.

The studies' seed scene, the paper's deformable tank, is package data (fsi/studies/
deformable_tank.toml, read with `fsi.scene.load`): the package finds it wherever it is
installed, not by a path into the repository; tests/test_studies_common.py keeps it identical
to scenes/deformable_tank.toml, the copy a user runs.
"""

from __future__ import annotations

from contextlib import contextmanager
from pathlib import Path

from fsi import scene as scenes


def shipped_scene(name: str, overrides: dict | None = None) -> scenes.Scene:
    """A scene the studies ship as package data (fsi/studies/<name>.toml, the copy of
    scenes/<name>.toml), with dotted ``overrides`` (`Scene.with_overrides`)."""
    from importlib.resources import as_file, files

    with as_file(files("fsi.studies") / f"{name}.toml") as path:
        scene = scenes.load(path)
    return scene.with_overrides(overrides) if overrides else scene


def paper_tank(overrides: dict | None = None) -> scenes.Scene:
    """The paper's deformable tank (5.0 × 5.5 × 8.0 m, 4 m of water, the two Table 1 walls),
    with dotted ``overrides``."""
    return shipped_scene("deformable_tank", overrides)


def tip_history(folder: Path):
    """(t, tip_x, tip_y) from a run's probes.csv: the free end of a wet part."""
    import numpy as np

    data = np.genfromtxt(Path(folder) / "probes.csv", delimiter=",", names=True)
    return data["t"], data["tip_x"], data["tip_y"]


def write_tip_histories(out: Path, series: dict) -> None:
    """OUT/history_NAME.csv (t, tip_x, tip_y) for each case NAME of ``series``
    ({name: (t, x, y)}, from `tip_history`)."""
    from fsi.io.atomic import write_csv

    for name, (t, x, y) in series.items():
        write_csv(out / f"history_{name}.csv", list(zip(t, x, y, strict=True)),
                  header=["t", "tip_x", "tip_y"])  # fmt: skip


def case(name: str, scene: scenes.Scene, observers=None):
    """A study's case (`fsi.sweep.Case`): its particle snapshots only at the start and the end
    (the study measures with its observers), ``observers()`` building them on the worker."""
    from fsi.sweep import Case

    return Case(name, scene.with_overrides({"output.interval": scene.duration}), observers)


def run_cases(cases, args) -> list:
    """Run a study's cases on the sweep (`fsi.sweep.run_cases`: a Dask cluster, one
    single-threaded worker per case, as the study's cluster options and --resume say), each an
    ordinary run folder OUT/<name>; a complete one is read again instead of repeated. Returns
    their `fsi.sweep.CaseResult`s."""
    from fsi import sweep

    cluster = sweep.cluster_from_args(args)
    return sweep.run_cases(cases, args.out, cluster=cluster, resume=args.resume, progress=False)


def run(cases, args) -> list[dict]:
    """The summaries of the cases (`run_cases`, `summaries`)."""
    return summaries(run_cases(cases, args))


def summaries(results) -> list[dict]:
    """The summaries of cases that all ran to their end (complete, or diverged: a result);
    a case that failed or was stopped is an error that names it and says why."""
    bad = [r for r in results if r.status not in ("complete", "diverged", "skipped")]
    if bad:
        lines = "; ".join(f"{r.name}: {r.status} ({r.error})" for r in bad)
        raise RuntimeError(f"{len(bad)} of {len(results)} cases did not finish: {lines}")
    return [r.summary for r in results]


def write_tables(out: Path, name: str, data: dict, rows: list | None = None) -> None:
    """A study's results: OUT/<name>.json (everything) and, given its table ``rows``,
    OUT/<name>.csv."""
    from fsi.io.atomic import write_csv, write_json

    write_json(Path(out) / f"{name}.json", data)
    if rows is not None:
        write_csv(Path(out) / f"{name}.csv", rows)


@contextmanager
def figure(path: Path, *grid: int, **subplots):
    """A study's figure: yields the axes of ``pyplot().subplots(*grid, **subplots)`` (the
    figure is ``ax.figure``); laid out and written as PNG at ``path`` (atomically,
    `fsi.io.plots.save_figure`) when the block ends, closed unwritten if it fails."""
    from fsi.io.plots import pyplot, save_figure

    fig, axes = pyplot().subplots(*grid, **subplots)
    try:
        yield axes
    except BaseException:
        pyplot().close(fig)
        raise
    fig.tight_layout()
    save_figure(fig, path)


def zero_phase(x, dt: float, corner: float, btype: str = "low"):
    """``x`` sampled every ``dt`` through a 4th-order Butterworth low- or high-pass (``btype``)
    of ``corner`` [Hz], run forwards and backwards (zero phase; scipy's filtfilt, its ends
    extended by odd reflection, so a record whose ends are not at rest needs no taper: the
    histories of the studies. A ground-motion record, which starts and ends at rest, is
    filtered by `fsi.motion.processing.band_pass`, zero-padded)."""
    from scipy.signal import butter, filtfilt

    b, a = butter(4, corner / (0.5 / dt), btype)
    return filtfilt(b, a, x)


def numbers(kind=float):
    """An argparse ``type``: a comma list of numbers of ``kind`` ("0.8,1,1.2")."""

    def parse(text: str) -> list:
        return [kind(x) for x in text.split(",") if x.strip()]

    parse.__name__ = f"comma list of {kind.__name__}"
    return parse


def study_parser(module: str, quick: str | None = None, out: str | None = None, cases=False,
                 prog: str | None = None):  # fmt: skip
    """The options every study has: ``fsi study NAME`` (or ``prog``) with the first line of its
    docstring, ``--out`` (default runs/<name>, or ``out``), given its help ``--quick``, and for
    a study that runs cases on the sweep its cluster options (`fsi.sweep.add_cluster_arguments`)."""
    import argparse
    import sys

    name = module.rsplit(".", 1)[-1]
    doc = sys.modules[module].__doc__ or name
    ap = argparse.ArgumentParser(prog=prog or f"fsi study {name}", description=doc.split("\n")[0])
    ap.add_argument("--out", type=Path, default=Path(out or "runs/" + name.replace("_", "-")))
    if quick is not None:
        ap.add_argument("--quick", action="store_true", help=quick)
    if cases:
        from fsi import sweep

        sweep.add_cluster_arguments(ap)
    return ap
