"""fsi sweep: grids and case names, and run_cases on a LocalCluster of tiny runs (a 2D tank of
300 particles for a few hundredths of a second): complete cases skipped, a failed and a
diverged case recorded while the others finish, an interrupted case resumed to the bytes of
the uninterrupted run, the gathered table equal to the runs' own summaries."""

from __future__ import annotations

import copy
import csv
import json
import signal

import pytest
from conftest import RIGID_2D

from fsi import cli
from fsi import scene as scenes
from fsi.io import toml_writer
from fsi.sweep import Case, ClusterSpec, make_cases, parse_grid, run_cases
from fsi.sweep.cases import case_name, grid_points
from fsi.sweep.cluster import batch_cluster
from fsi.sweep.execution import single_threaded


def _tiny(duration=0.03, **changes):
    """The conftest tank cut to L = 0.4 m at dx = 0.02 m: 300 fluid particles."""
    data = copy.deepcopy(RIGID_2D)
    data["scene"]["duration"] = duration
    data["tank"]["length"] = 0.4
    data["probe"][0]["position"] = [0.39, 0.0, 0.0]
    data["probe"][1]["position"] = [0.2, 0.0, 0.03]
    data["output"] = {"interval": 0.01}
    for key, value in changes.items():
        node = data
        *head, last = key.split(".")
        for part in head:
            node = node.setdefault(part, {})
        node[last] = value
    return scenes.from_dict(data)


def _file(tmp_path, scene):
    path = tmp_path / "tiny.toml"
    path.write_text(toml_writer.dumps(scenes.to_dict(scene)))
    return path


TWO = ClusterSpec(workers=2)


# ---- grids and names (no cluster) ------------------------------------------------------------


def test_grid_values_in_toml_syntax():
    assert parse_grid("excitation.frequency_ratio=0.8, 1,1.25") == (
        "excitation.frequency_ratio",
        [0.8, 1, 1.25],
    )
    # a list keeps its commas; a bare word is a string
    key, values = parse_grid("probe.0.position=[0.5, 0, 0.1],[0.7,0,0.1]")
    assert values == [[0.5, 0, 0.1], [0.7, 0, 0.1]]
    assert parse_grid("excitation.record=a.csv,'b c.csv'")[1] == ["a.csv", "b c.csv"]
    for bad in ("excitation.frequency_ratio", "=1,2", "a.b=1,,2", "a.b=1,1"):
        with pytest.raises(scenes.SceneError, match="--grid"):
            parse_grid(bad)


def test_grid_product_and_names():
    grids = [("excitation.frequency_ratio", [0.8, 1.2]), ("excitation.record_scale", [0.5, 1])]
    points = grid_points(grids)
    # the product, the first grid varying slowest
    assert [tuple(p.values()) for p in points] == [(0.8, 0.5), (0.8, 1), (1.2, 0.5), (1.2, 1)]
    assert case_name(points[0]) == "frequency_ratio-0.8__record_scale-0.5"
    # a file is named by its stem; two keys with the same last part by their whole path
    assert case_name({"excitation.record": "records/el_centro.csv"}) == "record-el_centro"
    assert case_name({"a.scale": 1, "b.scale": 2}) == "a_scale-1__b_scale-2"
    with pytest.raises(scenes.SceneError, match="given twice"):
        grid_points([("a.b", [1]), ("a.b", [2])])


def test_cases_are_validated_before_anything_runs():
    cases, points = make_cases(_tiny(), [parse_grid("excitation.frequency_ratio=0.8,1.2")])
    assert [c.name for c in cases] == ["frequency_ratio-0.8", "frequency_ratio-1.2"]
    f1 = cases[0].scene.derived.f1
    assert cases[1].scene.excitation.frequency == pytest.approx(1.2 * f1)
    with pytest.raises(scenes.SceneError, match="case spacing--1.*fluid.numerics.spacing"):
        make_cases(_tiny(), [parse_grid("fluid.numerics.spacing=-1")])
    # --set goes into every case with its grid values: valid together, not alone
    at_rest = _tiny(excitation={"kind": "none"})
    harmonic = {"excitation.kind": "harmonic", "excitation.amplitude": 0.1}
    ratios = [parse_grid("excitation.frequency_ratio=0.8,1.2")]
    cases, _ = make_cases(at_rest, ratios, fixed=harmonic)
    assert [c.scene.excitation.amplitude for c in cases] == [0.1, 0.1]
    assert cases[1].scene.excitation.frequency == pytest.approx(1.2 * f1)
    with pytest.raises(scenes.SceneError, match="also a --grid key"):
        make_cases(at_rest, ratios, fixed={**harmonic, "excitation.frequency_ratio": 1.0})


