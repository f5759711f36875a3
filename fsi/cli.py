"""The ``fsi`` command.

    fsi check SCENE                      validate; print the resolved scene and derived values
    fsi run SCENE [--out DIR] [--force] [--quick] [--set KEY=VALUE ...]
    fsi view OUT [--size WxH] [--field F] [--camera C]
                                         the renders, the animation and report.html again
    fsi render OUT [--time T] [--field F] [--camera C] [--size WxH] [--png FILE]
                                         one picture of a finished run at another time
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

    from fsi.io.render import CAMERAS, FIELDS

    looks = argparse.ArgumentParser(add_help=False)
    looks.add_argument("out", type=Path, help="a finished run's output directory")
    looks.add_argument("--field", default="pressure", choices=FIELDS, help="colour by")
    looks.add_argument(
        "--camera", default="iso", help=f"{', '.join(CAMERAS)} or AZIMUTH,ELEVATION (degrees)"
    )
    looks.add_argument("--size", type=_size, default=(800, 600), help="WIDTHxHEIGHT pixels")
    sub.add_parser(
        "view", parents=[looks], help="make the renders, the animation and report.html again"
    )
    one = sub.add_parser("render", parents=[looks], help="one picture of a finished run")
    one.add_argument("--time", type=float, help="s; the nearest snapshot (default: the last)")
    one.add_argument("--png", type=Path, help="the file (default: OUT/renders/view_...png)")

    names = sorted(m.name for m in pkgutil.iter_modules(studies.__path__))
    s = sub.add_parser("study", help="a refinement or validation study", add_help=False)
    s.add_argument("name", help=f"one of: {', '.join(names) or '(none installed)'}")
    s.add_argument("args", nargs=argparse.REMAINDER)

    b = sub.add_parser("bench", help="speed figures", add_help=False)
    b.add_argument("name", choices=sorted(BENCHES))
    b.add_argument("args", nargs=argparse.REMAINDER)
    return p


def _size(text: str) -> tuple[int, int]:
    w, sep, h = text.lower().partition("x")
    try:
        size = (int(w), int(h))
    except ValueError:
        size = (0, 0)
    if not sep or not all(16 <= n <= 4096 for n in size):
        raise argparse.ArgumentTypeError(f"{text!r}: WIDTHxHEIGHT, 16 to 4096 pixels each")
    return size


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
        print(
            f"#   shell {sh.name!r}: {sh.kind} {sh.lx} x {sh.ly} m, t = {sh.thickness} m,"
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
    if "pictures" in summary:
        _print_pictures(out, summary["pictures"])
    return 130 if summary["status"] == "interrupted" else 0


def _print_pictures(out: Path, pictures: dict) -> None:
    gif = ""
    if pictures.get("animation"):
        kb = pictures["gif_bytes"] / 1e3
        gif = f", {out}/{pictures['animation']} ({pictures['frames']} frames, {kb:.0f} kB)"
        gif += f" and {out}/{pictures['mp4']}" if pictures.get("mp4") else ""
    print(
        f"pictures: {out}/renders/ ({len(pictures['renders'])}){gif};"
        f" report: {out}/{pictures['report']} ({pictures['time_s']['total']:.1f} s)"
    )
    for err in pictures.get("errors", []):
        print(f"fsi: pictures incomplete: {err}", file=sys.stderr)


def _view(args) -> int:
    from fsi.io.render import load_run
    from fsi.io.report import make_pictures

    try:
        load_run(args.out)  # a clear message when OUT is not a run's output
    except FileNotFoundError as err:
        print(f"fsi: error: {err}", file=sys.stderr)
        return 2
    pictures = make_pictures(
        args.out, size=args.size, colour=args.field, camera=args.camera, quiet=True
    )
    _print_pictures(args.out, pictures)
    return 1 if pictures["errors"] else 0


def _render(args) -> int:
    from fsi.io.render import render

    default = f"view_{'last' if args.time is None else f'{args.time:g}s'}_{args.field}.png"
    path = args.png or args.out / "renders" / default
    try:
        made = render(
            args.out, path, time=args.time, colour=args.field, camera=args.camera, size=args.size
        )
    except (FileNotFoundError, ValueError) as err:  # not a run, no snapshots, a bad camera
        print(f"fsi: error: {err}", file=sys.stderr)
        return 2
    print(made)
    return 0


def _study(name: str, argv: list[str]) -> int:
    """A study, then its report.html when it was given an --out folder."""
    code = _module_main(name, argv)
    out = next((Path(a.split("=", 1)[1]) for a in argv if a.startswith("--out=")), None)
    if "--out" in argv[:-1]:
        out = Path(argv[argv.index("--out") + 1])
    if code == 0 and out is not None and out.is_dir():
        from fsi.io.report import study_report

        print(f"report: {study_report(out, name)}")
    return code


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


def _logging(verbose: int, quiet: bool) -> None:
    """fsi's own log at INFO (-q: WARNING, -vv: DEBUG); everything else at WARNING (-v: INFO).

    The others are kept out by a filter on the handler, not by the root logger's level: the
    compiler lines of FFCx's JIT are logged to the root logger by distutils, which sets the
    root logger's level itself (``distutils.log.set_verbosity``)."""
    debug = verbose > 1
    own = logging.WARNING if quiet else (logging.DEBUG if debug else logging.INFO)
    other = logging.DEBUG if debug else (logging.INFO if verbose and not quiet else logging.WARNING)

    def keep(record: logging.LogRecord) -> bool:
        mine = record.name == "fsi" or record.name.startswith("fsi.")
        return record.levelno >= (own if mine else other)

    logging.basicConfig(level=min(own, other), format="%(levelname)s %(name)s: %(message)s")
    for handler in logging.getLogger().handlers:
        handler.addFilter(keep)
    logging.getLogger("fsi").setLevel(own)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    _logging(args.verbose, args.quiet)
    try:
        if args.command == "check":
            return _check(args)
        if args.command == "run":
            return _run(args)
        if args.command == "view":
            return _view(args)
        if args.command == "render":
            return _render(args)
        if args.command == "study":
            return _study(args.name, args.args)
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
