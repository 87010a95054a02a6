"""Our moderngl renderer of Dear ImGui's draw data (``noisefx.demo.imgui_renderer``), headless:
texture requests (create, sub-rectangle updates, destroy), buffer growth, ``vtx_offset``, and
the GL state it leaves behind (none changed: the next scene frame is bit for bit the same)."""

from __future__ import annotations

import moderngl
import numpy as np
import pytest

from noisefx.gl.rawgl import RawGL
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import with_overrides
from tests.frames import hosted
from tests.imgui_frames import (
    draw_frames,
    imgui_or_skip,
    imgui_session,
    release_framebuffer,
    rgb_framebuffer,
)

SIZE = (320, 180)


@pytest.fixture
def imgui():
    return imgui_or_skip()


@pytest.fixture
def fbo(ctx):
    fb = rgb_framebuffer(ctx, SIZE)
    yield fb
    release_framebuffer(fb)


def some_widgets(imgui, i: int) -> None:
    imgui.set_next_window_pos((10, 10))
    imgui.begin("test")
    imgui.text_unformatted("texture requests")
    imgui.slider_float("value", 0.25, 0.0, 1.0)
    imgui.checkbox("flag", True)
    imgui.end()


def gl_texture_pixels(texture: moderngl.Texture) -> np.ndarray:
    w, h = texture.size
    return np.frombuffer(texture.read(alignment=1), np.uint8).reshape(h, w, texture.components)


def test_the_font_atlas_is_created_then_destroyed_on_shutdown(ctx, fbo, imgui) -> None:
    with imgui_session(ctx) as session:
        draw_frames(session, fbo, lambda i: some_widgets(imgui, i))
        renderer = session.renderer
        assert renderer.requests["create"] == 1
        (atlas,) = list(imgui.get_platform_io().textures)
        assert atlas.status == imgui.ImTextureStatus.ok
        assert atlas.tex_id != 0 and list(renderer.textures) == [atlas.tex_id]
        texture = renderer.textures[atlas.tex_id]
        assert texture.size == (atlas.width, atlas.height) and texture.components == 4
        # the GL copy holds ImGui's pixels (uploaded top row first: ImGui's uv 0 = row 0)
        pixels = atlas.get_pixels_array().reshape(atlas.height, atlas.width, 4)
        assert np.array_equal(gl_texture_pixels(texture), pixels)
        renderer.shutdown()
        assert renderer.requests["destroy"] == 1 and renderer.textures == {}
        assert atlas.tex_id == 0
        # Destroyed, which ImGui itself turns into WantCreate while it still has the pixels
        # (ImTextureData::SetStatus), so a renderer made later would create it again
        assert atlas.status in (imgui.ImTextureStatus.destroyed,
                                imgui.ImTextureStatus.want_create)
        assert isinstance(texture.mglo, moderngl.InvalidObject)   # released


def test_updates_upload_the_new_glyphs(ctx, fbo, imgui) -> None:
    """New sizes of the font rasterize glyphs into the atlas (WantUpdates, sub-rectangles),
    or grow it (a new texture, the old one destroyed): either way the GL copy of every live
    texture equals ImGui's pixels afterwards."""

    def bigger_text(i: int) -> None:
        some_widgets(imgui, i)
        imgui.begin("big")
        for size in (20.0, 28.0 + i, 40.0 + 3 * i):
            imgui.push_font(None, size)
            imgui.text_unformatted(f"Glyphs at {size:.0f} px: 0123456789")
            imgui.pop_font()
        imgui.end()

    with imgui_session(ctx) as session:
        draw_frames(session, fbo, lambda i: some_widgets(imgui, i), frames=3)
        requests = session.renderer.requests
        assert requests["create"] == 1
        updates = requests["update"]
        draw_frames(session, fbo, bigger_text, frames=4)
        assert requests["update"] > updates
        live = [t for t in imgui.get_platform_io().textures
                if t.status == imgui.ImTextureStatus.ok]
        assert live and sorted(session.renderer.textures) == sorted(t.tex_id for t in live)
        for tex in live:
            pixels = tex.get_pixels_array().reshape(tex.height, tex.width, 4)
            assert np.array_equal(gl_texture_pixels(session.renderer.textures[tex.tex_id]),
                                  pixels)
        assert requests["destroy"] == requests["create"] - len(live)


