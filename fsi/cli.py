"""The ``fsi`` command.

    fsi check SCENE                      validate; print the resolved scene and derived values
    fsi run SCENE [--out DIR] [--force] [--quick] [--set KEY=VALUE ...]
    fsi study NAME [ARGS ...]            a refinement or validation study (fsi/studies/NAME.py)
    fsi bench sph [ARGS ...]             throughput figures as JSON

Exit codes: 0 success, 2 bad scene or arguments, 3 a part that is not available yet,
130 interrupted (the output written so far is whole).
"""

from __future__ import annotations

import argparse
import importlib
import logging
import pkgutil
import sys
import tomllib
from pathlib import Path

from fsi import __version__, studies
from fsi import scene as scenes
from fsi.io import OutputExistsError, resolved_toml

log = logging.getLogger("fsi")

BENCHES = {"sph": "sph_bench"}


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="fsi", description="Fluid-structure interaction of liquid-filled structures."
    )
    p.add_argument("--version", action="version", version=f"fsi {__version__}")
    p.add_argument(
        "-v", "--verbose", action="count", default=0, help="more log output (-vv: debug)"
    )
    p.add_argument(
        "-q", "--quiet", action="store_true", help="warnings and errors only, no progress bar"
    )
    sub = p.add_subparsers(dest="command", required=True)

    c = sub.add_parser("check", help="validate a scene and print its derived values")
    c.add_argument("scene", type=Path)
    c.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override a field"
    )

    r = sub.add_parser("run", help="run a scene")
    r.add_argument("scene", type=Path)
    r.add_argument(
        "--out", type=Path, help="output directory (default: [output] directory or runs/NAME)"
    )
    r.add_argument("--force", action="store_true", help="overwrite an existing output directory")
    r.add_argument("--quick", action="store_true", help="a short, coarse smoke run")
    r.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override a field"
    )

    names = sorted(m.name for m in pkgutil.iter_modules(studies.__path__))
    s = sub.add_parser("study", help="a refinement or validation study", add_help=False)
    s.add_argument("name", help=f"one of: {', '.join(names) or '(none installed)'}")
    s.add_argument("args", nargs=argparse.REMAINDER)

    b = sub.add_parser("bench", help="speed figures", add_help=False)
    b.add_argument("name", choices=sorted(BENCHES))
    b.add_argument("args", nargs=argparse.REMAINDER)
    return p


def _overrides(pairs: list[str]) -> dict:
    """--set fluid.numerics.spacing=0.01 -> {"fluid.numerics.spacing": 0.01} (TOML value syntax)."""
    result = {}
    for pair in pairs:
        key, sep, text = pair.partition("=")
        if not sep or not key:
            raise scenes.SceneError(f"--set {pair!r}: expected KEY=VALUE, e.g. scene.duration=2.0")
        try:
            result[key.strip()] = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            result[key.strip()] = text  # a bare word: a string
    return result


def _load(args) -> scenes.Scene:
    scene = scenes.load(args.scene)
    return scene.with_overrides(_overrides(args.set)) if args.set else scene


def _check(args) -> int:
    scene = _load(args)
    print(resolved_toml(scene), end="")
    d = scene.derived
    parts = ["fluid (SPH)"] if scene.has_fluid else []
    parts += ["structure (FEM)"] if scene.has_structure else []
    parts += ["coupling"] if scene.is_coupled else []
    print(f"\n# {scene.name}: {scene.dimension}D, {' + '.join(parts)}")
    if scene.has_fluid:
        print(f"#   smoothing length h       = {d.h:.6g} m")
        print(f"#   sound speed c0           = {d.c0:.6g} m/s   (Tait B = {d.B:.6g} Pa, γ = 7)")
        print(f"#   time step at rest        ≈ {d.dt_estimate:.4g} s")
        print(f"#   particles                = {d.n_fluid} fluid + ≈{d.n_boundary} boundary")
        print(
            f"#   particle mass            = {d.mass:.6g} kg{'/m' if scene.dimension == 2 else ''}"
        )
        print(f"#   first sloshing frequency = {d.f1:.3f} Hz  (ω² = g k tanh(kH), k = π/L)")
    if scene.excitation.kind == "harmonic":
        e = scene.excitation
        print(
            f"#   excitation               = {e.amplitude:.4g} m/s² at {e.frequency:.4g} Hz"
            f" along {e.direction}"
        )
    for sh in scene.shells:
        size = {
            "cylinder": f"R = {sh.radius} m, H = {sh.height} m",
            "cylindrical_panel": f"R = {sh.radius} m, H = {sh.height} m, {sh.angle} deg",
            "hemisphere": f"R = {sh.radius} m",
        }.get(sh.kind, f"{sh.lx} x {sh.ly} m")
        print(
            f"#   shell {sh.name!r}: {sh.kind} {size}, t = {sh.thickness} m,"
            f" {len(sh.loads)} load(s)"
        )
    return 0


def _run(args) -> int:
    from fsi.run import NotAvailableError, default_output, quick_variant, run

    scene = _load(args)
    if args.quick:
        scene = quick_variant(scene)
    out = args.out or default_output(scene)
    log.info("running %s -> %s", scene.name, out)
    try:
        summary = run(scene, out, force=args.force, progress=not args.quiet)
    except NotAvailableError as err:
        print(f"fsi: not available yet: {err}", file=sys.stderr)
        return 3
    print(f"\n{scene.name}: {summary['status']} in {summary['wall_time_s']:.1f} s wall time")
    for name, st in summary.get("probes", {}).items():
        extra = f", A_max = {st['A_max']:.4g}" if "A_max" in st else ""
        print(
            f"  {name}: min {st['min']:.5g}, max {st['max']:.5g}"
            f" at t = {st['t_at_max']:.3g} s{extra}"
        )
    print(
        f"results: {out}/summary.json, {out}/probes.csv; plots: {out}/plots/;"
        f" ParaView: {out}/particles/particles.pvd"
        if scene.has_fluid
        else f"results: {out}/summary.json; ParaView: {out}/shell/"
    )
    return 130 if summary["status"] == "interrupted" else 0


def _module_main(module: str, argv: list[str]) -> int:
    try:
        mod = importlib.import_module(f"fsi.studies.{module}")
    except ModuleNotFoundError as err:
        if err.name != f"fsi.studies.{module}":
            raise
        names = sorted(m.name for m in pkgutil.iter_modules(studies.__path__))
        print(f"fsi: no study {module!r}; available: {', '.join(names)}", file=sys.stderr)
        return 2
    return int(mod.main(argv) or 0)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    level = logging.WARNING if args.quiet else (logging.DEBUG if args.verbose > 1 else logging.INFO)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    try:
        if args.command == "check":
            return _check(args)
        if args.command == "run":
            return _run(args)
        if args.command == "study":
            return _module_main(args.name, args.args)
        return _module_main(BENCHES[args.name], args.args)
    except scenes.SceneError as err:
        print(f"fsi: error: {err}", file=sys.stderr)
        return 2
    except OutputExistsError as err:
        print(f"fsi: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("fsi: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
