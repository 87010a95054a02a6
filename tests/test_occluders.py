"""The occluders pass: the [[occluders]] section and its errors, the float64 geometry twin, the
GLSL signed distance field against it, rendered depth against the float64 ray casts (both
depth conventions), the camera inside a solid, what gets built, point lights on the occluders
and on the landscape (with the test emitter ``test_lamp``), and a lit golden.

Every tolerance below was measured on llvmpipe (Mesa 22.3.6, LLVM 15) first; the measured
values are in the comments.
"""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path
from typing import Any

import moderngl
import numpy as np
import pytest

from noisefx.cli.main import main
from noisefx.gl.depth import DepthConvention
from noisefx.gl.rawgl import GL_DEPTH_CLAMP, RawGL
from noisefx.gl.resources import Resources
from noisefx.passes import solids as geo
from noisefx.passes.api import LIBRARY_DEFINES, linear_rgb
from noisefx.passes.camera import CameraState
from noisefx.passes.solids import MAX_OCCLUDERS, Solid
from noisefx.scene.config import SceneConfig
from noisefx.scene.docs import reference_markdown
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import load_scene, parse_document
from noisefx.scene.overrides import apply_sets
from noisefx.scene.registry import BUILTIN
from noisefx.scene.services import scene_services
from noisefx.schema.fields import plain_document, spec_fields
from noisefx.schema.kinds import SceneError
from noisefx.testing import Golden
from tests import fixture_passes
from tests.frames import hosted, image_rays, read_hdr
from tests.scenes import (
    GOLDEN_FRAME,
    GOLDEN_SIZE,
    parse_text,
    scene_error,
    write_scene,
)

SPECS = BUILTIN + fixture_passes.SPECS
GLSL = Path(__file__).parent / "glsl"
RNG_SEED = 20261215

# three solids of every shape, rotated, for the SDF and the depth tests
SOLIDS = """
[[occluders]]
shape = "sphere"
center = [-1.1, 0.6, 0.0]
radius = 0.55
color = [0.8, 0.3, 0.2]
[[occluders]]
shape = "box"
center = [0.2, 0.5, -0.4]
size = [0.8, 0.6, 1.1]
rotation = [10.0, 35.0, -20.0]
color = [0.2, 0.4, 0.8]
[[occluders]]
shape = "capsule"
center = [0.9, 0.9, 0.8]
length = 1.0
radius = 0.25
rotation = [0.0, -40.0, 25.0]
color = [0.9, 0.8, 0.3]
"""
CAMERA = """
[render]
size = [160, 90]
[camera]
position = [0.3, 1.2, 4.0]
target = [0.0, 0.6, 0.0]
fov = 50.0
near = 0.1
far = 50.0
[light]
direction = [-0.4, 0.8, 0.5]
"""


def parse(text: str, specs=SPECS) -> SceneConfig:
    return parse_text(text, specs=specs)


def error(text: str, key: str) -> SceneError:
    """Parse ``text`` expecting a one-line SceneError about ``key`` (tests/scenes.py)."""
    return scene_error(text, key, specs=SPECS)


def interior(index: np.ndarray) -> np.ndarray:
    """Pixels whose 3x3 neighbourhood sees the same solid (or no solid): away from
    silhouettes, where a sub-pixel difference in the ray changes the hit completely."""
    pad = np.pad(index, 1, mode="edge")
    same = np.ones(index.shape, dtype=bool)
    h, w = index.shape
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            same &= pad[dy:dy + h, dx:dx + w] == index
    return same


def program_of(host: SceneHost, name: str) -> moderngl.Program:
    return next(p for spec, p, _ in host.passes if spec.name == name).program


# ---------------------------------------------------------------------------------------------
# 1. the section


def test_solids_parse_in_file_order_with_defaults() -> None:
    cfg = parse(SOLIDS)
    shapes = [s.shape for s in cfg.occluders.solids]
    assert shapes == ["sphere", "box", "capsule"]
    box = cfg.occluders.solids[1]
    assert box.size == (0.8, 0.6, 1.1) and box.rotation == (10.0, 35.0, -20.0)
    assert box.radius == Solid().radius          # a key the box does not use keeps its default
    one = parse("[[occluders]]\n").occluders.solids
    assert one == (Solid(),)
    assert list(parse("[[occluders]]\n").passes) == ["occluders"]


def test_zero_solids_is_an_empty_array() -> None:
    cfg = parse("occluders = []\n")
    assert cfg.occluders.solids == ()
    assert "occluders" in cfg.passes
    assert parse("").occluders is None


