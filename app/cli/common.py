"""What every command shares: the one-line usage error (exit 2), the parser that reports its
errors in one line, argument types, the scene options (``--size/--seed/--fps/--set``), output
checks, ``--quiet`` and capture's progress (on :class:`noisefx.progress.Display`)."""

from __future__ import annotations

import argparse
import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

from noisefx.capture.frames import frame_name
from noisefx.gl.context import BACKENDS
from noisefx.progress import Display, rate_text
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


def check_output_folder(folder: Path, option: str) -> None:
    """``option``'s ``folder`` is not a file and can take new files (:func:`check_folder`),
    else :class:`UsageError`."""
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"{option} {folder} exists and is not a folder")
    check_folder(folder, f"{option} {folder}")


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


def add_quiet(p: argparse.ArgumentParser, also: str = "") -> None:
    """``-q/--quiet`` on a long command: nothing on stderr but errors (``also``: what else a
    command still prints, for its help)."""
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing on stderr but "
                   f"errors: no progress, no summary{also}")


def display(args: argparse.Namespace) -> Display:
    """The command's progress display on stderr (silent with ``--quiet``)."""
    return Display(quiet=getattr(args, "quiet", False))


def say_on(shown: Display) -> Callable[[str], None]:
    """A note on ``shown``: an indented line (above its bar), nothing when quiet."""
    return lambda text: shown.say(f"  {text}")


class CaptureProgress:
    """Capture's progress (:class:`noisefx.capture.frames.Progress`) on ``display``:
    ``replay step 120/600 2.1 ms/step ETA 0:01`` while the simulations are replayed to the
    first frame, then ``frames 5/10 frame_00004.png 12.3 ms/frame ETA 0:06`` (``show_frames``
    False: the replay only). The rates are the capture's own measurements, the ones its
    summary prints, so both show the same ms/frame. It keeps count of the frames complete for
    the line an interrupt prints (:meth:`interrupted`)."""

    def __init__(self, display: Display, frames: Sequence[int], out: Path,
                 show_frames: bool = True) -> None:
        self.display, self.frames, self.out = display, frames, out
        self.show_frames = show_frames
        self.done = 0
        self.step: tuple[int, int] | None = None

    def replay(self, done: int, total: int, seconds: float) -> None:
        self.step = (done, total)
        self.display.show(done / max(total, 1),
                          rate_text("replay step", done, total, seconds, "step"), done >= total)

    def frame(self, done: int, total: int, path: Path, seconds: float) -> None:
        self.done = done
        if self.show_frames:
            self.display.show(done / max(total, 1), rate_text("frames", done, total, seconds,
                                                              "frame", path.name), done >= total)

    def interrupted(self) -> str:
        """``5 of 2000 frames complete in out: frame_00000.png to frame_00004.png; --frames
        5:2000 renders the rest`` (or where the replay stopped when no frame is complete)."""
        n, frames = self.done, self.frames
        text = f"{n} of {len(frames)} frames complete"
        if n == 0:
            if self.step is not None and self.step[0] < self.step[1]:
                text += f" (stopped in the replay at step {self.step[0]}/{self.step[1]})"
            return text
        names = frame_name(frames[0]) + (f" to {frame_name(frames[n - 1])}" if n > 1 else "")
        text += f" in {self.out}: {names}"
        if n < len(frames) and isinstance(frames, range):
            text += f"; --frames {frames[n]}:{frames.stop} renders the rest"
        return text
