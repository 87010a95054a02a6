"""The landscape's normal split (``landscape.normal_split``): the low octaves' gradient per
vertex (evaluation shader), interpolated, the rest per pixel.

GPU against GPU: the split's shading normal against every octave per pixel (``off``) at a few
views, read from the linear HDR target with ``show_normals = true`` (float16: angles below
~0.05 degrees are its rounding). The split's octave count (the HDR alpha with
``show_normals``) against its float64 twin (``twin.common.split_count``), and the twin's
behaviour with the distance and the triangles' size. Renders are 320x180; every bound was
measured on llvmpipe (Mesa 22.3.6, LLVM 15) first, the measured values in the comments.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from noisefx.effects.landscape.studies.normals import normal_angles
from noisefx.effects.landscape.studies.twin_check import surface_of
from noisefx.effects.landscape.twin.common import focal_px, split_count
from noisefx.scene.config import SceneConfig
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets
from noisefx.schema.kinds import SceneError
from noisefx.study.depthview import terrain_mask
from noisefx.study.probe import read_hdr
from tests.frames import hosted
from tests.scenes import GOLDEN_SIZE

SIZE = (320, 180)
AUTO = ('landscape.normal_split="auto"', "landscape.split_triangles=16.0")
OFF = 'landscape.normal_split="off"'          # every octave per pixel


def scene(name: str, *sets: str) -> SceneConfig:
    """Bundled scene ``name`` at 320x180 with ``sets``."""
    return apply_sets(load_scene(name), [f"render.size=[{SIZE[0]}, {SIZE[1]}]", *sets])


def normals(ctx, name: str, index: int, *sets: str) -> np.ndarray:
    """Frame ``index``'s HDR with ``show_normals``: (h, w, 5), normal xyz, the split, and 1
    at terrain pixels (from the depth), 0 elsewhere; row 0 = the top row."""
    with hosted(ctx, scene(name, "landscape.show_normals=true", *sets)) as host:
        host.frame(index)
        terrain = terrain_mask(host.targets.read_depth(), host.depth)
        return np.dstack([read_hdr(host, alpha=True, top_first=True), terrain])


def angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Normal angles (degrees) of two :func:`normals` images at b's terrain pixels."""
    return normal_angles(a[..., :3], b[..., :3], b[..., 4] > 0.5)


def split_of(a: np.ndarray) -> np.ndarray:
    """The split (octaves per vertex) at a :func:`normals` image's terrain pixels."""
    return a[..., 3][a[..., 4] > 0.5]


# ---------------------------------------------------------------------------------------------
# the split normal against every octave per pixel

# (scene, frame): p95 and max angle, degrees, measured at split_triangles = 16
VIEWS = {("landscape", 180): (0.8, 2.6),        # measured: p95 0.67, max 2.14
         ("landscape", 45): (0.9, 3.2),         # measured: p95 0.77, max 2.66
         ("landscape_grazing", 0): (0.25, 0.8)}  # measured: p95 0.18, max 0.64


@pytest.mark.parametrize("view", list(VIEWS))
def test_the_split_normal_is_within_its_bound_of_every_octave_per_pixel(ctx, view) -> None:
    name, index = view
    off = normals(ctx, name, index, OFF)
    split = normals(ctx, name, index, *AUTO)
    got = angles(split, off)
    p95_bound, max_bound = VIEWS[view]
    assert got.size > 0.3 * SIZE[0] * SIZE[1]        # terrain in view
    assert np.percentile(got, 95) <= p95_bound
    assert got.max() <= max_bound
    assert np.percentile(got, 95) > 0.05            # the split is in use (not float16 noise)