def test_a_list_larger_than_the_buffers_draws_the_same(ctx, fbo, imgui) -> None:
    def many(i: int) -> None:
        some_widgets(imgui, i)
        imgui.begin("many")
        for k in range(40):
            imgui.text_unformatted(f"line {k} of text that needs many vertices")
        imgui.end()

    with imgui_session(ctx) as roomy:
        expected = draw_frames(roomy, fbo, many)
        assert roomy.renderer.capacity == (8192, 16384)     # never grew: the reference
    with imgui_session(ctx, vertices=16, indices=16) as tight:
        actual = draw_frames(tight, fbo, many)
        vertices, indices = tight.renderer.capacity
    assert vertices > 1000 and indices > 1000             # grew (a write past the end raises)
    assert np.array_equal(actual, expected)


def test_vtx_offset_is_honoured(ctx, fbo, imgui) -> None:
    """A command whose indices restart at its ``vtx_offset`` draws its own vertices."""
    red, green = imgui.IM_COL32(255, 0, 0, 255), imgui.IM_COL32(0, 255, 0, 255)
    offsets = []

    def two_rects(i: int) -> None:
        draw = imgui.get_foreground_draw_list()
        draw.add_rect_filled((10, 10), (50, 50), red)
        draw._cmd_header.vtx_offset = draw.vtx_buffer.size()   # what PrimReserve does past 64K
        draw._on_changed_vtx_offset()
        draw.add_rect_filled((100, 10), (150, 50), green)
        offsets.append([c.vtx_offset for c in draw.cmd_buffer])

    with imgui_session(ctx) as session:
        image = draw_frames(session, fbo, two_rects, frames=1)
    assert offsets[-1] == [0, 4]              # the second rect's indices are 0..3 again
    assert tuple(image[30, 30]) == (255, 0, 0)
    assert tuple(image[30, 125]) == (0, 255, 0)


# GL state the renderer touches, read back from the driver: (name, enum, values)
STATE = [("blend", 0x0BE2, 1), ("blend_src_rgb", 0x80C9, 1), ("blend_dst_rgb", 0x80C8, 1),
         ("blend_src_alpha", 0x80CB, 1), ("blend_dst_alpha", 0x80CA, 1),
         ("blend_equation_rgb", 0x8009, 1), ("blend_equation_alpha", 0x883D, 1),
         ("scissor_test", 0x0C11, 1), ("viewport", 0x0BA2, 4), ("depth_test", 0x0B71, 1),
         ("cull_face", 0x0B44, 1), ("framebuffer", 0x8CA6, 1), ("program_point_size", 0x8642, 1)]


def gl_state(raw: RawGL) -> dict[str, tuple[int, ...] | None]:
    state = {name: raw.integers(enum, n) for name, enum, n in STATE}
    if state["scissor_test"] == (1,):
        state["scissor_box"] = raw.integers(0x0C10, 4)
    return state


@pytest.mark.parametrize("setup", ["defaults", "changed"])
def test_no_gl_state_is_left_changed(ctx, fbo, imgui, setup: str) -> None:
    raw = RawGL.of(ctx)
    assert raw is not None
    fbo.use()
    if setup == "changed":      # someone else's state, unlike the renderer's own
        ctx.enable_only(moderngl.BLEND | moderngl.CULL_FACE)
        ctx.blend_func = moderngl.ONE, moderngl.ONE
        ctx.blend_equation = moderngl.MAX
        fbo.viewport = (3, 4, 200, 100)
        fbo.scissor = (5, 6, 70, 80)
    with imgui_session(ctx) as session:
        for i in range(3):
            session.begin_frame(SIZE, 1 / 60)
            some_widgets(imgui, i)
            before = gl_state(raw)
            session.end_frame()
            assert gl_state(raw) == before
            assert ctx.error == "GL_NO_ERROR"
        assert session.renderer.requests["create"] == 1    # it drew (and made its atlas)
    ctx.enable_only(moderngl.NOTHING)
    ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
    ctx.blend_equation = moderngl.FUNC_ADD
    fbo.scissor = None
    fbo.viewport = (0, 0, *SIZE)


def test_the_next_scene_frame_is_bit_identical(ctx, fbo, imgui) -> None:
    """A scene with blending, depth and textures (the fire over occluders) renders frame 12
    the same before and after the panel was drawn on the same context."""
    cfg = with_overrides(load_scene("fire_occluder"), size=(160, 90))
    with hosted(ctx, cfg) as host, imgui_session(ctx) as session:
        host.frame(12)
        before = host.read_rgb()
        draw_frames(session, fbo, lambda i: some_widgets(imgui, i))
        host.frame(12)
        after = host.read_rgb()
    assert before.std() > 1.0                       # the frame shows something
    assert np.array_equal(before, after)
