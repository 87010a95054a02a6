"""Helpers for tests that need scenes and subprocess runs of the CLI. Hosting, frame readback
and pixel rays are in :mod:`tests.frames` (``hosted`` is re-exported here)."""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tests import gl_profile
from tests.frames import hosted as hosted  # the one hosting helper; re-exported for callers

ROOT = Path(__file__).resolve().parents[1]
GOLDEN_SIZE = (256, 144)
GOLDEN_FRAME = 45  # t = 1.5 s at the sky scene's 30 fps: mid-pan, sun in view


def run_cli(*args: str, env: dict[str, str] | None = None, cwd: Path | None = None,
            timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """``python -m noisefx ARGS`` in a subprocess (its own GL context), text output captured."""
    full_env = {**os.environ, **(env or {})}
    full_env["PYTHONPATH"] = str(ROOT) + os.pathsep + full_env.get("PYTHONPATH", "")
    return subprocess.run([sys.executable, "-m", "noisefx", *args], capture_output=True, text=True,
                          env=full_env, cwd=cwd or ROOT, timeout=timeout)


def read_png(path: Path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB"))


def write_scene(folder: Path, text: str, name: str = "scene.toml") -> Path:
    path = folder / name
    path.write_text(text)
    return path


@contextlib.contextmanager
def xvfb() -> Iterator[str]:
    """A DISPLAY for the window path for the duration of the block: the current one or a fresh
    Xvfb (stopped after). Skips without one, fails if ``NOISEFX_REQUIRE_XVFB`` is set (CI)."""
    display, proc = xvfb_display()
    if display is None:
        if os.environ.get("NOISEFX_REQUIRE_XVFB"):
            pytest.fail("NOISEFX_REQUIRE_XVFB is set but Xvfb is not installed")
        pytest.skip("no display and no Xvfb (apt-get install xvfb) for the window path")
    try:
        yield display
    finally:
        if proc is not None:
            proc.terminate()
            proc.wait(10)


def main_exit(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    """``noisefx ARGV`` in-process: (exit code, stderr), argparse's SystemExit included."""
    from noisefx.cli.main import main

    try:
        code = main(argv)
    except SystemExit as exc:
        code = int(exc.code or 0)
    return code, capsys.readouterr().err


def xvfb_display() -> tuple[str | None, subprocess.Popen[bytes] | None]:
    """A DISPLAY to use: the current one, or a fresh Xvfb (None when Xvfb is not installed)."""
    if os.environ.get("DISPLAY"):
        return os.environ["DISPLAY"], None
    xvfb = shutil.which("Xvfb")
    if not xvfb:
        return None, None
    for number in range(99, 120):
        if Path(f"/tmp/.X11-unix/X{number}").exists() or Path(f"/tmp/.X{number}-lock").exists():
            continue
        proc = subprocess.Popen([xvfb, f":{number}", "-screen", "0", "1024x768x24", "-nolisten",
                                 "tcp"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(100):
            if Path(f"/tmp/.X11-unix/X{number}").exists():
                return f":{number}", proc
            if proc.poll() is not None:
                break
            time.sleep(0.05)
        proc.kill()
    return None, None


def render_golden_frame(ctx, scene: str, sets: tuple[str, ...] = (),
                        frame: int = GOLDEN_FRAME) -> np.ndarray:
    """Frame ``frame`` of bundled ``scene`` at GOLDEN_SIZE with ``sets`` applied, as the
    8-bit RGB a golden compares (a fresh host, released after)."""
    from noisefx.scene.loader import load_scene
    from noisefx.scene.overrides import apply_sets

    cfg = apply_sets(load_scene(scene),
                     [f"render.size=[{GOLDEN_SIZE[0]}, {GOLDEN_SIZE[1]}]", *sets])
    refused_or_skip(ctx, cfg)
    with hosted(ctx, cfg) as host:
        host.frame(frame)
        return host.read_rgb()


def refused_or_skip(ctx, cfg) -> None:
    """Under the GL 4.1 profile (``tests/gl_profile.py``), for a scene with passes the
    profile cannot build: check the refusal - :class:`~noisefx.scene.host.UnbuildableError`,
    one line naming exactly those passes with the lines ``gl_profile.REFUSED`` gives, raised
    before any stage is compiled - then skip the golden, saying so. A scene it can build, or
    any scene outside the profile, passes through (a refusal there fails the test that hosts
    it)."""
    if not gl_profile.active():
        return
    from noisefx.gl.shaders import recording
    from noisefx.scene.host import SceneHost, UnbuildableError

    wanted = {name: line for name, line in gl_profile.REFUSED.items() if name in cfg.passes}
    if not wanted:
        return
    with recording() as stages, pytest.raises(UnbuildableError) as info:
        SceneHost(ctx, cfg)
    message = str(info.value)
    assert "\n" not in message
    assert info.value.missing == wanted, message
    assert stages == [], "stages compiled before the refusal"
    pytest.skip(f"refused on the GL 4.1 profile, as it must be: {message}")


def parse_text(text: str, source: Path | None = None, specs=None):
    """``text`` parsed as a scene file at ``source`` (a path that does not exist by default)
    with ``specs`` (the built-in passes by default)."""
    from noisefx.scene.loader import parse_scene

    return parse_scene(text, source or Path("/nonexistent/scene.toml"), specs=specs)


def scene_error(text: str, key: str, source: Path | None = None, specs=None):
    """Parse ``text`` (:func:`parse_text`) expecting a one-line SceneError about ``key`` that
    names the file first (:func:`expect_scene_error`); returns it."""
    err = expect_scene_error(lambda: parse_text(text, source, specs), key)
    assert str(err).startswith(err.file + ": ")
    return err


def expect_scene_error(parse, key: str):
    """Call ``parse()`` expecting a SceneError about ``key`` with a one-line message of the
    form ``file: key = value: allowed``; returns the error for further checks."""
    from noisefx.schema.kinds import SceneError

    with pytest.raises(SceneError) as info:
        parse()
    err = info.value
    message = str(err)
    assert "\n" not in message
    assert err.key == key, message
    assert f": {key} = " in message, message
    return err