def test_the_bound_falls_with_more_triangles_per_wavelength(ctx) -> None:
    """Interpolating an octave's gradient errs by ~(edge / wavelength)^2: p95 per doubling
    of split_triangles falls ~4x (measured 2.47, 0.67, 0.15 degrees at 8, 16, 32)."""
    off = normals(ctx, "landscape", 180, OFF)
    p95 = [np.percentile(angles(normals(ctx, "landscape", 180, AUTO[0],
                                        f"landscape.split_triangles={k}"), off), 95)
           for k in (8.0, 16.0, 32.0)]
    assert p95[0] > 2.5 * p95[1] > 2.5 ** 2 * p95[2]


def test_no_octave_per_vertex_is_every_octave_per_pixel(ctx) -> None:
    """split_octaves = 0: the per-pixel loop alone gives off's normal (float16 rounding:
    measured max 0.007-0.022 degrees)."""
    off = normals(ctx, "landscape", 180, OFF)
    split = normals(ctx, "landscape", 180, 'landscape.normal_split="fixed"',
                    "landscape.split_octaves=0.0")
    assert angles(split, off).max() < 0.1
    assert np.abs(split_of(split)).max() == 0.0


def test_the_split_off_compiles_none_of_it(ctx) -> None:
    """The split's code is a #define: off, the program is today's (the goldens hold it)."""
    for sets, on in (((OFF,), False), (AUTO, True)):
        with hosted(ctx, scene("landscape_grazing", *sets)) as host:
            host.frame(0)
            prog = next(p for spec, p, _ in host.passes if spec.name == "landscape").program
            assert (prog.get("u_split_k", None) is not None) is on


def test_the_split_off_renders_the_image_from_before_it_bit_for_bit(ctx) -> None:
    """The grazing golden from before the split (kept as landscape_grazing_split_off.png)
    equals the split-off render exactly on the renderer that made it (the golden test itself
    allows rounding; other renderers are left to it)."""
    golden = Path(__file__).parent / "golden" / "landscape_grazing_split_off"
    made_by = golden.with_suffix(".renderer.txt").read_text().strip()
    if made_by != ctx.info.get("GL_RENDERER", ""):
        pytest.skip(f"the golden was made by {made_by}")
    cfg = apply_sets(load_scene("landscape_grazing"),
                     [f"render.size=[{GOLDEN_SIZE[0]}, {GOLDEN_SIZE[1]}]", OFF])
    with hosted(ctx, cfg) as host:
        host.frame(0)
        image = host.read_rgb()
    expected = np.asarray(Image.open(golden.with_suffix(".png")).convert("RGB"))
    assert np.array_equal(image, expected)


# ---------------------------------------------------------------------------------------------
# the split octave from the screen size

def test_the_gpu_split_count_is_its_twin(ctx) -> None:
    """The interpolated split (HDR alpha) against split_count at each pixel's distance to
    the height bound's middle (the evaluation shader's; measured: p99 0.012 octaves, the
    interpolation of a log across a triangle)."""
    cfg = scene("landscape_grazing", *AUTO, "landscape.show_normals=true")
    with hosted(ctx, cfg) as host:
        surf = surface_of(host)
        alpha = read_hdr(host, alpha=True, top_first=True)[..., 3][surf.mask]
        rel = surf.world - surf.view.camera
        d = np.sqrt(rel[:, 0] ** 2 + (surf.view.camera[1] - surf.height_mid) ** 2
                    + rel[:, 2] ** 2)
        twin = split_count(d, cfg.landscape, surf.focal, surf.pass_.max_level,
                           surf.pass_.params.lacunarity)
    err = np.abs(alpha - twin)
    assert twin.max() > twin.min() + 2.0             # the view spans several counts
    assert np.percentile(err, 99) < 0.05
    assert err.max() < 0.2


def _counts(sets: tuple[str, ...] = AUTO, d: np.ndarray | None = None):
    cfg = scene("landscape", *sets)
    s = cfg.landscape
    focal = focal_px(cfg.camera.fov, SIZE[1])
    d = np.geomspace(1.0, 6000.0, 400) if d is None else d
    normal = np.clip(np.log2(focal * s.noise.scale / (d * s.normal_px)) + 1.0,
                     s.min_octaves, s.octaves)
    return s, focal, d, split_count(d, s, focal, float(s.max_level), 2.0), normal


