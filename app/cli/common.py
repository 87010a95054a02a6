"""What every command shares: the one-line usage error (exit 2), the parser that reports its
errors in one line, argument types, the scene options (``--size/--seed/--fps/--set``), output
checks and the progress bar."""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from noisefx.gl.context import BACKENDS
from noisefx.scene.config import SceneConfig
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets, with_overrides
from noisefx.scene.sections import MAX_FRAME
from noisefx.study.options import non_negative_int, positive_int, size_arg

BACKEND_HELP = "headless OpenGL: egl, osmesa, or auto (EGL then OSMesa; env NOISEFX_BACKEND)"


class UsageError(Exception):
    """Bad command-line input; reported as one line, exit 2."""


class Parser(argparse.ArgumentParser):
    """argparse that reports errors as a single line (no usage dump) and exits 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


parse_size = size_arg              # the argument types benchmarks declare their options with
non_negative = non_negative_int
positive = positive_int


def frame_index(text: str) -> int:
    """A frame index 0..:data:`~noisefx.scene.sections.MAX_FRAME`."""
    value = non_negative_int(text)
    if value > MAX_FRAME:
        raise argparse.ArgumentTypeError(f"must be <= {MAX_FRAME:,} (the last frame index), "
                                         f"got {value}")
    return value


def number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def add_backend(p: argparse.ArgumentParser) -> None:
    p.add_argument("--backend", choices=BACKENDS, default="auto", help=BACKEND_HELP)


def add_scene_options(p: argparse.ArgumentParser, size_help: str) -> None:
    """--size/--seed/--fps/--set: scene overrides, validated like the scene file."""
    p.add_argument("--size", type=parse_size, metavar="WxH", help=size_help)
    p.add_argument("--seed", type=non_negative, metavar="N", help="override render.seed "
                   "(every pass derives its own seed from it)")
    p.add_argument("--fps", type=number, metavar="F", help="override render.fps (the fixed "
                   "clock and the simulation step 1/F)")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="SECTION.KEY=V",
                   help="override any scene key, e.g. --set render.exposure=1.5 (repeatable; "
                   "the value is read as TOML, else as a string; same checks as the file)")


def load(args: argparse.Namespace) -> SceneConfig:
    """The scene with --size/--seed/--fps and every --set applied (each validated)."""
    config = load_scene(args.scene)
    config = with_overrides(config, size=getattr(args, "size", None),
                            fps=getattr(args, "fps", None), seed=getattr(args, "seed", None))
    return apply_sets(config, getattr(args, "sets", []))


def check_output_file(path: Path, option: str, suffix: str) -> None:
    """``path`` can be written as a ``suffix`` file, its missing folders made (else
    :class:`UsageError`)."""
    if path.suffix.lower() != suffix:
        raise UsageError(f"{option} must name a {suffix} file, got {path}")
    if path.is_dir():
        raise UsageError(f"{option} {path} is a folder; name a {suffix} file")
    check_folder(path.parent, f"{option} {path}")


def nearest_existing(path: Path) -> Path:
    """``path`` or the nearest of its parents that exists (where its missing folders go)."""
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def check_folder(folder: Path, what: str) -> None:
    """New files can be written in ``folder`` once its missing parts are made: the nearest
    folder of it that exists is a folder and takes a file (tried: a probe file made and
    removed, which also holds for root on a read-only or virtual file system). Else
    :class:`UsageError` naming ``what``, before anything renders."""
    parent = nearest_existing(folder)
    if not parent.is_dir():
        raise UsageError(f"{what}: {parent} is not a folder")
    try:
        fd, probe = tempfile.mkstemp(dir=parent, prefix=".noisefx-probe-")
    except OSError as exc:
        raise UsageError(f"{what}: cannot write in {parent} "
                         f"({(exc.strerror or str(exc)).lower()})") from None
    os.close(fd)
    os.unlink(probe)


def say(text: str) -> None:
    """A progress line on stderr (indented)."""
    print(f"  {text}", file=sys.stderr)


def _clock(seconds: float) -> str:
    seconds = max(0, round(seconds))
    h, rest = divmod(seconds, 3600)
    return f"{h}:{rest // 60:02d}:{rest % 60:02d}" if h else f"{rest // 60}:{rest % 60:02d}"


class ProgressBar:
    """Capture's progress on stderr, redrawn in place (at most every ``interval`` seconds):
    ``replay [####------] step 120/600 2.1 ms/step ETA 0:01`` while the simulations are replayed
    to the first frame, then ``[#####-----] 5/10 frame_00004.png 12.3 ms/frame ETA 0:06``.

    The rates count from :meth:`begin` (capture calls it once the context and the scene are
    built): ms/step from the replay's start, ms/frame from the first frame's start (the
    replay's end, or ``begin`` when there is none), so neither includes making the context
    and compiling the programs. ``clock``: seconds (tests give a fake one)."""

    def __init__(self, total: int, width: int = 30, interval: float = 0.1,
                 clock: Callable[[], float] = time.perf_counter) -> None:
        self.total, self.width, self.interval = total, width, interval
        self.clock = clock
        self.start = self._last = clock()       # until begin(): the bar's creation
        self._frames_start: float | None = None
        self._replay_end: float | None = None
        self._drawn = False

    def _bar(self, done: int, total: int) -> str:
        filled = round(self.width * done / max(total, 1))
        return "#" * filled + "-" * (self.width - filled)

    def _draw(self, text: str, final: bool) -> None:
        now = self.clock()
        if not final and now - self._last < self.interval:
            return
        self._last = now
        sys.stderr.write(f"\r{text}\x1b[K" if sys.stderr.isatty() else f"\r{text}")
        sys.stderr.flush()
        self._drawn = True

    def begin(self) -> None:
        """The capture is about to replay or render its first frame: the rates count from
        now."""
        self.start = self.clock()

    def replay(self, done: int, total: int) -> None:
        self._replay_end = self.clock()
        per = (self._replay_end - self.start) / done
        self._draw(f"replay [{self._bar(done, total)}] step {done}/{total} "
                   f"{per * 1000:.1f} ms/step ETA {_clock(per * (total - done))}",
                   done == total)

    def frame(self, done: int, total: int, path: Path) -> None:
        self.tick(done, total, path.name)

    def tick(self, done: int, total: int, label: str) -> None:
        """After each of ``total`` frames (``label``: what was done, e.g. the file written)."""
        now = self.clock()
        if self._frames_start is None:      # the first frame's time counts from the replay end
            self._frames_start = self._replay_end or self.start
        per = (now - self._frames_start) / done
        if done == 1 and self._replay_end is not None and self._drawn:
            sys.stderr.write("\n")
        self._draw(f"[{self._bar(done, total)}] {done}/{total} {label} "
                   f"{per * 1000:.1f} ms/frame ETA {_clock(per * (total - done))}",
                   done == total)

    def clear(self) -> None:
        """Take the bar off its line (before another line is printed); it is drawn again on
        the next tick."""
        if self._drawn:
            sys.stderr.write("\r\x1b[K" if sys.stderr.isatty() else "\n")
            sys.stderr.flush()
            self._drawn = False
            self._last = 0.0

    def close(self) -> None:
        if self._drawn:
            sys.stderr.write("\n")
            sys.stderr.flush()
