"""Where the cases of a sweep run: a Dask cluster, chosen on the command line.

    local (default)   distributed.LocalCluster: one worker process per core, one thread each
    --scheduler ADDR  any running Dask scheduler (``dask scheduler``, ``dask worker ADDR``)
    --cluster slurm   SLURM or PBS batch jobs through dask-jobqueue: each job of ``--cores``
    --cluster pbs     cores runs as many single-threaded worker processes

Independent runs scale better as processes than as threads: each case holds its own particle
arrays and Numba's thread pool would only contend for the same cores, so every worker is one
process with one thread, and Numba and OpenMP are held to one thread in it
(``NUMBA_NUM_THREADS=1`` before Numba loads; a case's scene also says ``threads = 1``, see
fsi.sweep.execution).
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import sys
from collections.abc import Iterator
from dataclasses import dataclass

#: the environment of every worker process: one thread for Numba, OpenMP and BLAS
WORKER_ENV = {
    "NUMBA_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
}

KINDS = ("local", "slurm", "pbs")


@dataclass(frozen=True)
class ClusterSpec:
    """The cluster a sweep runs on (see the module docstring)."""

    kind: str = "local"  # local | slurm | pbs; ignored when ``scheduler`` is given
    workers: int | None = None  # worker processes; None: one per core (local), one per case
    scheduler: str | None = None  # the address of a running scheduler, tcp://host:8786
    cores: int = 1  # per batch job (slurm/pbs): that many single-threaded workers a job
    memory: str | None = None  # per batch job, "16GB"
    walltime: str | None = None  # per batch job, "01:00:00"
    queue: str | None = None  # the batch queue (SLURM partition)
    account: str | None = None  # the batch account (project)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"cluster kind {self.kind!r}: one of {', '.join(KINDS)}")
        if self.workers is not None and self.workers < 1:
            raise ValueError(f"workers = {self.workers}: at least 1")
        if self.cores < 1:
            raise ValueError(f"cores = {self.cores}: at least 1")
        if self.kind != "local" and self.scheduler is None and not self.memory:
            raise ValueError(f"--cluster {self.kind} needs --memory (per job, e.g. 16GB)")


def add_cluster_arguments(parser: argparse.ArgumentParser) -> None:
    """The options every sweep and study takes for where its cases run."""
    g = parser.add_argument_group("where the cases run (Dask)")
    g.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="worker processes, one thread each (default: one per core on the local "
        "cluster; for slurm/pbs the number of workers asked for, default one per case)",
    )
    g.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a running Dask scheduler (tcp://host:8786) with its workers, e.g. from "
        "`dask scheduler` and `NUMBA_NUM_THREADS=1 dask worker ADDRESS --nthreads 1`",
    )
    g.add_argument(
        "--cluster",
        choices=KINDS,
        default="local",
        help="local: a LocalCluster on this machine (default); slurm, pbs: batch jobs "
        "through dask-jobqueue (--cores, --memory, --walltime, --queue, --account)",
    )
    g.add_argument("--cores", type=int, default=1, help="cores per batch job (slurm/pbs)")
    g.add_argument("--memory", help="memory per batch job (slurm/pbs), e.g. 16GB")
    g.add_argument("--walltime", help="wall time per batch job (slurm/pbs), e.g. 01:00:00")
    g.add_argument("--queue", help="batch queue or partition (slurm/pbs)")
    g.add_argument("--account", help="batch account or project (slurm/pbs)")
    g.add_argument(
        "--resume",
        action="store_true",
        help="continue the cases that were stopped (from their checkpoint; a case killed "
        "before it wrote one is run again); complete cases are skipped in any case",
    )


def cluster_from_args(args) -> ClusterSpec:
    """The ClusterSpec of the options :func:`add_cluster_arguments` added."""
    try:
        return ClusterSpec(
            kind=args.cluster,
            workers=args.workers,
            scheduler=args.scheduler,
            cores=args.cores,
            memory=args.memory,
            walltime=args.walltime,
            queue=args.queue,
            account=args.account,
        )
    except ValueError as err:
        from fsi.scene import SceneError

        raise SceneError(str(err)) from None


def batch_cluster(spec: ClusterSpec):
    """A dask-jobqueue SLURMCluster or PBSCluster: ``cores`` single-threaded workers a job."""
    import dask_jobqueue

    cls = {"slurm": dask_jobqueue.SLURMCluster, "pbs": dask_jobqueue.PBSCluster}[spec.kind]
    prologue = [f"export {k}={v}" for k, v in WORKER_ENV.items()]
    return cls(
        cores=spec.cores,
        processes=spec.cores,  # one process per core, so one thread per worker
        memory=spec.memory,
        walltime=spec.walltime,
        queue=spec.queue,
        account=spec.account,
        job_script_prologue=prologue,
        silence_logs="error",
        scheduler_options={"dashboard_address": ":0"},  # any free port
    )


@contextlib.contextmanager
def _script_not_rerun() -> Iterator[None]:
    """Hide the path of the ``__main__`` script while worker processes start.

    The workers are started by multiprocessing's spawn method, which runs the parent's main
    script again in each child (as ``__mp_main__``); a script without an ``if __name__ ==
    "__main__"`` guard, such as a literate demo, would then run itself once more in every
    worker. A worker needs nothing from that script (the case function is
    fsi.sweep.execution.execute; functions of the script travel by value, cloudpickle), and
    without ``__main__.__file__`` spawn does not re-run it."""
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    if path is None or getattr(main, "__spec__", None) is not None:
        yield  # an interactive session, or ``python -m module``: re-imported by name, guarded
        return
    del main.__file__
    try:
        yield
    finally:
        main.__file__ = path


def local_cluster(workers: int | None):
    """A LocalCluster of single-threaded worker processes (one per usable core by default)."""
    from distributed import LocalCluster

    from fsi.threads import usable_cores

    with _script_not_rerun():
        return LocalCluster(
            n_workers=workers or usable_cores(),
            threads_per_worker=1,
            processes=True,
            env=WORKER_ENV,
            scheduler_port=0,
            dashboard_address=":0",  # any free port: several sweeps on one machine
            silence_logs=logging.ERROR,
        )


def _main_thread_imports():
    """A distributed.WorkerPlugin that imports gmsh on the worker's main thread when the worker
    starts: gmsh installs a SIGINT handler on import, which Python allows only there, and a
    case runs on a worker's task thread (a shell or a coupled tank would fail at its first
    import)."""
    from distributed import WorkerPlugin

    class MainThreadImports(WorkerPlugin):
        name = "fsi-main-thread-imports"

        def setup(self, worker) -> None:
            import dolfinx.io.gmshio  # noqa: F401  (imports gmsh)

    return MainThreadImports()


@contextlib.contextmanager
def connect(spec: ClusterSpec, cases: int) -> Iterator:
    """A distributed.Client on the cluster of ``spec``, closed (and a cluster it started shut
    down) on leaving."""
    from distributed import Client

    if spec.scheduler is not None:
        with Client(spec.scheduler) as client:
            client.register_plugin(_main_thread_imports())
            yield client
        return
    if spec.kind == "local":
        cluster = local_cluster(spec.workers)
    else:
        cluster = batch_cluster(spec)
        cluster.scale(n=spec.workers or cases)
    with cluster, Client(cluster) as client:
        client.register_plugin(_main_thread_imports())
        yield client