def test_the_split_never_exceeds_the_pixels_count() -> None:
    for sets in (AUTO, (AUTO[0], "landscape.split_triangles=0.5"),
                 ('landscape.normal_split="fixed"', "landscape.split_octaves=16.0")):
        _, _, _, split, normal = _counts(sets)
        assert (split >= 0.0).all() and (split <= normal + 1e-12).all()


def test_where_the_edges_follow_the_distance_the_octaves_per_pixel_are_constant() -> None:
    """log2(16 * 6 / 1.5) = 6 octaves per pixel between the max_level clamp and the
    normal count's clamps."""
    s, focal, d, split, normal = _counts()
    free = ((d * s.target_px / focal > s.patch_size / s.max_level)
            & (d * s.target_px / focal < s.patch_size)
            & (normal > s.min_octaves) & (normal < s.octaves) & (split > 0.0))
    assert free.sum() > 50
    per_pixel = normal[free] - split[free]
    expected = np.log2(s.split_triangles * s.target_px / s.normal_px)
    assert np.allclose(per_pixel, expected)
    assert np.all(np.diff(split[free]) < 0.0)          # farther: coarser edges, fewer


def test_up_close_the_split_stops_growing_and_larger_triangles_put_fewer_per_vertex() -> None:
    """Inside the max_level clamp (edges patch_size / max_level) the per-vertex count is a
    constant, log2(scale / (split_triangles * edge)) + 1 (7.2 at the scene's 2 m); with
    max_level 4 the near triangles are 8x larger on screen and 3 octaves fewer go per
    vertex there, so the pixel takes 3 more."""
    s, focal, d, split, _ = _counts()
    clamped = d * s.target_px / focal < s.patch_size / s.max_level
    assert clamped.sum() > 20
    assert np.allclose(split[clamped], np.log2(s.noise.scale / (s.split_triangles * s.patch_size
                                                                 / s.max_level)) + 1.0)
    coarse = _counts((*AUTO, "landscape.max_level=4"))[3]
    assert np.allclose(split[:5] - coarse[:5], 3.0)


def test_triangles_larger_than_the_wavelengths_put_none_per_vertex(ctx) -> None:
    """Patches of 4 km at level 1: no octave spans 16 triangle edges, so the twin puts none
    per vertex and the GPU's normal is every octave per pixel (measured max 0.02 degrees);
    with the scene's 64 m patches the same view puts some per vertex far away and more
    as the edges shrink towards the camera."""
    big = ("landscape.extent=8192.0", "landscape.patch_size=4096.0", "landscape.max_level=1")
    assert _counts((*AUTO, *big))[3].max() == 0.0
    off = normals(ctx, "landscape_grazing", 0, OFF, *big)
    split_gpu = normals(ctx, "landscape_grazing", 0, *AUTO, *big)
    assert angles(split_gpu, off).max() < 0.1
    assert np.abs(split_of(split_gpu)).max() == 0.0
    split = _counts()[3]
    assert split[0] > split[-1] > 0.0


@pytest.mark.parametrize("key, value, says", [
    ("normal_split", '"sometimes"', "normal_split"),
    ("normal_split", "4", "normal_split"),
    ("split_triangles", "0.0", "split_triangles"),
    ("split_octaves", "-1.0", "split_octaves"),
    ("split_octaves", "17.0", "split_octaves"),
    ("show_normals", '"yes"', "show_normals"),
])
def test_bad_split_values_are_one_line_scene_errors(key: str, value: str, says: str) -> None:
    with pytest.raises(SceneError) as err:
        scene("landscape", f"landscape.{key}={value}")
    text = str(err.value)
    assert says in text and "\n" not in text