@pytest.mark.parametrize("text, key, needle", [
    ('[[occluders]]\nshape = "cube"', "occluders[0].shape", '"sphere", "box", "capsule"'),
    ('[[occluders]]\nshape = "capsul"', "occluders[0].shape", "did you mean 'capsule'"),
    ('[[occluders]]\n[[occluders]]\nradius = 0.0', "occluders[1].radius", "> 0"),
    ('[[occluders]]\nradius = -1', "occluders[0].radius", "> 0"),
    ('[[occluders]]\nradius = "big"', "occluders[0].radius", "got string"),
    ('[[occluders]]\nsize = [1.0, 0.0, 1.0]', "occluders[0].size", "element [1]"),
    ('[[occluders]]\nlength = -0.5', "occluders[0].length", "0..100000"),
    ('[[occluders]]\ncenter = [1.0, 2.0]', "occluders[0].center", "got 2 elements"),
    ('[[occluders]]\ncenter = 3', "occluders[0].center", "got integer"),
    ('[[occluders]]\nrotation = "x"', "occluders[0].rotation", "got string"),
    ('[[occluders]]\ncolor = [1.5, 0.0, 0.0]', "occluders[0].color", "0..1"),
    ('[[occluders]]\nshape = 1', "occluders[0].shape", "got integer"),
    ('[[occluders]]\nradious = 1', "occluders[0].radious", "did you mean 'radius'"),
    ("occluders = [1]", "occluders[0]", "a table with keys shape"),
    ('[occluders]\nshape = "box"', "occluders", "one [[occluders]] table per entry"),
    ("occluders = 3", "occluders", "got integer"),
])
def test_bad_solids_name_the_key(text: str, key: str, needle: str) -> None:
    assert needle in str(error(text, key))


@pytest.mark.parametrize("shape, key, value", [
    ("sphere", "length", "1.0"),              # its default, but written: still an error
    ("sphere", "size", "[1.0, 2.0, 3.0]"),
    ("sphere", "rotation", "[0.0, 30.0, 0.0]"),
    ("box", "radius", "0.2"),
    ("box", "length", "2.0"),
    ("capsule", "size", "[1.0, 1.0, 1.0]"),
])
def test_a_key_the_shape_does_not_use_is_an_error_naming_the_shape(shape: str, key: str,
                                                                  value: str) -> None:
    """A key written for a shape that ignores it (a sphere's length, size or rotation; a box's
    radius or length; a capsule's size) would be silently dropped: it is a one-line error
    naming the key and the shape. Left out, the same keys keep their defaults."""
    text = f'[[occluders]]\nshape = "box"\n[[occluders]]\nshape = "{shape}"\n{key} = {value}\n'
    err = error(text, f"occluders[1].{key}")
    assert err.allowed == f'not used by shape "{shape}"', str(err)
    used = {"sphere": "radius = 0.3", "box": "size = [1.0, 2.0, 3.0]\nrotation = [0.0, 30.0, 0.0]",
            "capsule": "radius = 0.1\nlength = 2.0\nrotation = [0.0, 30.0, 0.0]"}[shape]
    solid = parse(f'[[occluders]]\nshape = "{shape}"\n{used}\n').occluders.solids[0]
    assert getattr(solid, key) == getattr(Solid(), key)          # the default, unused


