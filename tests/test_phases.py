"""Phases over the shared targets, proved with the test passes: the opaque phase writes depth,
translucent passes are depth-tested but write none, blend as declared and read the depth copy;
the output step tone-maps and encodes; per-pass seeds; noise at camera-relative coordinates
through the far-origin path. Expected pixels are computed here in numpy from the scene values,
not read from a render."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from noisefx.gl.depth import DepthConvention
from noisefx.passes.spec import pass_seed
from noisefx.scene.loader import parse_scene
from noisefx.scene.overrides import apply_sets
from noisefx.scene.registry import BUILTIN
from noisefx.testing import compare
from tests import fixture_passes
from tests.frames import hosted

SPECS = BUILTIN + fixture_passes.SPECS
LIGHT = (0.3, 0.4, 1.0)
BOX_RGB = (0.8, 0.3, 0.2)
QUAD_RGB = (0.0, 0.1, 1.0)
BASE = f"""
[render]
size = [96, 64]
background = [0.2, 0.2, 0.2]
[camera]
position = [0.0, 1.0, 5.0]
target = [0.0, 1.0, 0.0]
fov = 40.0
[light]
direction = {list(LIGHT)}
color = [1.0, 1.0, 1.0]
ambient = 0.2
[test_box]
center = [0.0, 1.0, 0.0]
size = [2.0, 2.0, 1.0]
color = {list(BOX_RGB)}
"""


def decode(c) -> np.ndarray:
    return np.asarray(c, dtype=np.float64) ** 2.2


def display(linear) -> np.ndarray:
    """The output step in numpy: tone map (identity below 0.8, exponential shoulder) + encode."""
    x = np.asarray(linear, dtype=np.float64)
    mapped = np.where(x < 0.8, x, 0.8 + 0.2 * (1.0 - np.exp(-(x - 0.8) / 0.2)))
    return np.clip(mapped, 0, 1) ** (1 / 2.2) * 255.0


def box_linear() -> np.ndarray:
    """The box's front face (normal +z) as box.frag shades it: Lambert with the sun + ambient."""
    n = np.asarray(LIGHT) / np.linalg.norm(LIGHT)
    lambert = max(n[2], 0.0)
    return decode(BOX_RGB) * (1.0 * lambert * (1 - 0.2) + 0.2)


@dataclass(frozen=True)
class Frame:
    rgb: np.ndarray
    depth: np.ndarray            # window depths, top row first
    built: list[str]             # names of the GL objects the scene made
    convention: DepthConvention


def frame(ctx, text: str, sets: tuple[str, ...] = (), index: int = 0) -> Frame:
    cfg = apply_sets(parse_scene(text, Path("/x/s.toml"), specs=SPECS), list(sets))
    with hosted(ctx, cfg) as host:
        host.frame(index)
        return Frame(host.read_rgb(), host.targets.read_depth(),
                     [b.name for b in host.built()], host.depth)


