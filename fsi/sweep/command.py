"""``fsi sweep SCENE --grid KEY=V1,V2,... [--grid ...] [--set KEY=VALUE] --out DIR``.

Every case of the grids' product runs as an ordinary run folder OUT/<case> on a Dask cluster
(fsi.sweep.cluster); then OUT/sweep.csv, OUT/sweep.json, OUT/sweep.png and OUT/report.html
gather them, and where the grid runs over records (``excitation.record``) the ensemble's
statistics too (OUT/ensemble.csv, ensemble.json, ensemble.png).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from fsi import scene as scenes
from fsi.scene import overrides
from fsi.sweep import ensemble, gather
from fsi.sweep.cases import make_cases, parse_grid
from fsi.sweep.cluster import add_cluster_arguments, batch_cluster, cluster_from_args
from fsi.sweep.execution import run_cases

DESCRIPTION = (
    "Run a scene over the product of grids of its fields, one run folder OUT/<case> per "
    "case on a Dask cluster (a LocalCluster of one single-threaded worker process per core "
    "by default), and gather the cases into OUT/sweep.csv, sweep.json and report.html. "
    "Complete cases are skipped when the sweep is run again; --resume continues stopped ones. "
    "A grid over excitation.record is an ensemble: the median and 16/84 % values of each "
    "response across the records at each intensity, and with --limit the fraction of records "
    "over a limit (OUT/ensemble.csv, ensemble.png)."
)


def add_arguments(p: argparse.ArgumentParser, set_help: str) -> None:
    p.add_argument("scene", type=Path, help="the scene file (TOML)")
    p.add_argument(
        "--grid",
        action="append",
        required=True,
        metavar="KEY=V1,V2,...",
        help="a field and its values (TOML syntax, a bare word is a string; relative paths "
        "from the scene file's folder, as for --set), e.g. excitation.frequency_ratio=0.8,1,1.2; "
        "repeatable: the sweep is the product of the grids",
    )
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help=set_help)
    p.add_argument("--out", type=Path, required=True, help="the sweep's folder")
    p.add_argument(
        "--plot",
        metavar="QUANTITY",
        help="the response plotted against the first grid key: a column of sweep.csv "
        "(default: the first gauge's A_max, else the first probe's peak)",
    )
    p.add_argument(
        "--limit",
        action="append",
        default=[],
        metavar="QUANTITY=VALUE",
        help="ensembles: the fraction of records whose QUANTITY exceeds VALUE at each "
        "intensity, e.g. gauge_right.A_max=0.1 (the freeboard); repeatable",
    )
    p.add_argument(
        "--dry-run",
        action="store_true",
        help="list the cases (and print the batch job script for slurm/pbs); run nothing",
    )
    add_cluster_arguments(p)


def _check_columns(scene: scenes.Scene, plot: str | None, limits: dict) -> None:
    """--plot and --limit name columns the table will have (checked before anything runs)."""
    columns = [f"{p.name}.{stat}" for p in scene.probes for stat in gather.PROBE_STATS]
    for option, name in [("--plot", plot)] + [("--limit", q) for q in limits]:
        if name is not None and name not in columns + ["wall_time_s"]:
            raise scenes.SceneError(
                f"{option} {name!r}: not a response of this scene; one of "
                f"{', '.join(c for c in columns if not c.endswith('t_at_max'))}"
            )


def main(args, quiet: bool = False) -> int:
    """The sweep; returns 0 when every case is complete, 3 when some are not (sweep.csv says
    which and why)."""
    scene = scenes.load(args.scene)
    grids = [parse_grid(g) for g in args.grid]
    limits = dict(ensemble.parse_limit(text) for text in args.limit)
    cases, points = make_cases(scene, grids, fixed=overrides.parse(args.set))
    spec = cluster_from_args(args)
    keys = [k for k, _ in grids]
    record = ensemble.record_key(keys)
    if limits and record is None:
        raise scenes.SceneError("--limit needs a grid over records (--grid excitation.record=...)")
    _check_columns(cases[0].scene, args.plot, limits)
    if args.dry_run:
        for case in cases:
            print(f"{args.out / case.name}")
        if spec.scheduler is None and spec.kind != "local":
            with batch_cluster(spec) as cluster:
                print(cluster.job_script())
        return 0
    results = run_cases(cases, args.out, cluster=spec, resume=args.resume, progress=not quiet)
    out = args.out.resolve()
    table = gather.rows(results, points)
    meta = {
        "scene": str(args.scene),
        "grids": {k: v for k, v in grids},
        "set": overrides.parse(args.set),
        "cluster": dataclasses.asdict(spec),
    }
    gather.write_table(out, table, meta)
    response = args.plot or gather.default_response(table)
    if response is not None and response in table[0]:
        gather.plot_response(table, keys, response, out / "sweep.png")
    if record is not None:
        summary = ensemble.summarise(table, keys, record, limits)
        ensemble.write(out, summary)
        shown = list(limits) or ([response] if response else [])
        ensemble.plot(summary, shown, limits, out / "ensemble.png")
    name = cases[0].scene.name
    page = gather.report(out, f"sweep {name}")
    counts: dict[str, int] = {}
    for row in table:
        counts[row["status"]] = counts.get(row["status"], 0) + 1
    skipped = sum(row["skipped"] for row in table)
    print(
        f"\nsweep {name}: {len(table)} cases, "
        + ", ".join(f"{n} {s}" for s, n in counts.items())
        + (f" ({skipped} done before, skipped)" if skipped else "")
    )
    for row in table:
        if row["error"]:
            print(f"  {row['case']}: {row['status']}: {row['error']}")
    print(f"table: {out}/sweep.csv, {out}/sweep.json; report: {page}")
    return 0 if counts.get("complete", 0) == len(table) else 3
