"""Running the cases of a sweep on a Dask cluster, one ordinary run folder OUT/<name> each.

Before anything is submitted, each case's folder is looked at (on this machine: the folders
must be on a file system the workers share):

    no folder, or an empty one             run it
    summary.json, status complete          skipped (its summary is gathered as it is)
    summary.json, status diverged          skipped: the scene is deterministic, a second run
                                           diverges the same way
    stopped (interrupted, or killed with   --resume: continued from its checkpoint
      no summary)                          (fsi.run.resume), run again where it has none;
                                           otherwise left as it is and recorded "interrupted"
    a run of another scene                 recorded "failed": the folder is not touched

A case that raises (a refused folder, a bad record, a bug, a worker that died) is recorded as
"failed" with its message, and the other cases go on. Each case runs single-threaded: its
scene gets ``fluid.numerics.threads = 1`` (written in its scene.resolved.toml), so a case
gives the same bits wherever it runs.
"""

from __future__ import annotations

import json
import logging
import time
from dataclasses import dataclass
from pathlib import Path

from fsi import scene as scenes
from fsi.sweep.cases import Case
from fsi.sweep.cluster import ClusterSpec, connect

log = logging.getLogger("fsi")

STATUSES = ("complete", "diverged", "interrupted", "failed", "skipped")


@dataclass
class CaseResult:
    name: str
    status: str  # one of STATUSES
    directory: Path
    summary: dict | None  # the run's summary.json; None if it failed before writing one
    error: str | None  # the message of a failed (or left interrupted) case


def single_threaded(scene: scenes.Scene) -> scenes.Scene:
    """The scene with one Numba thread (a worker is one process with one thread)."""
    if scene.has_fluid and scene.fluid.numerics.threads != 1:
        return scene.with_overrides({"fluid.numerics.threads": 1})
    return scene


def read_summary(directory: Path) -> dict | None:
    try:
        return json.loads((directory / "summary.json").read_text())
    except (OSError, ValueError):
        return None


def _state(case: Case, directory: Path, resume: bool) -> CaseResult | str:
    """What to do with a case: "run", "resume", "rerun" (an fsi run killed before its first
    checkpoint: replaced) or its CaseResult when nothing is to be run."""
    from fsi.io import checkpoint, resolved_toml
    from fsi.io.output import read_manifest

    if not directory.exists() or not any(directory.iterdir()):
        return "run"
    if read_manifest(directory) is None:
        return "run"  # not an fsi run: fsi.run.run refuses the folder, and says why
    written = directory / "scene.resolved.toml"
    if written.is_file() and written.read_text() != resolved_toml(case.scene):
        return CaseResult(
            case.name,
            "failed",
            directory,
            None,
            f"{directory} holds a run of another scene (its scene.resolved.toml differs from "
            "this case's): the sweep leaves it; give another --out or move it away",
        )
    summary = read_summary(directory)
    status = summary.get("status") if summary else None
    if status in ("complete", "diverged"):
        return CaseResult(case.name, "skipped", directory, summary, None)
    if resume:
        return "resume" if checkpoint.path_of(directory).is_file() else "rerun"
    where = f" at t = {summary['time']:.6g} s" if summary and "time" in summary else ""
    return CaseResult(
        case.name,
        "interrupted",
        directory,
        summary,
        f"stopped{where}, not resumed: --resume continues it",
    )


def execute(case: Case, directory: Path, action: str) -> CaseResult:
    """Run one case (on a worker): ``action`` is "run", "resume" or "rerun"."""
    from fsi.run import resume, run

    t0 = time.perf_counter()
    try:
        if action == "resume":
            summary = resume(directory)
        else:
            extra = {"observers": case.observers()} if case.observers else {}
            summary = run(case.scene, directory, force=action == "rerun", pictures=False, **extra)
    except Exception as err:  # recorded: one case that fails does not stop the others
        message = f"{type(err).__name__}: {err}"
        log.error("case %s failed after %.1f s: %s", case.name, time.perf_counter() - t0, message)
        return CaseResult(case.name, "failed", directory, read_summary(directory), message)
    return CaseResult(case.name, summary["status"], directory, summary, None)


def run_cases(
    cases: list[Case],
    out_dir: str | Path,
    *,
    cluster: ClusterSpec | None = None,
    resume: bool = False,
    progress: bool = True,
) -> list[CaseResult]:
    """Run ``cases`` on a Dask cluster (None: a LocalCluster, one single-threaded worker
    process per core), each in OUT/<name>; returns their results in the order of ``cases``."""
    from distributed import as_completed
    from tqdm import tqdm

    out_dir = Path(out_dir).resolve()
    names = [c.name for c in cases]
    if len(set(names)) != len(names):
        raise scenes.SceneError(f"two cases named {next(n for n in names if names.count(n) > 1)!r}")
    cases = [Case(c.name, single_threaded(c.scene), c.observers) for c in cases]
    out_dir.mkdir(parents=True, exist_ok=True)
    results: dict[str, CaseResult] = {}
    todo = []
    for case in cases:
        state = _state(case, out_dir / case.name, resume)
        if isinstance(state, CaseResult):
            results[case.name] = state
        else:
            todo.append((case, state))
    if results:
        counts = {s: sum(r.status == s for r in results.values()) for s in STATUSES}
        log.info("sweep: %s; %d to run", _counts(counts), len(todo))
    if todo:
        with connect(cluster or ClusterSpec(), len(todo)) as client:
            futures = {
                client.submit(execute, case, out_dir / case.name, action, pure=False): case
                for case, action in todo
            }
            bar = tqdm(
                as_completed(futures),
                total=len(futures),
                unit="case",
                desc="sweep",
                disable=None if progress else True,
            )
            for future in bar:
                case = futures[future]
                try:
                    result = future.result()
                except Exception as err:  # the worker died (KilledWorker) or the task was lost
                    message = f"{type(err).__name__}: {err}"
                    result = CaseResult(case.name, "failed", out_dir / case.name, None, message)
                results[case.name] = result
                bar.set_postfix_str(f"{case.name}: {result.status}", refresh=False)
    return [results[c.name] for c in cases]


def _counts(counts: dict[str, int]) -> str:
    return ", ".join(f"{n} {s}" for s, n in counts.items() if n)