def centre(img: np.ndarray) -> np.ndarray:
    h, w = img.shape[:2]
    return img[h // 2, w // 2].astype(np.float64)


def quad(z: float, **keys: object) -> str:
    extra = "".join(f"{k} = {v}\n" for k, v in keys.items())
    return (f"[test_quad]\ncenter = [0.0, 1.0, {z}]\nsize = 0.8\ncolor = {list(QUAD_RGB)}\n"
            f"alpha = 0.8\n{extra}")


def test_opaque_box_over_the_background(ctx) -> None:
    f = frame(ctx, BASE)
    assert f.convention.reversed and f.convention.float_depth   # GL 4.5 llvmpipe: reversed-Z
    assert np.abs(centre(f.rgb) - display(box_linear())).max() <= 1.0
    assert np.abs(f.rgb[0, 0].astype(float) - display(decode((0.2, 0.2, 0.2)))).max() <= 1.0
    # the box's front face is 4.5 from the camera: the depth buffer says so, to float precision
    d = f.convention.distance(f.depth[32, 48], 0.1, 1000.0)
    assert d == pytest.approx(4.5, rel=1e-5)
    assert f.depth[0, 0] == f.convention.clear     # nothing drawn there


@pytest.mark.parametrize("blend", ["premultiplied", "additive"])
def test_translucent_quad_blends_as_declared(ctx, blend: str) -> None:
    img = frame(ctx, BASE + quad(0.7, blend=f'"{blend}"')).rgb
    q, b, a = decode(QUAD_RGB), box_linear(), 0.8
    expected = q * a + b * (1 - a) if blend == "premultiplied" else q * a + b
    assert np.abs(centre(img) - display(expected)).max() <= 1.5


def test_translucent_is_depth_tested_and_writes_no_depth(ctx) -> None:
    alone = frame(ctx, BASE)
    behind = frame(ctx, BASE + quad(0.3))      # behind the box's front face
    assert np.array_equal(alone.rgb, behind.rgb)
    in_front = frame(ctx, BASE + quad(0.7))
    assert not np.array_equal(alone.rgb, in_front.rgb)
    assert np.array_equal(alone.depth, in_front.depth)
    assert np.array_equal(alone.depth, behind.depth)


@pytest.mark.parametrize("soft", [0.3, 0.8])
def test_translucent_reads_the_depth_copy(ctx, soft: float) -> None:
    # the quad is 0.2 in front of the box: alpha fades by clamp(0.2 / soft, 0, 1)
    img = frame(ctx, BASE + quad(0.7, soft=soft)).rgb
    a = 0.8 * min(0.2 / soft, 1.0)
    expected = decode(QUAD_RGB) * a + box_linear() * (1 - a)
    assert np.abs(centre(img) - display(expected)).max() <= 1.5


def test_depth_copy_is_built_only_with_a_translucent_pass(ctx) -> None:
    assert "target/depth_copy" not in frame(ctx, BASE).built
    assert "target/depth_copy" in frame(ctx, BASE + quad(0.7)).built


def test_exposure_scales_the_linear_image_before_the_tone_map(ctx) -> None:
    img = frame(ctx, BASE, ("render.exposure=2.5",)).rgb
    assert np.abs(centre(img) - display(2.5 * box_linear())).max() <= 1.5


# ---------------------------------------------------------------------------------------------
# seeds


def test_pass_seed_is_stable_and_differs_by_scene_seed_and_name() -> None:
    assert pass_seed(7, "fire") == pass_seed(7, "fire")
    seeds = {pass_seed(s, n) for s in range(20) for n in ("sky", "fire", "particles")}
    assert len(seeds) == 60 and all(0 <= s < 2**31 for s in seeds)


PATTERN = BASE + quad(0.7, pattern="true") + '[test_quad.noise]\nfunction = "fbm3"\nscale = 0.2\n'


def test_render_seed_changes_a_seeded_pass_and_the_same_seed_reproduces_it(ctx) -> None:
    one = frame(ctx, PATTERN, ("render.seed=1",)).rgb
    again = frame(ctx, PATTERN, ("render.seed=1",)).rgb
    two = frame(ctx, PATTERN, ("render.seed=2",)).rgb
    assert np.array_equal(one, again)
    assert not np.array_equal(one, two)
    # an explicit noise seed wins over the scene seed
    fixed = ("test_quad.noise.seed=5",)
    a = frame(ctx, PATTERN, ("render.seed=1", *fixed)).rgb
    b = frame(ctx, PATTERN, ("render.seed=2", *fixed)).rgb
    assert np.array_equal(a, b) and not np.array_equal(a, one)


# ---------------------------------------------------------------------------------------------
# camera-relative noise through the far-origin path


def _shifted(text: str, shift: float) -> str:
    """The scene with camera, box and quad moved by ``shift`` on every axis."""
    out = []
    for line in text.splitlines():
        key = line.split("=")[0].strip()
        if key in ("position", "target", "center"):
            xyz = [float(v) + shift for v in line.split("[")[1].rstrip("]").split(",")]
            line = f"{key} = [{xyz[0]!r}, {xyz[1]!r}, {xyz[2]!r}]"
        out.append(line)
    return "\n".join(out) + "\n"


@pytest.mark.parametrize("function", ["simplex3", "fbm3"])
def test_far_from_the_origin_the_noise_is_the_same_by_a_lattice_period(ctx, function) -> None:
    # back-end 1 repeats along (128, 128, 128) in noise space (the sum of the three true simplex
    # periods 256 (e_i - G3 (1,1,1)), G3 = 1/6); octave i of a fractal sum sees 2^i times it.
    # So moving everything by k * 128 * scale ~ 1e6 world units must give the same image, and
    # only the far-origin path (camera-relative points + the camera's lattice cell on the
    # CPU in float64) can: float32 world coordinates near 1e6 land in the wrong simplex.
    scale = 0.2
    text = BASE + quad(0.7, pattern="true") + \
        f'[test_quad.noise]\nfunction = "{function}"\nhash = 1\nscale = {scale}\n'
    near = frame(ctx, text).rgb
    k = 38_000
    shift = k * 128 * scale                       # 972800.0, exact in float64
    assert math.isclose(shift / (128 * scale), k)
    far = frame(ctx, _shifted(text, shift)).rgb
    result = compare(far, near)
    assert result.ok, result.summary()
    # and the pattern is anchored to the world: a shift that is not a period changes it
    off = frame(ctx, _shifted(text, shift + 0.37 * scale)).rgb
    assert not compare(off, near).ok
