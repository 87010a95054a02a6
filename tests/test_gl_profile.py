"""The GL 4.1 profile (``tests/gl_profile.py``) is what it claims: Mesa with its environment is
an OpenGL 4.1 context without compute, storage buffers, image load/store and clip control,
which builds every pass but the particles, refuses those in one line before building anything,
and renders with the standard depth convention. The first two tests run in every run (a
subprocess with the profile's environment); the last only in the profile's own run
(``tools/test --gl41``), where it checks the session's context itself. A 4.1 context with
GL_ARB_clip_control uses reversed-Z, one without it does not."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from noisefx.gl.caps import Capabilities
from noisefx.passes.spec import unbuildable
from noisefx.scene.registry import BUILTIN
from tests import gl_profile
from tests.scenes import run_cli


@pytest.mark.gl41
def test_info_under_the_profile_says_which_passes_it_can_build() -> None:
    result = run_cli("info", "--json", env=gl_profile.ENV)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["gl_version"].startswith("4.1 "), report["gl_version"]
    assert report["version_code"] == 410
    wanted = {spec.name: gl_profile.REFUSED.get(spec.name, "yes") for spec in BUILTIN}
    assert report["passes"] == wanted


@pytest.mark.gl41
def test_a_scene_with_particles_is_refused_in_one_line_under_the_profile(
        tmp_path: Path) -> None:
    out = tmp_path / "frames"
    result = run_cli("capture", "showcase", "--frames", "1", "--size", "64x36",
                     "--out", str(out), env=gl_profile.ENV)
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1, result.stderr
    assert "cannot build 1 of 4 passes: particles needs " + gl_profile.REFUSED["particles"] \
        in result.stderr
    assert not out.exists()


@pytest.mark.gl41
def test_the_session_context_is_the_profiles(ctx) -> None:
    if not gl_profile.active():
        pytest.skip("not the GL 4.1 profile's run (tools/test --gl41)")
    from noisefx.effects.landscape.landscape import COUNTER_NEED
    from noisefx.gl.rawgl import RawGL
    from noisefx.scene.loader import load_scene
    from noisefx.scene.overrides import apply_sets
    from tests.frames import hosted

    caps = Capabilities.of(ctx)
    assert caps.version == 410
    assert not set(gl_profile.EXTENSIONS_OFF) & caps.extensions
    assert unbuildable(BUILTIN, caps) == gl_profile.REFUSED
    assert not RawGL.of(ctx).has_clip_control
    assert COUNTER_NEED.unmet(caps) is not None            # the landscape draws uncounted
    cfg = apply_sets(load_scene("landscape"), ["render.size=[32, 18]"])
    with hosted(ctx, cfg) as host:
        assert not host.depth.reversed                       # standard depth, as on a Mac
        host.frame(0)
        landscape = host.passes[host.pass_names().index("landscape")][1]
        assert landscape.counter_buffer is None


@pytest.mark.parametrize(("extensions", "clip_control"), [
    ("-GL_ARB_compute_shader", True),                         # 4.1 with GL_ARB_clip_control
    (gl_profile.ENV["MESA_EXTENSION_OVERRIDE"], False),       # the profile: without it
])
def test_clip_control_on_a_41_context_follows_the_extension(extensions: str,
                                                            clip_control: bool) -> None:
    """glClipControl is core in 4.5 and comes with GL_ARB_clip_control below it: a 4.1
    context uses reversed-Z exactly when it lists the extension."""
    probe = ("from noisefx.gl.context import create_headless\n"
             "from noisefx.gl.rawgl import RawGL\n"
             "gl = create_headless()\n"
             "print(gl.ctx.version_code, RawGL.of(gl.ctx).has_clip_control)\n")
    env = {**os.environ, **gl_profile.ENV, "MESA_EXTENSION_OVERRIDE": extensions}
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                            env=env, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["410", str(clip_control)]
