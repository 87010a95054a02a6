"""The ``noisefx`` command line: the only place that prints for users and sets exit codes.

Exit codes: 0 success, 2 bad input or a missing system requirement (one line on stderr, no
traceback), 1 an internal error (e.g. a shader that fails to compile), 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from noisefx import __version__
from noisefx.capture import CaptureError, Terminated
from noisefx.cli import report as report_cli
from noisefx.cli.common import UsageError
from noisefx.gl.context import BACKENDS, ContextError, create_headless, gl_limits
from noisefx.gl.shaders import ShaderError
from noisefx.scene.config import SceneError, apply_sets, bundled_scenes, load_scene, with_overrides

DEFAULT_SCENE = "sky"


class _Parser(argparse.ArgumentParser):
    """argparse that reports errors as a single line (no usage dump) and exits 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def _parse_size(text: str) -> tuple[int, int]:
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise argparse.ArgumentTypeError(f"size must be WIDTHxHEIGHT like 256x144, got {text!r}")
    return int(parts[0]), int(parts[1])


def _non_negative(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def _positive(text: str) -> int:
    value = _non_negative(text)
    if value == 0:
        raise argparse.ArgumentTypeError("must be >= 1")
    return value


def _fps(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def _add_scene_options(p: argparse.ArgumentParser, size_help: str) -> None:
    """--size/--seed/--fps/--set: scene overrides, validated like the scene file."""
    p.add_argument("--size", type=_parse_size, metavar="WxH", help=size_help)
    p.add_argument("--seed", type=_non_negative, metavar="N", help="override render.seed "
                   "(every pass derives its own seed from it)")
    p.add_argument("--fps", type=_fps, metavar="F", help="override render.fps (the fixed clock "
                   "and the simulation step 1/F)")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="SECTION.KEY=V",
                   help="override any scene key, e.g. --set sky.sun_size=2 (repeatable; the "
                   "value is read as TOML, else as a string; same checks as the file)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="noisefx", description="GPU Perlin/simplex noise effects: "
                     "render scenes headless or in a window.")
    parser.add_argument("--version", action="version", version=f"noisefx {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    scenes = ", ".join(bundled_scenes()) or "none"
    backend_help = ("headless OpenGL: egl, osmesa, or auto (EGL then OSMesa; "
                    "env NOISEFX_BACKEND)")

    info = sub.add_parser("info", help="renderer, GL version and limits",
                          description="Print the backend, renderer, GL version and the limits "
                          "the passes depend on.")
    info.add_argument("--json", action="store_true", help="print JSON")
    info.add_argument("--backend", choices=BACKENDS, default="auto", help=backend_help)

    cap = sub.add_parser("capture", help="render frames headless to PNG",
                         description="Render frames of SCENE headless and write "
                         "DIR/frame_NNNNN.png (atomically).")
    cap.add_argument("scene", metavar="SCENE", help=f"a scene .toml or a bundled name ({scenes})")
    group = cap.add_mutually_exclusive_group()
    group.add_argument("--frames", type=_positive, metavar="N", help="frames 0..N-1")
    group.add_argument("--frame", type=_non_negative, metavar="I", help="only frame I "
                       "(default 0)")
    _add_scene_options(cap, "override render.size")
    cap.add_argument("--out", type=Path, default=Path("out"), metavar="DIR",
                     help="output folder (default: out)")
    cap.add_argument("--stats", type=Path, metavar="FILE.json",
                     help="write frame statistics (ms per pass, primitives, counters) per frame")
    cap.add_argument("--backend", choices=BACKENDS, default="auto", help=backend_help)

    demo = sub.add_parser("demo", help="interactive window",
                          description="Open SCENE in a window: drag to orbit, scroll to zoom, "
                          "WASD (QE up/down) to fly, F12 screenshot, Esc quits.")
    demo.add_argument("scene", metavar="SCENE", nargs="?", default=DEFAULT_SCENE,
                      help=f"a scene .toml or a bundled name (default {DEFAULT_SCENE})")
    _add_scene_options(demo, "window size")
    demo.add_argument("--frame", type=_non_negative, metavar="I",
                      help="freeze scene time at frame I")
    demo.add_argument("--frames", type=_positive, metavar="N",
                      help="quit after N frames (scripted runs)")
    demo.add_argument("--screenshot", type=Path, metavar="PNG",
                      help="with --frames: write the window's last frame here")
    demo.add_argument("--screenshot-dir", type=Path, default=Path("."), metavar="DIR",
                      help="where F12 writes screenshots (default: .)")
    _add_noise_parsers(sub, backend_help)
    report_cli.add_parser(sub, backend_help)
    return parser


def _weights(text: str) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"weights must be numbers like 1,0.5,0.25, got {text!r}"
                                         ) from None
    if not values:
        raise argparse.ArgumentTypeError("give at least one weight")
    return values


def _add_noise_parsers(sub: argparse._SubParsersAction, backend_help: str) -> None:
    from noisefx.noise.params import DEFAULT_HASH
    from noisefx.noise.registry import REGISTRY

    names = sorted(REGISTRY)
    listing = "; ".join(f"{n}: {REGISTRY[n].doc}" for n in names)
    noise = sub.add_parser(
        "noise", help="write an image of one noise function",
        description="Sample a noise function over a pixel grid on the GPU and write a grayscale "
        "PNG (RGB for curl and gradients). Pixel centres span SCALE lattice units on each axis. "
        f"Functions: {listing}.")
    noise.add_argument("name", metavar="NAME", choices=names, help="function (see above)")
    noise.add_argument("--out", type=Path, required=True, metavar="PNG", help="output file")
    noise.add_argument("--size", type=_parse_size, default=(512, 512), metavar="WxH",
                       help="image size (default 512x512)")
    noise.add_argument("--scale", type=float, default=8.0, metavar="S",
                       help="lattice units across the image (default 8; the period with --tile)")
    noise.add_argument("--seed", type=_non_negative, default=0, metavar="N", help="seed")
    noise.add_argument("--hash", type=int, choices=(1, 2, 3), default=DEFAULT_HASH,
                       help="hash back-end: 1 permutation texture, 2 mod 289, 3 pcg "
                       f"(default {DEFAULT_HASH})")
    noise.add_argument("--octaves", type=float, metavar="F",
                       help="fractal sums: octave count, fractional allowed (0..16)")
    noise.add_argument("--lacunarity", type=float, metavar="L", help="fractal sums: "
                       "frequency ratio between octaves (default 2)")
    noise.add_argument("--weights", type=_weights, metavar="W,W,...", help="fractal sums: "
                       "octave weights (default 1,0.5,0.25,0.125,0.0625)")
    noise.add_argument("--z", type=float, default=0.0, help="3rd coordinate (default 0)")
    noise.add_argument("--time", type=float, default=0.0, metavar="T",
                       help="4th coordinate, and the time of flow noise (default 0)")
    noise.add_argument("--tile", action="store_true",
                       help="seamless tile: the periodic variant, period = SCALE (an integer)")
    noise.add_argument("--normalize", action="store_true",
                       help="stretch the image's min..max to black..white")
    noise.add_argument("--bits", type=int, choices=(8, 16), default=8,
                       help="8 or 16 bits per channel (16: grayscale only)")
    noise.add_argument("--backend", choices=BACKENDS, default="auto", help=backend_help)

    bench = sub.add_parser("bench", help="benchmarks (noise speed, noise precision, scenes, "
                           "particles)",
                           description="Measure on this renderer; print a table (--json: JSON).")
    what = bench.add_subparsers(dest="bench", metavar="WHAT", parser_class=_Parser)
    what.required = True
    speed = what.add_parser("noise", help="samples/s of every function and back-end vs "
                            "pyfastnoiselite and the numpy twin",
                            description="Samples/s of every noise function and hash back-end on "
                            "the GPU (grid and point paths), the numpy twin and pyfastnoiselite "
                            "on the same points.")
    speed.add_argument("--functions", type=lambda t: t.split(","), metavar="A,B",
                       help=f"subset of: {', '.join(names)}")
    speed.add_argument("--hashes", type=lambda t: tuple(int(v) for v in t.split(",")),
                       default=(1, 2, 3), metavar="1,2,3", help="hash back-ends (default all)")
    speed.add_argument("--grid", type=_parse_size, default=(2048, 1024), metavar="WxH",
                       help="points per pass as a grid (default 2048x1024)")
    speed.add_argument("--repeats", type=_positive, default=5, help="runs per median")
    precision = what.add_parser("precision", help="error vs float64 at |x| = 1e2..1e9, naive "
                                "and far-origin paths",
                                description="Max |GPU - float64| for clusters of points at "
                                "|x| = 1e2 .. 1e9, raw float32 vs the far-origin path.")
    precision.add_argument("--functions", type=lambda t: t.split(","), metavar="A,B",
                           help="subset (default: simplex3, simplex4, perlin3_improved, flow2, "
                           "curl3, fbm3, turbulence4)")
    precision.add_argument("--hashes", type=lambda t: tuple(int(v) for v in t.split(",")),
                           default=(1,), metavar="1,2", help="hash back-ends 1 and/or 2")
    scenes = what.add_parser("scenes", help="ms per frame of whole scenes (median, per pass)",
                             description="Render each scene offscreen and print the median "
                             "frame and per-pass ms after a warm-up (the README's preset "
                             "figures).")
    scenes.add_argument("scenes", nargs="+", metavar="SCENE",
                        help="scene .toml files or bundled names")
    scenes.add_argument("--frames", type=_positive, default=20, help="timed frames per scene")
    scenes.add_argument("--start", type=int, default=0, help="first frame index (default 0)")
    scenes.add_argument("--size", type=_parse_size, help="override render.size")
    scenes.add_argument("--set", dest="sets", action="append", default=[],
                        metavar="SECTION.KEY=V", help="override a key in every scene")
    particles = what.add_parser("particles", help="ms per step of the particle pool: "
                                "transform feedback vs the numpy twin",
                                description="Step the particles scene's pool through transform "
                                "feedback and through the same step vectorised in numpy "
                                "(app/effects/particles/twin.py: same field, same integrator) "
                                "and print both ms per step and their ratio.")
    particles.add_argument("--count", type=_positive, default=200_000,
                           help="particles in the pool (default 200000)")
    particles.add_argument("--no-fluid", dest="fluid", action="store_false",
                           help="only the exact vortex row (no rows with the grid fluid)")
    particles.add_argument("--set", dest="sets", action="append", default=[],
                           metavar="SECTION.KEY=V", help="override a key of the particles scene")
    for p in (speed, precision, scenes, particles):
        p.add_argument("--json", action="store_true", help="print JSON")
        p.add_argument("--backend", choices=BACKENDS, default="auto", help=backend_help)


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        commands = {"info": cmd_info, "capture": cmd_capture, "demo": cmd_demo,
                    "noise": cmd_noise, "bench": cmd_bench,
                    "report": report_cli.run}
        return commands[args.command](args)
    except (SceneError, ContextError, UsageError, CaptureError) as exc:
        print(f"noisefx {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except ShaderError as exc:
        print(f"noisefx {args.command}: shader error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:
        why = "terminated (SIGTERM)" if isinstance(exc, Terminated) else "interrupted"
        print(f"noisefx {args.command}: {why}", file=sys.stderr)
        return 143 if isinstance(exc, Terminated) else 130


def cmd_info(args: argparse.Namespace) -> int:
    gl = create_headless(args.backend)
    try:
        ctx = gl.ctx
        report = {
            "backend": gl.backend,
            "renderer": gl.renderer,
            "vendor": ctx.info["GL_VENDOR"],
            "gl_version": gl.version,
            "version_code": ctx.version_code,
            "limits": gl_limits(gl),
        }
    finally:
        gl.release()
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print(f"backend     {report['backend']}")
    print(f"renderer    {report['renderer']}")
    print(f"vendor      {report['vendor']}")
    print(f"GL version  {report['gl_version']}")
    for name, value in report["limits"].items():
        print(f"{name:<50} {value}")
    return 0


def _load(args: argparse.Namespace):
    """The scene with --size/--seed/--fps and every --set applied (each validated)."""
    config = load_scene(args.scene)
    config = with_overrides(config, size=getattr(args, "size", None),
                            fps=getattr(args, "fps", None), seed=getattr(args, "seed", None))
    return apply_sets(config, getattr(args, "sets", []))


def _check_output_file(path: Path, option: str, suffix: str) -> None:
    if path.suffix.lower() != suffix:
        raise UsageError(f"{option} must name a {suffix} file, got {path}")
    if path.is_dir():
        raise UsageError(f"{option} {path} is a folder; name a {suffix} file")
    parent = path.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise UsageError(f"{option} {path}: {parent} is not a folder")


def cmd_capture(args: argparse.Namespace) -> int:
    from noisefx.capture import capture, terminate_as_interrupt

    config = _load(args)  # validate everything before anything touches the disk
    if args.out.exists() and not args.out.is_dir():
        raise UsageError(f"--out {args.out} exists and is not a folder")
    if args.stats is not None:
        _check_output_file(args.stats, "--stats", ".json")
    frames = list(range(args.frames)) if args.frames else [args.frame or 0]
    progress = _ProgressBar(len(frames)) if len(frames) > 1 else None
    try:
        with terminate_as_interrupt():
            result = capture(config, frames, args.out, backend=args.backend, progress=progress,
                             stats_path=args.stats)
    finally:
        if progress:
            progress.close()
    w, h = result.size
    per = result.seconds / len(frames)
    print(f"wrote {len(result.paths)} frame(s) {w}x{h} to {args.out} in {result.seconds:.2f} s "
          f"({per * 1000:.1f} ms/frame; {result.backend}: {result.renderer})", file=sys.stderr)
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    from noisefx.demo import DemoOptions, run_demo

    config = _load(args)
    if args.screenshot and not args.frames:
        raise UsageError("--screenshot needs --frames N (it writes the last frame)")
    options = DemoOptions(frames=args.frames, fixed_frame=args.frame,
                          screenshot=args.screenshot, screenshot_dir=args.screenshot_dir)
    run_demo(config, options, say=lambda text: print(text, file=sys.stderr))
    return 0


def cmd_noise(args: argparse.Namespace) -> int:
    from noisefx.capture import write_png_atomic
    from noisefx.noise.grid import GridSampler
    from noisefx.noise.image import ImageRequest, NoiseImageError, encode, render_noise
    from noisefx.noise.registry import REGISTRY
    from noisefx.noise.sampler import NoiseSampler

    if args.out.suffix.lower() != ".png":
        raise UsageError(f"--out must name a .png file, got {args.out}")
    if args.out.is_dir():
        raise UsageError(f"--out {args.out} is a folder; name a .png file")
    w, h = args.size
    if not (1 <= w <= 16384 and 1 <= h <= 16384):
        raise UsageError(f"--size must be 1..16384 on each axis, got {w}x{h}")
    if not (0 < args.scale < 1e9) or args.scale != args.scale:
        raise UsageError(f"--scale must be a positive finite number, got {args.scale}")
    params = {"seed": args.seed, "hash": args.hash}
    for key in ("octaves", "lacunarity", "weights"):
        if getattr(args, key) is not None:
            if key not in REGISTRY[args.name].params:
                takers = ", ".join(n for n, f in sorted(REGISTRY.items()) if key in f.params)
                raise UsageError(f"--{key} does not apply to {args.name} (only to {takers})")
            params[key] = getattr(args, key)
    request = ImageRequest(args.name, args.size, args.scale, args.z, args.time, args.tile,
                           args.normalize, params)
    gl = create_headless(args.backend)
    made_by = f"{gl.backend}: {gl.renderer}"
    try:
        sampler = NoiseSampler(gl.ctx)
        grids = GridSampler(sampler)
        try:
            values = render_noise(grids, request)
            if values.ndim == 3 and args.bits == 16:
                raise UsageError(f"{args.name} gives RGB; 16-bit output is grayscale only")
            pixels = encode(values, args.bits)
        except (NoiseImageError, ValueError) as exc:
            raise UsageError(str(exc).splitlines()[0]) from None
        finally:
            grids.release()
            sampler.release()
    finally:
        gl.release()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_png_atomic(args.out, pixels)
    print(f"wrote {args.out} ({w}x{h}, {args.bits}-bit, {args.name}, hash {args.hash}; "
          f"{made_by})", file=sys.stderr)
    return 0


def cmd_bench_scenes(args: argparse.Namespace) -> int:
    from noisefx.analysis.bench_scene import bench_scene, table

    configs = []
    for name in args.scenes:     # validate every scene before rendering any
        config = with_overrides(load_scene(name), size=args.size)
        configs.append((name, apply_sets(config, args.sets)))
    if args.start < 0:
        raise UsageError(f"--start must be >= 0, got {args.start}")
    gl = create_headless(args.backend)
    try:
        timings = []
        for name, config in configs:
            print(f"  {name}", file=sys.stderr)
            timings.append(bench_scene(gl.ctx, name, config, args.frames, start=args.start))
        if args.json:
            print(json.dumps({"renderer": gl.renderer,
                              "scenes": [t.as_json() for t in timings]}, indent=2))
        else:
            print(table(timings, gl.renderer))
        return 0
    finally:
        gl.release()


def cmd_bench_particles(args: argparse.Namespace) -> int:
    from noisefx.effects.particles.bench import bench, scene_settings, table

    scene_settings(args.count, args.fluid, sets=args.sets)   # validate before making a context
    gl = create_headless(args.backend)
    try:
        report = bench(gl.ctx, gl.renderer, args.count, args.sets, args.fluid,
                       progress=lambda text: print(f"  {text}", file=sys.stderr))
        print(json.dumps(report.as_json(), indent=2) if args.json else table(report))
        return 0
    finally:
        gl.release()


def cmd_bench(args: argparse.Namespace) -> int:
    from noisefx.noise.registry import REGISTRY

    if args.bench == "scenes":
        return cmd_bench_scenes(args)
    if args.bench == "particles":
        return cmd_bench_particles(args)

    for name in getattr(args, "functions", None) or []:
        if name not in REGISTRY:
            raise UsageError(f"unknown function {name!r}; one of {', '.join(sorted(REGISTRY))}")
    if any(h not in (1, 2, 3) for h in args.hashes):
        raise UsageError(f"--hashes takes 1, 2 and 3, got {args.hashes}")
    if args.bench == "precision" and 3 in args.hashes:
        raise UsageError("hash 3 (pcg) has no period to reduce the float64 reference by; "
                         "use --hashes 1,2")
    gl = create_headless(args.backend)
    try:
        if args.bench == "noise":
            from noisefx.analysis.bench_noise import bench, table

            report = bench(gl.ctx, args.functions, args.hashes, args.grid,
                           repeats=args.repeats,
                           progress=lambda text: print(f"  {text}", file=sys.stderr))
            print(json.dumps(report.as_json(), indent=2) if args.json else table(report))
            return 0
        from noisefx.analysis.precision import DEFAULT_FUNCTIONS, POINTS, SPREAD, measure
        from noisefx.analysis.precision import table as precision_table
        from noisefx.noise.sampler import NoiseSampler

        sampler = NoiseSampler(gl.ctx)
        try:
            rows = measure(sampler, args.functions or DEFAULT_FUNCTIONS, args.hashes)
        finally:
            sampler.release()
        if args.json:
            print(json.dumps({"renderer": gl.renderer, "rows": [r.__dict__ for r in rows]},
                             indent=2))
        else:
            print(f"Renderer: {gl.renderer}; max |GPU - float64|, naive / far-origin path; "
                  f"per magnitude {POINTS} points within +-{SPREAD:g} lattice units of a centre "
                  "of that size.\n")
            print(precision_table(rows))
        return 0
    finally:
        gl.release()


class _ProgressBar:
    """``[#####-----] 5/10 frame_00004.png 12.3 ms/frame`` on stderr, redrawn in place."""

    def __init__(self, total: int, width: int = 30) -> None:
        self.total, self.width, self.start = total, width, time.perf_counter()

    def __call__(self, done: int, total: int, path: Path) -> None:
        filled = round(self.width * done / total)
        per = (time.perf_counter() - self.start) / done * 1000
        bar = "#" * filled + "-" * (self.width - filled)
        sys.stderr.write(f"\r[{bar}] {done}/{total} {path.name} {per:.1f} ms/frame")
        sys.stderr.flush()

    def close(self) -> None:
        sys.stderr.write("\n")
        sys.stderr.flush()
