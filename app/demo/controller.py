"""What the demo does, apart from the window: the scene shown, its clock, the camera, live
changes, hot reload, saving, screenshots and the script's events.

The viewer (:mod:`noisefx.demo.viewer`) owns the window and its callbacks and calls in here;
the panel and a script reach the same methods, so a scripted run does exactly what the keys and
the panel do. Nothing here reads the wall clock except :meth:`Demo.advance` in real time.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np

from noisefx import paths
from noisefx.atomic import write_atomic, write_png_atomic
from noisefx.demo.orbit import OrbitCamera
from noisefx.demo.script import Event, ScriptError
from noisefx.demo.timeline import Timeline
from noisefx.passes.camera import CameraState
from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.scene.live import Applied, apply_config
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_overrides, apply_sets, with_overrides
from noisefx.scene.reload import Reloader
from noisefx.scene.writer import WriteError, scene_text
from noisefx.schema.kinds import SceneError
from noisefx.schema.override import Override

FLY_SPEED = 2.0            # world units per second at distance 1 (scaled by the orbit distance)
SIM_CATCH_UP = 2           # most simulation steps per shown frame in real time
SNAPSHOT_EVERY = 30        # the demo's snapshots (frames) when the scene sets none ...
SNAPSHOT_MB = 512          # ... within this much memory (thinned when over), unless the
                           # scene caps it (render.snapshot_memory_mb)
REPLAY_PROGRESS = 30       # a replay longer than this many steps shows progress
CAMERA_MODES = ("path", "orbit", "fly")


class ScriptEventError(ScriptError):
    """A script event that cannot run (a bad ``set``): one line; the demo exits 2."""


class FrameGovernor(Protocol):
    """What re-tunes the scene's knobs to a frame budget while the demo runs (``noisefx demo
    --budget-ms``: :class:`noisefx.analysis.tune.governor.Governor`, handed in by the CLI)."""

    budget_ms: float
    last_reason: str

    def initial_overrides(self) -> Sequence[Override]:
        """The knobs for the budget as given, applied before the first frame."""

    def observe(self, frame_ms: float, now: float) -> Sequence[Override] | None:
        """One shown frame's wall time; the overrides when the knobs should change."""


