"""Soak run: does a long run stay flat? A 3D tank run (``fsi run``, one thread) for a given
wall time with a checkpoint every minute, its resident memory (RSS), open file descriptors and
threads sampled from /proc while it runs; then SIGTERM (a clean stop: checkpoint, summary).

    python benchmarks/soak.py --minutes 30 --out benchmarks/results/soak

prints a table (one row a minute), writes ``soak.json`` (every sample and the verdict),
``soak.csv`` and ``soak.png`` to OUT, and exits 1 when memory or open files grow.

Growth criterion: the first ``--warmup`` minutes are left out (Numba's compilation, the first
neighbour lists and snapshot buffers); over the rest, a least-squares slope of RSS against
wall time above ``--max-slope`` MB/min, or RSS at the end more than ``--max-growth`` MB
above its value after the warm-up, is growth; open files must come back to the same count
between writes (the largest count after the warm-up no more than at its end plus the
transient of one write).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _proc(pid: int) -> dict:
    status = {}
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            key, _, value = line.partition(":")
            status[key] = value.split()
    fds = len(os.listdir(f"/proc/{pid}/fd"))
    return {
        "rss_mb": int(status["VmRSS"][0]) / 1024,
        "fds": fds,
        "threads": int(status["Threads"][0]),
    }


def _sim_time(csv: Path) -> float | None:
    try:
        with open(csv, "rb") as f:
            f.seek(0, os.SEEK_END)
            f.seek(max(0, f.tell() - 4096))
            last = f.read().splitlines()[-1]
        return float(last.split(b",")[0])
    except (OSError, IndexError, ValueError):
        return None


def _slope(ts: list[float], ys: list[float]) -> float:
    n = len(ts)
    if n < 2:
        return 0.0
    mt, my = sum(ts) / n, sum(ys) / n
    den = sum((t - mt) ** 2 for t in ts)
    return sum((t - mt) * (y - my) for t, y in zip(ts, ys, strict=True)) / den if den else 0.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--minutes", type=float, default=30.0, help="wall time of the run")
    ap.add_argument("--scene", default=str(ROOT / "scenes" / "rigid_tank.toml"))
    ap.add_argument("--spacing", type=float, default=0.025, help="fluid.numerics.spacing")
    ap.add_argument("--interval", type=float, default=0.25, help="output.interval (s simulated)")
    ap.add_argument("--checkpoint", type=float, default=1.0, help="minutes between checkpoints")
    ap.add_argument("--sample", type=float, default=10.0, help="seconds between samples")
    ap.add_argument("--warmup", type=float, default=3.0, help="minutes left out of the verdict")
    ap.add_argument("--max-slope", type=float, default=0.5, help="MB/min of RSS tolerated")
    ap.add_argument("--max-growth", type=float, default=20.0, help="MB of RSS tolerated")
    ap.add_argument("--run-dir", type=Path, default=Path("/tmp/fsi-soak-run"))
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "soak")
    args = ap.parse_args(argv)

    fsi = Path(sys.executable).with_name("fsi")
    cmd = [str(fsi), "-q", "run", args.scene, "--out", str(args.run_dir), "--force"]
    cmd += ["--set", f"fluid.numerics.spacing={args.spacing}", "--set", "fluid.numerics.threads=1"]
    cmd += ["--set", "scene.duration=100000.0", "--set", f"output.interval={args.interval}"]
    cmd += ["--set", f"output.checkpoint_interval={args.checkpoint}"]
    cmd += ["--ignore-memory", "--ignore-disk"]  # stopped after --minutes, long before either
    env = {**os.environ, "NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    load0 = os.getloadavg()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    ckpt = args.run_dir / "checkpoint" / "state.npz"
    samples, t0, last_row = [], time.perf_counter(), -1.0
    print(f"{' '.join(cmd)}\nload average at start: {load0[0]:.2f}")
    print(f"{'min':>6} {'RSS MB':>8} {'fds':>5} {'thr':>4} {'sim t s':>8} {'ckpts':>5} {'load':>5}")
    ckpt_mtime, checkpoints = None, 0
    while proc.poll() is None:
        wall = time.perf_counter() - t0
        if wall >= 60 * args.minutes:
            break
        try:
            s = _proc(proc.pid)
        except (OSError, KeyError):
            break
        try:
            m = ckpt.stat().st_mtime
            if m != ckpt_mtime:
                ckpt_mtime, checkpoints = m, checkpoints + 1
        except OSError:
            pass
        s.update(wall_s=wall, sim_time_s=_sim_time(args.run_dir / "probes.csv"),
                 checkpoints=checkpoints, load=os.getloadavg()[0])  # fmt: skip
        samples.append(s)
        if wall - last_row >= 60 or not samples[:-1]:
            last_row = wall
            sim = s["sim_time_s"]
            print(f"{wall / 60:6.1f} {s['rss_mb']:8.1f} {s['fds']:5d} {s['threads']:4d} "
                  f"{sim if sim is not None else float('nan'):8.3f} {checkpoints:5d} "
                  f"{s['load']:5.2f}", flush=True)  # fmt: skip
        time.sleep(args.sample)
    fd_targets = []
    if proc.poll() is None:
        try:
            fd_dir = f"/proc/{proc.pid}/fd"
            fd_targets = sorted(os.readlink(f"{fd_dir}/{fd}") for fd in os.listdir(fd_dir))
        except OSError:
            pass
        proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=1800)
    steady = [s for s in samples if s["wall_s"] >= 60 * args.warmup]
    ts = [s["wall_s"] / 60 for s in steady]
    rss = [s["rss_mb"] for s in steady]
    fds = [s["fds"] for s in steady]
    verdict = {
        "rss_slope_mb_per_min": _slope(ts, rss),
        "rss_after_warmup_mb": rss[0] if rss else None,
        "rss_end_mb": rss[-1] if rss else None,
        "rss_max_mb": max(rss) if rss else None,
        "fds_after_warmup": fds[0] if fds else None,
        "fds_end": fds[-1] if fds else None,
        "fds_max": max(fds) if fds else None,
    }
    grows = bool(rss) and (
        verdict["rss_slope_mb_per_min"] > args.max_slope
        or rss[-1] - rss[0] > args.max_growth
        or max(fds) > fds[-1] + 2
        or fds[-1] > fds[0]
    )
    verdict["grows"] = grows
    summary = {}
    try:
        summary = json.loads((args.run_dir / "summary.json").read_text())
    except (OSError, ValueError):
        pass
    record = {
        "command": cmd,
        "minutes": args.minutes,
        "load_at_start": load0,
        "load_at_end": os.getloadavg(),
        "exit_code": proc.returncode,
        "stderr_tail": err.decode(errors="replace")[-2000:],
        "run": {k: summary.get(k) for k in ("status", "time", "steps", "particles", "checkpoints")},
        "fd_targets_before_stop": fd_targets,
        "verdict": verdict,
        "samples": samples,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "soak.json").write_text(json.dumps(record, indent=1) + "\n")
    keys = ["wall_s", "rss_mb", "fds", "threads", "sim_time_s", "checkpoints", "load"]
    lines = [",".join(keys)] + [",".join(str(s[k]) for k in keys) for s in samples]
    (args.out / "soak.csv").write_text("\n".join(lines) + "\n")
    _plot(samples, args.out / "soak.png", args.warmup)
    print(f"exit code {proc.returncode}; run: {record['run']}")
    print("verdict:", json.dumps(verdict))
    print(f"wrote {args.out}/soak.json, soak.csv, soak.png")
    return 1 if grows else 0


def _plot(samples, path: Path, warmup: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = [s["wall_s"] / 60 for s in samples]
    fig, ax = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    ax[0].plot(t, [s["rss_mb"] for s in samples], "b.-")
    ax[0].set_ylabel("RSS [MB]")
    ax[1].plot(t, [s["fds"] for s in samples], "r.-")
    ax[1].set_ylabel("open files")
    ax[1].set_xlabel("wall time [min]")
    for a in ax:
        a.axvline(warmup, color="0.6", ls=":")
        a.grid(alpha=0.3)
    ax[0].set_title("fsi run, 3D tank, one thread: memory and open files")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