def test_slurm_job_script():
    """There is no SLURM here: the job script dask-jobqueue would submit is checked instead."""
    spec = ClusterSpec(kind="slurm", cores=4, memory="16GB", walltime="01:30:00", queue="short")
    with batch_cluster(spec) as cluster:
        script = cluster.job_script()
    assert "#SBATCH -t 01:30:00" in script and "#SBATCH -p short" in script
    assert "#SBATCH --cpus-per-task=4" in script
    assert "export NUMBA_NUM_THREADS=1" in script
    assert "--nworkers 4" in script and "--nthreads 1" in script  # 4 single-threaded workers
    with pytest.raises(ValueError, match="--memory"):
        ClusterSpec(kind="pbs")


# ---- running cases ---------------------------------------------------------------------------


def test_failed_and_diverged_cases_are_recorded_while_the_others_finish(tmp_path):
    base = _tiny()
    foreign = tmp_path / "out" / "refused" / "notes.txt"
    foreign.parent.mkdir(parents=True)
    foreign.write_text("not an fsi run")
    cases = [
        Case("ok", base),
        # Δt falls below 0.99 of its estimate at rest within the first steps (fsi.guard)
        Case("diverges", base.with_overrides({"fluid.numerics.dt_floor": 0.99})),
        Case("refused", base),  # its folder holds someone else's file
    ]
    results = {r.name: r for r in run_cases(cases, tmp_path / "out", cluster=TWO, progress=False)}
    assert results["ok"].status == "complete"
    assert json.loads((tmp_path / "out/ok/summary.json").read_text())["status"] == "complete"
    assert results["diverges"].status == "diverged"
    assert results["diverges"].summary["diverged"]["reason"] == "dt_collapse"
    assert results["refused"].status == "failed" and results["refused"].summary is None
    assert "OutputError" in results["refused"].error
    assert foreign.read_text() == "not an fsi run"  # never touched


def test_complete_cases_are_skipped(tmp_path):
    out = tmp_path / "out"
    first, _ = make_cases(_tiny(), [parse_grid("excitation.amplitude=0.2,0.4")])
    assert [r.status for r in run_cases(first, out, cluster=TWO, progress=False)] == [
        "complete"
    ] * 2
    stamp = {c.name: (out / c.name / "probes.csv").stat().st_mtime_ns for c in first}
    more, _ = make_cases(_tiny(), [parse_grid("excitation.amplitude=0.2,0.4,0.6")])
    results = run_cases(more, out, cluster=ClusterSpec(workers=1), progress=False)
    assert [r.status for r in results] == ["skipped", "skipped", "complete"]
    assert results[0].summary["status"] == "complete"  # the earlier run's summary, gathered
    assert {c: (out / c / "probes.csv").stat().st_mtime_ns for c in stamp} == stamp
    # a folder holding a run of another scene is refused, not overwritten
    other, _ = make_cases(_tiny(duration=0.02), [parse_grid("excitation.amplitude=0.2")])
    (r,) = run_cases(other, out, cluster=ClusterSpec(workers=1), progress=False)
    assert r.status == "failed" and "another scene" in r.error
    assert (out / r.name / "probes.csv").stat().st_mtime_ns == stamp[r.name]


def test_interrupted_case_is_resumed_to_the_uninterrupted_bytes(tmp_path, monkeypatch):
    """Reference: the same case run without a stop (the checkpoint makes a resumed run repeat
    the uninterrupted one bit for bit at one thread, fsi.io.checkpoint)."""
    from fsi import signals
    from fsi.run import run

    scene = single_threaded(_tiny(duration=0.05))
    (whole,) = run_cases([Case("c", scene)], tmp_path / "ref", cluster=TWO, progress=False)
    assert whole.status == "complete"

    calls = {"n": 0}

    def stop_after_20_steps():
        calls["n"] += 1
        return signal.SIGTERM if calls["n"] >= 20 else None

    monkeypatch.setattr(signals, "requested", stop_after_20_steps)
    stopped = run(scene, tmp_path / "out" / "c", pictures=False)
    monkeypatch.undo()
    assert stopped["status"] == "interrupted" and stopped["time"] < 0.05

    # a case killed before its first checkpoint: an fsi run folder without a summary
    run(scene, tmp_path / "out" / "k", pictures=False)
    (tmp_path / "out/k/summary.json").unlink()

    both = [Case("c", scene), Case("k", scene)]
    left = run_cases(both, tmp_path / "out", cluster=TWO, progress=False)
    assert [r.status for r in left] == ["interrupted"] * 2 and "--resume" in left[0].error
    done = run_cases(both, tmp_path / "out", cluster=TWO, resume=True, progress=False)
    assert [r.status for r in done] == ["complete"] * 2
    assert done[0].summary["time"] == whole.summary["time"]
    reference = (tmp_path / "ref/c/probes.csv").read_bytes()
    assert (tmp_path / "out/c/probes.csv").read_bytes() == reference  # resumed
    assert (tmp_path / "out/k/probes.csv").read_bytes() == reference  # run again