@dataclass
class Demo:
    """The scene shown and everything that changes it."""

    host: SceneHost
    config: SceneConfig
    say: Callable[[str], None]
    timeline: Timeline
    reloader: Reloader | None = None
    save_path: Path | None = None          # where "save" writes (default: beside the scene)
    screenshot_dir: Path = Path(".")
    camera_mode: str = "path"
    orbit: OrbitCamera | None = None
    held: dict[str, int] = field(default_factory=dict)   # scripted fly keys -> frames left
    message: str = ""                      # the last thing that happened, for the panel
    error: str = ""                        # the last unresolved problem, for the panel
    quit: bool = False
    shots: int = 0
    _original: str | None = None           # the scene file's text, for saving with comments
    shown: int | None = None               # the frame index last rendered
    governor: FrameGovernor | None = None  # --budget-ms: re-tunes the knobs live

    def __post_init__(self) -> None:
        self._prepare_host()
        if self.config.source is not None and self.config.source.is_file():
            self._original = self.config.source.read_text(encoding="utf-8")

    # -- the clock and the frame ----------------------------------------------------------------

    def _prepare_host(self) -> None:
        """The demo's snapshot policy on the host (idempotent, after every change): snapshots
        every :data:`SNAPSHOT_EVERY` frames when the scene sets no interval, within the scene's
        ``render.snapshot_memory_mb`` or else :data:`SNAPSHOT_MB`; and the timeline's clock."""
        stepper = self.host.stepper
        every = stepper.snapshot_every
        if stepper.sims and every == 0:
            every = SNAPSHOT_EVERY
        budget = self.config.render.snapshot_budget or SNAPSHOT_MB * 2**20
        if (every, budget) != (stepper.snapshot_every, stepper.snapshot_budget):
            stepper.configure(every, budget)
        fps = self.config.render.fps
        self.timeline.fps = fps
        self.timeline.max_step = min(0.25, SIM_CATCH_UP / fps) if stepper.sims else 0.25

    def advance(self, wall_dt: float) -> int:
        return self.timeline.advance(wall_dt)

    def camera(self) -> CameraState | None:
        """The camera override of this frame (None: the scene's own camera)."""
        return self.orbit.state() if self.orbit is not None else None

    def render(self, index: int, progress: Callable[[int, int], None] | None = None) -> None:
        """Frame ``index``: a long replay first (seeking far) reports ``progress``."""
        if progress is not None and self.host.stepper.steps_to(index) > REPLAY_PROGRESS:
            self.host.advance_to(index, progress)
        self.host.frame(index, self.camera())
        self.shown = index

    def scene_image(self) -> np.ndarray:
        """The frame shown as the scene renders it: at the scene's ``render.size``, which the
        window's need not be (``demo --size``, a resized window). Then it is rendered again
        offscreen at the scene's size - what ``capture`` of the saved scene writes - and the
        window's frame after it."""
        window, size = self.host.size, tuple(self.config.render.size)
        if window == size or self.shown is None:
            return self.host.read_rgb()
        self.host.resize(size)
        try:
            self.host.frame(self.shown, self.camera())
            return self.host.read_rgb()
        finally:
            self.host.resize(window)
            self.host.frame(self.shown, self.camera())

    # -- the camera ------------------------------------------------------------------------------

    def take_over(self) -> OrbitCamera:
        """The free camera, starting where the scene's camera is now."""
        if self.orbit is None:
            self.orbit = OrbitCamera.from_state(self.host.camera_at(self.timeline.time))
            if self.camera_mode == "path":
                self.camera_mode = "orbit"
        return self.orbit

    def set_camera_mode(self, mode: str) -> None:
        if mode not in CAMERA_MODES:
            raise ValueError(f"camera mode must be one of {CAMERA_MODES}")
        self.camera_mode = mode
        if mode == "path":
            self.orbit = None
        else:
            self.take_over()

    def drag(self, dx: float, dy: float) -> None:
        cam = self.take_over()
        if self.camera_mode == "fly":
            cam.look(dx, dy)
        else:
            cam.orbit(dx, dy)

    def scroll(self, dy: float) -> None:
        self.take_over().zoom(dy)

    def fly(self, move: tuple[float, float, float], dt: float) -> None:
        if not any(move):
            return
        if self.camera_mode == "path":
            self.camera_mode = "fly"
        cam = self.take_over()
        step = FLY_SPEED * dt * max(cam.distance, 0.5)
        cam.fly(move[0] * step, move[1] * step, move[2] * step)

    def scripted_fly(self) -> tuple[float, float, float]:
        """The held scripted fly keys (each held for its frames), as a move."""
        down = {k for k, n in self.held.items() if n > 0}
        self.held = {k: n - 1 for k, n in self.held.items() if n > 1}
        return (float("W" in down) - float("S" in down), float("D" in down) - float("A" in down),
                float("E" in down) - float("Q" in down))

    def use_view(self) -> None:
        """Write the camera shown into the scene: a static pose, no path."""
        state = self.orbit.state() if self.orbit else self.host.camera_at(self.timeline.time)
        cam = dataclasses.replace(self.config.camera, position=tuple(state.position),
                                  target=tuple(state.target), up=tuple(state.up),
                                  fov=state.fov, path=())
        self.apply(dataclasses.replace(self.config, camera=cam))
        self.orbit, self.camera_mode = None, "path"
        self.message = "the scene's camera is now this view (save to keep it)"

    # -- changes ---------------------------------------------------------------------------------

    def apply(self, config: SceneConfig) -> Applied | None:
        """Show ``config`` (validated) at the least cost; an error keeps the scene as it was."""
        try:
            self.host, applied = apply_config(self.host, config)
        except Exception as exc:      # it validated but cannot be built: keep the last one
            self.error = f"could not build the scene: {str(exc).splitlines()[0]}"
            self.say(self.error)
            return None
        new_scene = config.source != self.config.source
        self.config = config
        self._prepare_host()          # a render key may have reset the snapshot policy
        if new_scene:
            self.orbit, self.camera_mode = None, "path"
            self.timeline.seek(0)
            self._original = (config.source.read_text(encoding="utf-8")
                              if config.source is not None and config.source.is_file() else None)
            if self.reloader is not None:      # from now on, the new scene's file is watched
                self.reloader.source = config.source
                self.reloader.load = lambda src=config.source, size=config.render.size: \
                    with_overrides(load_scene(src), size=size)
                self.reloader.start(self.host)
        self.error, self.message = "", applied.summary()
        return applied

    def govern(self, frame_ms: float, now: float) -> None:
        """Give the governor (if any) this frame's wall time; apply the knobs it asks for."""
        if self.governor is None:
            return
        overrides = self.governor.observe(frame_ms, now)
        if overrides:
            self.apply(apply_overrides(self.config, overrides, "--budget-ms"))
            self.message = (f"{self.governor.last_reason}: "
                            f"{' '.join(str(o) for o in overrides)}")
            self.say(f"demo: {self.message}")

    def set_render_scale(self, scale: float, upscaler: str) -> None:
        """``render.scale`` and ``render.upscaler`` from the panel (validated like ``--set``;
        a live change: the passes stay, the targets are re-made at the new size)."""
        overrides = [Override.at("render.scale", float(scale)),
                     Override.at("render.upscaler", upscaler)]
        try:
            self.apply(apply_overrides(self.config, overrides, "panel"))
        except SceneError as exc:
            self.error = str(exc)

    def set_keys(self, sets: tuple[str, ...]) -> None:
        """``section.key=value`` changes from a script, validated like ``--set`` (SceneError
        when bad)."""
        self.apply(apply_sets(self.config, list(sets)))

    def poll_reload(self) -> None:
        if self.reloader is None:
            return
        before = self.host
        self.host, messages = self.reloader.poll(self.host)
        for line in messages:
            self.say(f"reload: {line}")
        if messages:
            self.config = self.host.config
            self.error = self.reloader.error or ""
            self.message = messages[-1]
        if messages or self.host is not before:   # a new host, or new render keys
            self._prepare_host()

    # -- files -----------------------------------------------------------------------------------

    def default_save_path(self) -> Path:
        source = self.config.source
        if self.save_path is not None:
            return self.save_path
        if source is not None and source.is_file() and _writable_scene(source):
            return source
        return Path.cwd() / f"{source.stem if source else 'scene'}.toml"

    def save(self, path: Path | None = None, quiet: bool = False) -> Path | None:
        """Write the scene as TOML (comments kept for unchanged keys); it reproduces the
        screen. Returns the path, or None: the reason, naming ``path``, in :attr:`error`, and
        said unless ``quiet`` (a script's event, which the CLI reports)."""
        target = path or self.default_save_path()
        try:
            text = scene_text(self.config, target, self._file_text())
            target.parent.mkdir(parents=True, exist_ok=True)
            write_atomic(target, lambda tmp: tmp.write_text(text, encoding="utf-8"))
        except WriteError as exc:
            return self._failed(f"not saved: {exc}", quiet)
        except OSError as exc:
            return self._failed(f"not saved: {target}: {_why(exc)}", quiet)
        if path is None:
            self.save_path = target
        self.message = f"saved {target}"
        self.say(self.message)
        return target

    def _file_text(self) -> str | None:
        """The scene file as it is now (its words, which a save keeps: edited since the demo
        started, hot-reloaded or not), else as it was when it was loaded."""
        source = self.config.source
        try:
            if source is not None and source.is_file():
                return source.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError):
            pass
        return self._original

    def screenshot(self, path: Path | None = None, quiet: bool = False) -> Path | None:
        """The scene's image of the frame shown (never the panel), at the scene's size
        (:meth:`scene_image`), its missing folders made. Returns the path, or None: the
        reason, naming ``path``, in :attr:`error`, and said unless ``quiet``."""
        if path is None:
            self.shots += 1
            stamp = time.strftime("%Y%m%d-%H%M%S")
            path = self.screenshot_dir / f"noisefx-{stamp}-{self.shots}.png"
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            write_png_atomic(path, self.scene_image())
        except OSError as exc:
            return self._failed(f"no screenshot: {path}: {_why(exc)}", quiet)
        self.say(f"screenshot: {path}")
        return path

    def _failed(self, error: str, quiet: bool) -> None:
        self.error = error
        if not quiet:
            self.say(error)
        return None

    # -- scripts -----------------------------------------------------------------------------------

    def run_event(self, event: Event, key: Callable[[str], None]) -> None:
        """One script event (``key`` presses a key the way the window does)."""
        a, v = event.action, event.value
        if a == "set":
            try:
                self.set_keys(v)
            except SceneError as exc:
                raise ScriptEventError(f"script event {event.index}: {exc}") from None
            if self.error:
                raise ScriptEventError(f"script event {event.index}: {self.error}")
        elif a == "key":
            if event.hold > 1 or v in ("W", "A", "S", "D", "Q", "E"):
                self.held[v] = event.hold
            else:
                key(v)
        elif a == "drag":
            (x0, y0), (x1, y1) = v
            self.drag(x1 - x0, y1 - y0)
        elif a == "scroll":
            self.scroll(v)
        elif a == "seek":
            self.timeline.seek(v)
        elif a == "pause":
            self.timeline.playing = False
        elif a == "play":
            self.timeline.playing = True
        elif a == "step":
            self.timeline.step(v)
        elif a == "speed":
            self.timeline.set_speed(v)
        elif a in ("screenshot", "save"):
            written = self.screenshot(v, quiet=True) if a == "screenshot" else \
                self.save(v, quiet=True)
            if written is None:
                raise ScriptEventError(f"script event {event.index}: {self.error}")
        elif a == "quit":
            self.quit = True


AFTER_DRAW = ("screenshot", "save", "quit")   # events that act on the frame just drawn


def _why(exc: OSError) -> str:
    """An OSError's reason without the (perhaps temporary) file it names."""
    return (exc.strerror or type(exc).__name__).lower()


def _writable_scene(path: Path) -> bool:
    """A user's scene file (not one of the bundled ones inside the package)."""
    try:
        path.resolve().relative_to(paths.SCENES_ROOT.resolve())
    except ValueError:
        return True
    return False
