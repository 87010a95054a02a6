"""``noisefx noise NAME --out PNG``: an image of one noise function, sampled on the GPU."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from noisefx.atomic import write_png_atomic
from noisefx.cli.common import (
    UsageError,
    add_backend,
    check_output_file,
    non_negative,
    parse_size,
)
from noisefx.gl.context import create_headless
from noisefx.noise.grid import GridSampler
from noisefx.noise.image import ImageRequest, NoiseImageError, encode, render_noise
from noisefx.noise.params import DEFAULT_HASH
from noisefx.noise.registry import REGISTRY
from noisefx.noise.sampler import NoiseSampler


def _weights(text: str) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"weights must be numbers like 1,0.5,0.25, got {text!r}"
                                         ) from None
    if not values:
        raise argparse.ArgumentTypeError("give at least one weight")
    return values


def add_parser(sub: argparse._SubParsersAction) -> None:
    names = sorted(REGISTRY)
    listing = "; ".join(f"{n}: {REGISTRY[n].doc}" for n in names)
    noise = sub.add_parser(
        "noise", help="write an image of one noise function",
        description="Sample a noise function over a pixel grid on the GPU and write a grayscale "
        "PNG (RGB for curl and gradients). Pixel centres span SCALE lattice units on each axis. "
        f"Functions: {listing}.")
    noise.add_argument("name", metavar="NAME", choices=names, help="function (see above)")
    noise.add_argument("--out", type=Path, required=True, metavar="PNG", help="output file")
    noise.add_argument("--size", type=parse_size, default=(512, 512), metavar="WxH",
                       help="image size (default 512x512)")
    noise.add_argument("--scale", type=float, default=8.0, metavar="S",
                       help="lattice units across the image (default 8; the period with --tile)")
    noise.add_argument("--seed", type=non_negative, default=0, metavar="N", help="seed")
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
    add_backend(noise)


def run(args: argparse.Namespace) -> int:
    check_output_file(args.out, "--out", ".png")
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