def test_fsi_sweep_gathers_one_table(tmp_path, capsys):
    path = _file(tmp_path, _tiny())
    out = tmp_path / "sweep"
    argv = ["-q", "sweep", str(path), "--out", str(out), "--workers", "2"]
    argv += ["--grid", "excitation.frequency_ratio=0.8,1.2", "--grid", "excitation.amplitude=0.3"]
    argv += ["--set", "scene.duration=0.02"]
    assert cli.main(argv) == 0
    assert "2 cases, 2 complete" in capsys.readouterr().out
    with open(out / "sweep.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    table = json.loads((out / "sweep.json").read_text())
    assert [r["case"] for r in rows] == [
        "frequency_ratio-0.8__amplitude-0.3",
        "frequency_ratio-1.2__amplitude-0.3",
    ]
    assert table["grids"] == {
        "excitation.frequency_ratio": [0.8, 1.2],
        "excitation.amplitude": [0.3],
    }
    for row, entry in zip(rows, table["cases"], strict=True):
        summary = json.loads((out / row["case"] / "summary.json").read_text())
        assert summary["time"] == pytest.approx(0.02, abs=1e-3)  # --set reached every case
        assert row["status"] == entry["status"] == "complete" and row["skipped"] == "False"
        assert float(row["excitation.frequency_ratio"]) == entry["excitation.frequency_ratio"]
        for probe, st in summary["probes"].items():
            assert float(row[f"{probe}.max"]) == st["max"] == entry[f"{probe}.max"]
            assert entry[f"{probe}.peak"] == max(abs(st["max"]), abs(st["min"]))
        assert entry["gauge_right.A_max"] == summary["probes"]["gauge_right"]["A_max"]
        assert entry["wall_time_s"] == summary["wall_time_s"]
    page = (out / "report.html").read_text()
    assert "sweep.png" in page and "data:image/png;base64" in page


def test_dry_run_lists_the_cases_and_the_job_script(tmp_path, capsys):
    path = _file(tmp_path, _tiny())
    argv = ["sweep", str(path), "--out", str(tmp_path / "s"), "--dry-run"]
    argv += ["--grid", "excitation.frequency_ratio=0.8,1.2", "--grid", "excitation.amplitude=0.3"]
    assert cli.main(argv + ["--cluster", "pbs", "--cores", "2", "--memory", "4GB"]) == 0
    out = capsys.readouterr().out
    assert str(tmp_path / "s" / "frequency_ratio-1.2__amplitude-0.3") in out
    assert "#PBS" in out and "--nthreads 1" in out
    assert not (tmp_path / "s").exists()  # nothing run, nothing written
    assert cli.main(argv + ["--cluster", "slurm"]) == 2  # no --memory: refused, named
    assert "--memory" in capsys.readouterr().err
    assert cli.main(argv + ["--plot", "gauge_right.maximum"]) == 2  # before anything runs
    assert "not a response of this scene; one of gauge_right.max" in capsys.readouterr().err


def test_cases_through_a_running_scheduler(tmp_path):
    """--scheduler ADDRESS: the sweep connects to a scheduler it did not start and leaves it
    running (here one of a LocalCluster; benchmarks/sweep_scaling.py starts `dask scheduler`
    and `dask worker` processes)."""
    from distributed import Client

    from fsi.sweep.cluster import local_cluster

    cases, _ = make_cases(_tiny(duration=0.02), [parse_grid("excitation.amplitude=0.2")])
    with local_cluster(1) as cluster:
        spec = ClusterSpec(scheduler=cluster.scheduler_address)
        (r,) = run_cases(cases, tmp_path / "out", cluster=spec, progress=False)
        assert r.status == "complete" and r.summary["time"] == pytest.approx(0.02, abs=1e-3)
        with Client(cluster.scheduler_address) as client:  # still there, its worker too
            assert len(client.scheduler_info()["workers"]) == 1
