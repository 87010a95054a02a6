"""``noisefx glsl NAME``: self-contained GLSL of one noise function (``noisefx.noise.glsl``), on
stdout or into a file; ``noisefx glsl --list``: the functions."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from noisefx.atomic import write_bytes_atomic
from noisefx.cli.common import UsageError, check_folder, non_negative
from noisefx.noise import functions, glsl
from noisefx.noise.params import DEFAULT_HASH

_LISTS = {"weights": float, "period": int}      # comma-separated values
_NUMBERS = ("octaves", "lacunarity")


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``noisefx glsl`` to the command parser."""
    p = sub.add_parser(
        "glsl", help="print self-contained GLSL of one noise function",
        description="Write the GLSL of one noise function and everything it needs, for your own "
        "shader: no #version, no #include and (hash back-ends 2 and 3) no uniform; the seed and "
        "the parameters are #defines at the top, every helper is prefixed noise_/NOISE_. Hash "
        "back-end 1 reads one texture, uniform usampler2D u_noise_perm "
        "(noisefx.noise.permutation_texture). See docs/noise.md, 'Use it in your own shader'.")
    p.add_argument("name", metavar="NAME", nargs="?", help="the function (see --list)")
    p.add_argument("--list", action="store_true", help="list the functions and exit")
    p.add_argument("--hash", type=int, default=DEFAULT_HASH, metavar="N",
                   help=f"hash back-end: 1 permutation texture, 2 mod 289, 3 pcg "
                   f"(default {DEFAULT_HASH})")
    p.add_argument("--seed", type=non_negative, default=0, metavar="S", help="seed (default 0)")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="PARAM=VALUE",
                   help="a parameter of the function (repeatable): weights=1,0.5,0.25 "
                   "octaves=6.5 lacunarity=2 period=4 (or 4,4,2) time=3.5 (seconds) or "
                   "time=u_time (your GLSL float expression, declared before the text)")
    p.add_argument("--out", type=Path, metavar="FILE",
                   help="write FILE (whole or not at all) instead of stdout")


def _value(key: str, text: str) -> Any:
    """The ``--set`` value for ``key``: lists, numbers, a number or an expression for time."""
    if key in _LISTS:
        kind = _LISTS[key]
        try:
            return [kind(v) for v in text.split(",") if v.strip()]
        except ValueError:
            raise UsageError(f"--set {key}=: expected comma-separated "
                             f"{'integers' if kind is int else 'numbers'}, got {text!r}"
                             ) from None
    if key in _NUMBERS:
        try:
            return float(text)
        except ValueError:
            raise UsageError(f"--set {key}=: expected a number, got {text!r}") from None
    if key == "time":
        try:
            return float(text)
        except ValueError:
            return text                     # a GLSL expression (glsl() checks it)
    return text                             # unknown: glsl() names what is accepted


def _params(sets: list[str]) -> dict[str, Any]:
    params: dict[str, Any] = {}
    for item in sets:
        key, eq, text = item.partition("=")
        key = key.strip()
        if not eq or not key:
            raise UsageError(f"--set needs PARAM=VALUE, got {item!r}")
        if key in ("seed", "hash"):
            raise UsageError(f"--set {key}=...: use --{key}")
        params[key] = _value(key, text.strip())
    return params


def _listing() -> str:
    rows = []
    for f in functions():
        params = ", ".join(f.params) or "-"
        rows.append(f"{f.name:<18} {f.point_type} -> {f.result_type:<5}  {params:<34} {f.doc}")
    return "\n".join(rows) + "\n"


def run(args: argparse.Namespace) -> int:
    """Print (or write) the export, or the list; bad input is a :class:`UsageError`."""
    if args.list:
        if args.name or args.sets or args.out:
            raise UsageError("--list takes no NAME, --set or --out")
        sys.stdout.write(_listing())
        return 0
    if not args.name:
        raise UsageError("give a function NAME (see noisefx glsl --list)")
    if args.out is not None and args.out.is_dir():
        raise UsageError(f"--out {args.out} is a folder; name a file")
    if args.out is not None:
        check_folder(args.out.parent, f"--out {args.out}")
    try:
        text = glsl(args.name, hash=args.hash, seed=args.seed, **_params(args.sets))
    except ValueError as exc:
        raise UsageError(str(exc).splitlines()[0]) from None
    if args.out is None:
        sys.stdout.write(text)
        return 0
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(args.out, text.encode("utf-8"))
    print(f"wrote {args.out} ({args.name}, hash {args.hash}, seed {args.seed}, "
          f"{text.count(chr(10))} lines)", file=sys.stderr)
    return 0
