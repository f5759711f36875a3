"""Sweeps: many independent runs of one scene on a Dask cluster, gathered into one table.

cases.py      the grids over scene fields, their product and the case names
cluster.py    where the cases run: LocalCluster, a scheduler, SLURM/PBS (dask-jobqueue)
execution.py  run_cases: skip what is complete, resume what was stopped, record failures
gather.py     sweep.csv, sweep.json and report.html with the sweep's plot
ensemble.py   statistics across records: median, 16/84 %, the fraction over a limit
command.py    ``fsi sweep``
"""

from fsi.sweep.cases import Case, make_cases, parse_grid
from fsi.sweep.cluster import ClusterSpec, add_cluster_arguments, cluster_from_args
from fsi.sweep.execution import CaseResult, run_cases

__all__ = [
    "Case",
    "CaseResult",
    "ClusterSpec",
    "add_cluster_arguments",
    "cluster_from_args",
    "make_cases",
    "parse_grid",
    "run_cases",
]