def test_an_unused_key_exits_2_with_one_line(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    scene = write_scene(tmp_path, CAMERA + '[[occluders]]\nshape = "sphere"\nlength = 0.5\n')
    out = tmp_path / "out"
    assert main(["capture", str(scene), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert 'occluders[0].length = 0.5: not used by shape "sphere"' in err, err
    assert not out.exists()


def test_at_most_sixteen_solids_and_the_message_names_the_limit() -> None:
    assert MAX_OCCLUDERS == 16
    assert len(parse("[[occluders]]\n" * 16).occluders.solids) == 16
    err = error("[[occluders]]\n" * 17, "occluders")
    assert "at most 16" in str(err) and "got 17" in str(err)


def test_set_reaches_one_entry_of_the_array_by_its_index() -> None:
    cfg = parse(SOLIDS)
    with pytest.raises(SceneError, match="array of tables"):
        apply_sets(cfg, ["occluders.radius=2"])
    edited = apply_sets(cfg, ["occluders[0].radius=2"]).occluders.solids
    assert edited[0].radius == 2.0 and edited[1:] == cfg.occluders.solids[1:]
    with pytest.raises(SceneError, match=r"occluders\[7\]\.radius = 2: occluders has 3 entries"):
        apply_sets(cfg, ["occluders[7].radius=2"])
    assert apply_sets(cfg, ["render.size=[64, 36]"]).occluders == cfg.occluders


def test_bad_solid_exits_2_with_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                         ) -> None:
    scene = write_scene(tmp_path, CAMERA + '[[occluders]]\nshape = "sphere"\nradius = 0\n')
    out = tmp_path / "out"
    assert main(["capture", str(scene), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "occluders[0].radius" in err, err
    assert not out.exists()


def test_reference_documents_the_array_with_every_key() -> None:
    text = reference_markdown()
    section = text.split("### `[[occluders]]`", 1)[1].split("\n### ", 1)[0]
    assert "At most 16 tables" in section and "`occluders = []`" in section
    for f in spec_fields(Solid):
        assert f"| `{f.name}` |" in section, f.name
        assert f.metadata["spec"].doc in section
    assert "### `[occluders]`" not in text and "occluders.solids" not in text


# ---------------------------------------------------------------------------------------------
# 2. the float64 twin


def test_rotation_is_rz_ry_rx_in_degrees() -> None:
    r = geo.rotation_matrix
    assert np.allclose(r((0, 0, 90)) @ [1, 0, 0], [0, 1, 0])
    assert np.allclose(r((0, 90, 0)) @ [1, 0, 0], [0, 0, -1])
    assert np.allclose(r((90, 0, 0)) @ [0, 1, 0], [0, 0, 1])
    # x first, then y: local y -> z (about x) -> x (about y); the other order gives z
    assert np.allclose(r((90, 90, 0)) @ [0, 1, 0], [1, 0, 0])
    m = r((10, 35, -20))
    assert np.allclose(m @ m.T, np.eye(3)) and np.isclose(np.linalg.det(m), 1.0)


def test_twin_distances_of_known_points() -> None:
    a = geo.solid_arrays(parse(SOLIDS).occluders.solids)
    sphere, box, capsule = (a.center[i] for i in range(3))
    assert geo.solid_sdf(a, sphere + np.array([0.0, 0.55 + 0.25, 0.0]))[0] == pytest.approx(0.25)
    assert geo.solid_sdf(a, sphere)[0] == pytest.approx(-0.55)
    # the box: 0.1 m outside its local +y face, and its centre (0.3 m from the nearest face)
    assert geo.solid_sdf(a, box + a.axes[1] @ [0.0, 0.4, 0.0])[1] == pytest.approx(0.1)
    assert geo.solid_sdf(a, box)[1] == pytest.approx(-0.3)
    # outside a box corner the distance is Euclidean
    corner = box + a.axes[1] @ np.array([0.4 + 0.03, 0.3 + 0.04, 0.55])
    assert geo.solid_sdf(a, corner)[1] == pytest.approx(0.05)
    # the capsule: beyond the end of its segment, and beside its middle
    end = capsule + a.axes[2] @ [0.5 + 0.25 + 0.2, 0.0, 0.0]
    assert geo.solid_sdf(a, end)[2] == pytest.approx(0.2)
    assert geo.solid_sdf(a, capsule + a.axes[2] @ [0.1, 0.0, 0.6])[2] == pytest.approx(0.35)
    assert geo.occluders_sdf([], np.zeros((4, 3))).tolist() == [geo.FAR] * 4


def test_twin_normal_is_the_gradient_of_the_twin_sdf() -> None:
    """Central differences (h = 1e-6 m) of the float64 SDF match the analytic unit gradient
    within 1e-6 at random points off the kinks (where two solids or two box faces are within
    1e-3 m of nearest, the gradient jumps)."""
    a = geo.solid_arrays(parse(SOLIDS).occluders.solids)
    rng = np.random.default_rng(RNG_SEED)
    pts = rng.uniform([-2.0, -0.5, -1.5], [2.0, 2.0, 2.0], size=(3000, 3))
    per = geo.solid_sdf(a, pts)
    gap = np.sort(per, axis=0)
    ok = gap[1] - gap[0] > 1e-3
    box_q = np.abs(geo.to_local(a, 1, pts)) - a.params[1, :3]
    top2 = np.sort(box_q, axis=-1)
    ok &= ~((per.argmin(axis=0) == 1) & (top2[:, 2] - top2[:, 1] < 1e-3) & (top2[:, 2] < 0))
    h = 1e-6
    grad = np.stack([(geo.occluders_sdf(a, pts + h * e) - geo.occluders_sdf(a, pts - h * e))
                     / (2 * h) for e in np.eye(3)], axis=-1)
    normal = geo.occluders_normal(a, pts)
    assert ok.sum() > 2500
    assert np.abs(grad - normal)[ok].max() < 1e-6
    assert np.allclose(np.linalg.norm(normal, axis=-1), 1.0)


def test_twin_ray_hits_lie_on_the_surface_and_nothing_is_crossed_before() -> None:
    a = geo.solid_arrays(parse(SOLIDS).occluders.solids)
    origin = np.array([0.3, 1.2, 4.0])
    rng = np.random.default_rng(RNG_SEED)
    target = rng.uniform([-2.0, -0.2, -1.2], [2.0, 1.8, 1.5], size=(4000, 3))
    d = target - origin
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    t, index = geo.ray_hits(a, origin, d)
    hit = np.isfinite(t)
    assert hit.sum() > 500 and (~hit).sum() > 500
    assert set(np.unique(index[hit])) == {0, 1, 2}
    points = origin + t[hit, None] * d[hit]
    assert np.abs(geo.occluders_sdf(a, points)).max() < 1e-9
    # march each ray up to its hit: the field stays positive (no solid crossed earlier)
    for u in np.linspace(0.0, 0.999, 40):
        assert (geo.occluders_sdf(a, origin + (u * t[hit])[:, None] * d[hit]) > 0.0).all()
    # missing rays stay outside every solid out to 10 m
    for u in np.linspace(0.0, 10.0, 200):
        assert (geo.occluders_sdf(a, origin + u * d[~hit]) > 0.0).all()


def test_twin_ray_from_inside_returns_the_exit() -> None:
    box = Solid(shape="box", center=(0.0, 0.0, 0.0), size=(2.0, 4.0, 6.0))
    t, index = geo.ray_hits([box], [0.0, 0.0, 0.0], np.eye(3))
    assert t.tolist() == [1.0, 2.0, 3.0] and index.tolist() == [0, 0, 0]


# ---------------------------------------------------------------------------------------------
# 3. the GLSL field against the twin


def gpu_field(ctx, solids: Any, camera: np.ndarray, rel: np.ndarray) -> np.ndarray:
    """(n, 4) float32 (sdf, normal) of lib/occluders.glsl at camera-relative points ``rel``
    (n = w * h, float32), uniforms from occluder_uniforms."""
    w = 64
    h = len(rel) // w
    res = Resources(ctx)
    try:
        prog = res.program(vertex="common/fullscreen.vert",
                           fragment="test_occluders/sdf_probe.frag", search=(GLSL,),
                           defines=LIBRARY_DEFINES)
        vao = res.vertex_array("probe", prog)
        pts = np.zeros((h, w, 4), dtype=np.float32)
        pts[..., :3] = rel.reshape(h, w, 3)
        tex = res.texture("points", (w, h), 4, pts.tobytes(), dtype="f4")
        tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        out = res.texture("out", (w, h), 4, dtype="f4")
        fbo = res.framebuffer("probe", [out])
        fbo.use()
        fbo.viewport = (0, 0, w, h)
        tex.use(0)
        prog["u_points"].value = 0
        for name, value in geo.occluder_uniforms(solids, camera).items():
            member = prog.get(name, None)
            if member is not None:
                member.value = value
        vao.render(moderngl.TRIANGLES, vertices=3)
        return np.frombuffer(out.read(), dtype=np.float32).reshape(h * w, 4).copy()
    finally:
        res.release()


def test_glsl_sdf_and_normal_match_the_float64_twin(ctx) -> None:
    """4096 random points around the three solids, the camera away from the origin (uniforms
    camera-relative), half of them within 1.3x a solid's bounding box. |sdf| within 2e-5 m
    (float32 over coordinates of a few metres; measured 1.6e-6), the normal within 2e-4 off
    the kinks (measured 5.6e-5: normalizing short offsets near a centre or the capsule's
    segment), unit length within 1e-5."""
    solids = parse(SOLIDS).occluders.solids
    a = geo.solid_arrays(solids)
    camera = np.array([12.5, -3.25, 40.0])
    rng = np.random.default_rng(RNG_SEED)
    # half the points anywhere around the solids, half within 1.3x each one's bounding box
    spread = rng.uniform([-2.2, -0.5, -1.6], [2.2, 2.0, 2.0], size=(2048, 3))
    near = [a.center[i] + (rng.uniform(-1.3, 1.3, size=(683, 3)) * a.bounds()[i]) @ a.axes[i].T
            for i in range(3)]
    world = np.concatenate([spread, *near])[:4096]
    rel = (world - camera).astype(np.float32)
    world = camera + rel.astype(np.float64)           # the points the GPU evaluates, exactly
    gpu = gpu_field(ctx, solids, camera, rel)
    sdf = geo.occluders_sdf(a, world)
    normal = geo.occluders_normal(a, world)
    err = np.abs(gpu[:, 0] - sdf)
    print(f"sdf max error {err.max():.2e} m")
    assert err.max() < 2e-5
    assert (sdf < 0).sum() > 500 and (sdf > 0).sum() > 2000          # inside and outside
    per = geo.solid_sdf(a, world)
    gap = np.sort(per, axis=0)
    ok = gap[1] - gap[0] > 1e-3
    q = np.abs(geo.to_local(a, 1, world)) - a.params[1, :3]
    top2 = np.sort(q, axis=-1)
    ok &= ~((per.argmin(axis=0) == 1) & (top2[:, 2] - top2[:, 1] < 1e-3) & (top2[:, 2] < 0))
    nerr = np.abs(gpu[:, 1:] - normal).max(axis=-1)
    print(f"normal max error {nerr[ok].max():.2e} over {ok.sum()} points")
    assert ok.sum() > 3500
    assert nerr[ok].max() < 2e-4
    assert np.allclose(np.linalg.norm(gpu[:, 1:], axis=-1), 1.0, atol=1e-5)


def test_glsl_field_without_solids(ctx) -> None:
    rel = np.zeros((64, 3), dtype=np.float32)
    gpu = gpu_field(ctx, [], np.zeros(3), rel)
    assert np.all(gpu[:, 0] == np.float32(geo.FAR))
    assert np.all(gpu[:, 1:] == [0.0, 1.0, 0.0])


# ---------------------------------------------------------------------------------------------
# 4. rendered depth against the float64 ray casts


@pytest.fixture(params=["reversed", "standard"])
def convention(request, monkeypatch) -> str:
    """The host's depth convention: reversed-Z (clip control, float depth: llvmpipe's) or GL's
    standard one (as on a driver without GL 4.5), forced by hiding glClipControl."""
    if request.param == "standard":
        monkeypatch.setattr(RawGL, "has_clip_control", property(lambda self: False))
    return request.param


@dataclasses.dataclass(frozen=True)
class DepthShot:
    """Frame 0 of a scene: the host's depth convention, window depth and linear HDR (top row
    first), the camera and its pixel rays (:func:`image_rays`)."""

    conv: DepthConvention
    depth: np.ndarray
    hdr: np.ndarray
    cam: CameraState
    rays: np.ndarray
    fwd: np.ndarray


def depth_shot(ctx, text: str) -> DepthShot:
    with hosted(ctx, parse(text)) as host:
        cam = host.camera_at(0.0)
        host.frame(0)
        return DepthShot(host.depth, host.targets.read_depth(),
                         read_hdr(host, top_first=True), cam, *image_rays(host, cam))


# relative tolerance of view distances from the depth buffer: float32 NDC z (a few ulps of
# ~1) becomes ~1e-7 z / near relative in distance with standard depth (24-bit too), far less
# with reversed-Z float depth. The rays (frames.image_rays) come from the host's float32
# view-projection, ~1e-7 rad from an analytic float64 camera basis: far below this, and
# silhouette pixels, where a ray's sub-pixel shift could change the hit, are left out
# (``interior``).
DEPTH_RTOL = {"reversed": 1e-5, "standard": 5e-5}


def test_rendered_depth_matches_the_float64_ray_cast(ctx, convention: str) -> None:
    """Every pixel whose 3x3 neighbourhood the twin sees on one solid: view distance within
    DEPTH_RTOL (measured: reversed 3.4e-6, standard 4.9e-6); pixels whose neighbourhood
    sees none keep the clear depth; the solids cover the pixels the twin says, each solid to
    within its silhouette (measured 0 interior pixels differ)."""
    shot = depth_shot(ctx, CAMERA + SOLIDS)
    conv, depth, hdr, cam, rays, fwd = (shot.conv, shot.depth, shot.hdr, shot.cam, shot.rays,
                                        shot.fwd)
    assert conv.reversed is (convention == "reversed")
    a = geo.solid_arrays(parse(SOLIDS).occluders.solids)
    t, index = geo.ray_hits(a, cam.position, rays)
    keep = interior(index)
    drawn = depth != conv.clear
    assert (drawn == (index >= 0))[keep].all()
    hit = keep & (index >= 0)
    for i in range(3):
        assert (hit & (index == i)).sum() > 100, i
    expected = t * (rays @ fwd)                         # distance along the view axis
    got = conv.distance(depth, cam.near, cam.far)
    rel = np.abs(got - expected)[hit] / expected[hit]
    print(f"{convention}: max relative depth error {rel.max():.2e} over {hit.sum()} px")
    assert rel.max() < DEPTH_RTOL[convention]
    assert np.isfinite(hdr).all()


def test_camera_inside_a_box_sees_its_walls(ctx, convention: str) -> None:
    """The camera inside a box (and a ball inside it too): every pixel is covered, by the inner
    walls or the ball, at the twin's distances (exit for the walls; within DEPTH_RTOL,
    measured reversed 2.2e-6, standard 1.35e-5); radiance finite and non-zero; the conftest
    checks no GL error."""
    text = CAMERA + """
[[occluders]]
shape = "box"
center = [0.0, 1.0, 0.5]
size = [6.0, 4.0, 9.0]
rotation = [0.0, 20.0, 0.0]
color = [0.6, 0.6, 0.6]
[[occluders]]
shape = "sphere"
center = [0.0, 0.6, 0.0]
radius = 0.5
"""
    shot = depth_shot(ctx, text)
    conv, depth, hdr, cam, rays, fwd = (shot.conv, shot.depth, shot.hdr, shot.cam, shot.rays,
                                        shot.fwd)
    a = geo.solid_arrays(parse(text).occluders.solids)
    t, index = geo.ray_hits(a, cam.position, rays)
    assert (index >= 0).all() and (index == 1).sum() > 100
    assert (depth != conv.clear).all()
    assert np.isfinite(hdr).all() and (hdr.max(axis=-1) > 0.0).all()
    keep = interior(index)
    got = conv.distance(depth, cam.near, cam.far)
    expected = t * (rays @ fwd)
    rel = np.abs(got - expected)[keep] / expected[keep]
    print(f"{convention}: inside, max relative depth error {rel.max():.2e}")
    assert rel.max() < DEPTH_RTOL[convention]


def test_a_box_crossing_the_far_plane_covers_what_the_ray_cast_sees(ctx, convention: str
                                                                    ) -> None:
    """A turned box whose near face is at ~15 m and whose far end is beyond the far plane
    (50 m): the pass rasterizes the box's back faces, and without depth clamping GL clipped
    the parts beyond the far plane away, with the pixels of the box's surface in front of them
    (measured on llvmpipe, both conventions: 4688 of the 5246 pixels the twin sees drawn).
    With GL_DEPTH_CLAMP on for the pass (``GLState.depth_clamp``) the faces rasterize and
    the fragment shader's own ray cast decides: every interior pixel the float64 twin sees
    on the box nearer than the far plane is drawn, at the twin's distance (within
    DEPTH_RTOL), and no other (hits beyond far stay clipped, by the shader)."""
    box = """
[[occluders]]
shape = "box"
center = [0.0, 0.6, -41.0]
size = [16.0, 9.0, 60.0]
rotation = [0.0, 12.0, 0.0]
"""
    shot = depth_shot(ctx, CAMERA + box)
    conv, depth, cam, rays, fwd = shot.conv, shot.depth, shot.cam, shot.rays, shot.fwd
    a = geo.solid_arrays(parse(box).occluders.solids)
    assert geo.occluders_sdf(a, np.array([[0.0, 0.6, 4.0 - cam.far]]))[0] < 0  # crosses far
    t, index = geo.ray_hits(a, cam.position, rays)
    expected = t * (rays @ fwd)
    seen = (index >= 0) & (expected < cam.far)
    keep = interior(np.where(seen, index, -1))
    drawn = depth != conv.clear
    print(f"{convention}: box pixels seen {seen.sum()}, drawn {drawn.sum()}")
    assert seen[keep].sum() > 1000
    assert (drawn == seen)[keep].all()
    got = conv.distance(depth, cam.near, cam.far)
    rel = np.abs(got - expected)[keep & seen] / expected[keep & seen]
    assert rel.max() < DEPTH_RTOL[convention]
    with hosted(ctx, parse(CAMERA + box)) as host:        # and it is off after the pass
        host.frame(0)
        raw = RawGL.of(ctx)
        assert raw is not None and raw.integers(GL_DEPTH_CLAMP) == (0,)


def test_occluders_meet_the_landscape_by_depth(ctx) -> None:
    """A ball half in the ground of the grazing landscape: the depth of the scene with both is
    exactly the nearer of the two passes' depths at every pixel (the ball's ray-cast depth and
    the terrain's rasterized depth compare in one buffer), and each wins somewhere (measured:
    the ball shows on 1018 pixels, the terrain hides 346 of its pixels)."""
    base = load_scene("landscape_grazing")
    raw = plain_document(base.raw)
    size = ["render.size=[160, 90]"]

    def depth_of(doc: dict[str, Any]) -> DepthShot:
        with hosted(ctx, apply_sets(parse_document(doc, base.source), size)) as host:
            cam = host.camera_at(0.0)
            host.frame(0)
            return DepthShot(host.depth, host.targets.read_depth(),
                             read_hdr(host, top_first=True), cam, *image_rays(host, cam))

    shot = depth_of(raw)
    land, conv, cam, rays, fwd = shot.depth, shot.conv, shot.cam, shot.rays, shot.fwd
    # the ball's centre on the terrain point seen at pixel (row 80, column 50), ~10 m away
    view = conv.distance(land[80, 50], cam.near, cam.far)
    centre = np.asarray(cam.position) + view / (rays[80, 50] @ fwd) * rays[80, 50]
    ball = {"shape": "sphere", "center": centre.tolist(), "radius": 1.5}
    only = depth_of({**{k: v for k, v in raw.items() if k != "landscape"},
                     "occluders": [ball]}).depth
    both = depth_of({**raw, "occluders": [ball]}).depth
    nearer = np.maximum(land, only) if conv.reversed else np.minimum(land, only)
    assert np.array_equal(both, nearer)
    on_ball = only != conv.clear
    shown = on_ball & (both == only) & (both != land)
    hidden = on_ball & (both == land) & (land != only)
    print(f"ball pixels {on_ball.sum()}: shown {shown.sum()}, hidden by terrain {hidden.sum()}")
    assert shown.sum() > 100 and hidden.sum() > 50



# ---------------------------------------------------------------------------------------------
# 5. what gets built


def test_occluders_only_scene_builds_nothing_of_the_landscape(ctx) -> None:
    cfg = parse(CAMERA + SOLIDS)
    assert cfg.landscape is None
    with hosted(ctx, cfg) as host:
        host.frame(0)
        built = host.built()
        assert host.pass_names() == ["occluders"]
        assert [b for b in built if b.owner == "landscape"] == []
        assert not any("landscape" in b.name for b in built)
        programs = [b.name for b in built if b.kind == "program" and b.owner == "occluders"]
        assert programs == ["occluders/occluders.vert+occluders/occluders.frag"]


def test_no_solids_compiles_and_draws_nothing(ctx) -> None:
    cfg = parse("occluders = []\n" + CAMERA)
    with hosted(ctx, cfg) as host:
        host.frame(0)
        assert host.pass_names() == ["occluders"]
        assert [b for b in host.built() if b.owner == "occluders"] == []
        assert (host.targets.read_depth() == host.depth.clear).all()


def test_counters_report_the_solids(ctx) -> None:
    with hosted(ctx, parse(CAMERA + SOLIDS)) as host:
        host.collect_stats = True
        host.frame(0)
        stats = {p.name: p for p in host.stats.passes}
    assert stats["occluders"].counters == {"solids": 3.0}
    assert stats["occluders"].primitives == 3 * 12


# ---------------------------------------------------------------------------------------------
# 6. point lights


LAMP = """
[test_lamp]
position = [0.2, 0.5, 1.2]
color = [3.0, 2.0, 1.0]
radius = 0.05
"""
GROUND = """
[[occluders]]
shape = "box"
center = [0.0, -0.25, 0.0]
size = [8.0, 0.5, 8.0]
color = [0.7, 0.7, 0.7]
"""


def test_lamp_lights_the_ground_as_the_formula_says(ctx) -> None:
    """Ground pixels (top face, normal +y) gain albedo * colour * cos / (d^2 + r^2) from the
    lamp, compared with the same scene without it: within 2e-3 x (lit + dark) (RGBA16F rounds
    each image to 2^-11 relative, float32 shading adds a little; measured 7.9e-4 x); nothing
    darker; and no light code at all without the lamp."""
    text = CAMERA + GROUND
    with hosted(ctx, parse(text)) as host:
        host.frame(0)
        dark = read_hdr(host, top_first=True)
        assert program_of(host, "occluders").get("u_point_count", None) is None
        assert host.point_lights == 0
    with hosted(ctx, parse(text + LAMP)) as host:
        cam = host.camera_at(0.0)
        host.frame(0)
        lit = read_hdr(host, top_first=True)
        assert program_of(host, "occluders").get("u_point_count", None) is not None
        rays, _ = image_rays(host, cam)
    ground = geo.solid_arrays(parse(GROUND).occluders.solids)
    t, index = geo.ray_hits(ground, cam.position, rays)
    keep = interior(index) & (index == 0)
    points = np.asarray(cam.position) + np.where(keep, t, 0.0)[..., None] * rays
    to = np.array([0.2, 0.5, 1.2]) - points
    d2 = np.sum(to * to, axis=-1)
    cos = np.maximum(to[..., 1] / np.sqrt(d2), 0.0)
    albedo = np.array(linear_rgb((0.7, 0.7, 0.7)))
    expected = albedo * np.array([3.0, 2.0, 1.0]) * (cos / (d2 + 0.05 ** 2))[..., None]
    gained = lit - dark
    err = np.abs(gained - expected)[keep] / (lit + dark)[keep]
    print(f"lamp on the ground: max error {err.max():.2e} x (lit + dark) over {keep.sum()} px, "
          f"largest gain {gained.max():.2f}")
    assert keep.sum() > 3000
    assert err.max() < 2e-3
    assert (gained[keep] >= 0.0).all() and gained.max() > 1.0


def test_lamp_lights_the_landscape_near_it_and_not_far(ctx) -> None:
    """The grazing landscape with a lamp 8 m ahead, 1.5 m above the ground: by the distance of
    each pixel's terrain point (from the depth buffer) to the lamp, the mean gain falls bin by
    bin (measured 0.31, 0.098, 0.031, 0.013, 0.0028 for 0-2, 2-3, 3-4, 4-6, 6-10 m; 0.39, 0.19,
    0.068, 0.031, 0.0058 on the scene's view before the octaves' shifts); terrain more
    than 300 m away changes by < 2e-3 (float16 rounding; measured 1.2e-4); without the emitter
    the landscape program has no light uniforms, with it has them."""
    base = load_scene("landscape_grazing")
    eye, target = np.asarray(base.camera.position), np.asarray(base.camera.target)
    ahead = (target - eye) * [1.0, 0.0, 1.0]
    lamp_at = eye + 8.0 * ahead / np.linalg.norm(ahead)
    lamp_at[1] = scene_services(base).ground.height(lamp_at[[0, 2]])[0] + 1.5
    lamp = {"position": lamp_at.tolist(), "color": [20.0, 14.0, 8.0], "radius": 0.1}
    raw = plain_document(base.raw)
    size = ["render.size=[160, 90]"]
    with hosted(ctx, apply_sets(parse_document(raw, base.source, specs=SPECS), size)) as host:
        cam = host.camera_at(0.0)
        host.frame(0)
        dark = read_hdr(host, top_first=True)
        view = host.depth.distance(host.targets.read_depth(), cam.near, cam.far)
        assert program_of(host, "landscape").get("u_point_count", None) is None
        rays, fwd = image_rays(host, cam)
    lit_doc = {**raw, "test_lamp": lamp}
    with hosted(ctx, apply_sets(parse_document(lit_doc, base.source, specs=SPECS), size)) as host:
        host.frame(0)
        lit = read_hdr(host, top_first=True)
        assert program_of(host, "landscape").get("u_point_count", None) is not None
    points = np.asarray(cam.position) + (view / (rays @ fwd))[..., None] * rays
    to_lamp = np.linalg.norm(points - lamp_at, axis=-1)
    gain = (lit - dark).mean(axis=-1)
    means = [float(gain[(to_lamp >= lo) & (to_lamp < hi)].mean())
             for lo, hi in ((0, 2), (2, 3), (3, 4), (4, 6), (6, 10))]
    far = (view > 300.0) & (view < 0.9 * cam.far)
    change = float(np.abs(lit - dark)[far].max())
    print(f"landscape: mean gain by distance {np.round(means, 4)}, far change {change:.1e}")
    assert means[0] > 0.2
    assert all(a > b for a, b in itertools.pairwise(means))
    assert far.sum() > 500 and change < 2e-3


# ---------------------------------------------------------------------------------------------
# 7. golden: the bundled scene lit by a lamp between the ball and the capsule


@pytest.mark.gl41
def test_occluders_lamp_golden(ctx, golden: Golden) -> None:
    base = load_scene("occluders", specs=SPECS)
    lamp = {"position": [-0.5, 0.3, 1.3], "color": [1.6, 0.9, 0.4], "radius": 0.05}
    cfg = apply_sets(parse_document({**plain_document(base.raw), "test_lamp": lamp}, base.source,
                                    specs=SPECS),
                     [f"render.size=[{GOLDEN_SIZE[0]}, {GOLDEN_SIZE[1]}]"])
    with hosted(ctx, cfg) as host:
        host.frame(GOLDEN_FRAME)
        image = host.read_rgb()
    golden("occluders_lamp", image)
