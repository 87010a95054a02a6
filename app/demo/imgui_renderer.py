"""Draws Dear ImGui's draw data with moderngl (our own renderer: no PyOpenGL, no
moderngl-window, whose ImGui integration breaks with imgui-bundle >= 1.92).

What it does, per :meth:`ImGuiRenderer.render`:

* **Textures** (ImGui 1.92's ``ImTextureData`` requests, ``RendererHasTextures``): WantCreate
  makes an RGBA8 (or, for ``alpha8``, a one-channel) texture from the pixels and stores its id
  back; WantUpdates uploads each updated sub-rectangle; WantDestroy (once ImGui no longer uses
  it in flight) releases it. Each ends with the status set to OK or Destroyed. Ids are our own
  small integers, never 0 (ImGui's "no texture").
* **Geometry**: every draw list's vertices and indices go into one vertex and one index buffer,
  grown (orphaned at twice the size) when a list needs more, never overflowing. Each command
  draws its index range with its texture and its clip rectangle as the scissor box;
  ``vtx_offset`` (``RendererHasVtxOffset``) is added to the command's indices on the CPU (our
  indices are 32-bit, imgui_bundle's ``ImDrawIdx``, so the sum always fits).
* **State**: it draws into the framebuffer bound when it is called (the window after
  ``present``, or a test's offscreen image), blending straight alpha as ImGui expects (colour
  ``SRC_ALPHA, ONE_MINUS_SRC_ALPHA``; alpha ``ONE, ONE_MINUS_SRC_ALPHA``) with depth test and
  culling off, and puts back what it changed: the enable flags and the framebuffer (``ctx.scope``),
  the blend function and equation (read back through :mod:`noisefx.gl.rawgl`, GL's defaults
  without it), that framebuffer's viewport and scissor. Its texture sits on moderngl's
  ``default_texture_unit``, the unit :class:`noisefx.gl.slots.Slots` keeps free for moderngl
  itself, so no scene binding is disturbed.
"""

from __future__ import annotations

import ctypes
from collections import Counter
from dataclasses import dataclass
from types import ModuleType
from typing import Any

import moderngl
import numpy as np

from noisefx.gl.rawgl import RawGL
from noisefx.gl.shaders import ShaderCache

VERTEX_FORMAT = "2f 2f 4f1"        # ImDrawVert: pos, uv, col (RGBA8, normalized)
VERTEX_ATTRIBUTES = ("in_position", "in_uv", "in_color")
INITIAL_VERTICES = 8192
INITIAL_INDICES = 16384

_GL_BLEND_SRC_RGB, _GL_BLEND_DST_RGB = 0x80C9, 0x80C8
_GL_BLEND_SRC_ALPHA, _GL_BLEND_DST_ALPHA = 0x80CB, 0x80CA
_GL_BLEND_EQUATION_RGB, _GL_BLEND_EQUATION_ALPHA = 0x8009, 0x883D
_GL_SCISSOR_TEST = 0x0C11
_DEFAULT_BLEND = ((moderngl.ONE, moderngl.ZERO, moderngl.ONE, moderngl.ZERO),
                  (moderngl.FUNC_ADD, moderngl.FUNC_ADD))


@dataclass(frozen=True)
class TextureInfo:
    """One texture the renderer holds for ImGui (for tests and accounting)."""

    tex_id: int
    size: tuple[int, int]
    components: int


class ImGuiRenderer:
    """Renders ``imgui.get_draw_data()`` into the bound framebuffer of ``ctx``.

    ``imgui`` is the ``imgui_bundle.imgui`` module (see
    :func:`noisefx.demo.imgui_import.load_imgui`); the ImGui context must be current when the
    renderer is made (it sets the backend flags and texture limits there). ``vertices`` /
    ``indices``: the buffers' first capacity.
    """

    def __init__(self, ctx: moderngl.Context, imgui: ModuleType, *,
                 vertices: int = INITIAL_VERTICES, indices: int = INITIAL_INDICES) -> None:
        self.ctx, self.imgui = ctx, imgui
        self.vertex_size, self.index_size = int(imgui.VERTEX_SIZE), int(imgui.INDEX_SIZE)
        offsets = (imgui.VERTEX_BUFFER_POS_OFFSET, imgui.VERTEX_BUFFER_UV_OFFSET,
                   imgui.VERTEX_BUFFER_COL_OFFSET)
        if self.vertex_size != 20 or tuple(offsets) != (0, 8, 16) or self.index_size not in (2, 4):
            raise RuntimeError(f"unexpected ImDrawVert layout {self.vertex_size} {offsets} or "
                               f"index size {self.index_size}")
        self._index_dtype = np.uint16 if self.index_size == 2 else np.uint32
        self.raw = RawGL.of(ctx)
        self.program = ShaderCache(ctx).program(vertex="demo/imgui.vert",
                                                fragment="demo/imgui.frag")
        self.vbo = ctx.buffer(reserve=max(1, vertices) * self.vertex_size, dynamic=True)
        self.ibo = ctx.buffer(reserve=max(1, indices) * 4, dynamic=True)
        self.vao = ctx.vertex_array(self.program, [(self.vbo, VERTEX_FORMAT, *VERTEX_ATTRIBUTES)],
                                    index_buffer=self.ibo, index_element_size=4)
        self.unit = int(ctx.default_texture_unit)
        self.program["u_texture"].value = self.unit
        self.textures: dict[int, moderngl.Texture] = {}
        self.requests: Counter[str] = Counter()   # "create", "update", "destroy" handled
        self._next_id = 1
        self._closed = False
        io = imgui.get_io()
        io.backend_flags |= (imgui.BackendFlags_.renderer_has_textures
                             | imgui.BackendFlags_.renderer_has_vtx_offset)
        limit = int(ctx.info.get("GL_MAX_TEXTURE_SIZE", 4096))
        platform = imgui.get_platform_io()
        platform.renderer_texture_max_width = limit
        platform.renderer_texture_max_height = limit

    # -- textures -------------------------------------------------------------------------------

    def update_textures(self, textures: Any) -> None:
        """Handle every request in ``textures`` (ImDrawData.Textures, or the platform list)."""
        status = self.imgui.ImTextureStatus
        for tex in list(textures or ()):
            if tex.status == status.want_create:
                self._create(tex)
            elif tex.status == status.want_updates:
                self._update(tex)
            elif tex.status == status.want_destroy and tex.unused_frames > 0:
                self._destroy(tex)

    def _create(self, tex: Any) -> None:
        components = self._components(tex)
        pixels = np.ascontiguousarray(tex.get_pixels_array())
        texture = self.ctx.texture((tex.width, tex.height), components, pixels.tobytes())
        texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        texture.repeat_x = texture.repeat_y = False
        if components == 1:
            texture.swizzle = "111R"           # alpha8: white with the coverage as alpha
        tex_id, self._next_id = self._next_id, self._next_id + 1
        self.textures[tex_id] = texture
        tex.set_tex_id(tex_id)
        tex.set_status(self.imgui.ImTextureStatus.ok)
        self.requests["create"] += 1

    def _update(self, tex: Any) -> None:
        texture = self.textures[int(tex.tex_id)]
        components = self._components(tex)
        full = np.asarray(tex.get_pixels_array()).reshape(tex.height, tex.width, components)
        for r in list(tex.updates):
            x, y, w, h = int(r.x), int(r.y), int(r.w), int(r.h)
            if w <= 0 or h <= 0:
                continue
            block = np.ascontiguousarray(full[y:y + h, x:x + w])
            texture.write(block.tobytes(), viewport=(x, y, w, h))
        tex.set_status(self.imgui.ImTextureStatus.ok)
        self.requests["update"] += 1

    def _destroy(self, tex: Any) -> None:
        texture = self.textures.pop(int(tex.tex_id), None)
        if texture is not None:
            texture.release()
        tex.set_tex_id(0)
        tex.set_status(self.imgui.ImTextureStatus.destroyed)
        self.requests["destroy"] += 1

    def _components(self, tex: Any) -> int:
        fmt = self.imgui.ImTextureFormat
        if tex.format == fmt.rgba32:
            return 4
        if tex.format == fmt.alpha8:
            return 1
        raise RuntimeError(f"ImGui texture format {tex.format} is not handled")

    def texture_info(self) -> list[TextureInfo]:
        """The textures held now, by id."""
        return [TextureInfo(i, tuple(t.size), t.components)
                for i, t in sorted(self.textures.items())]

    # -- drawing --------------------------------------------------------------------------------

    def render(self, draw_data: Any) -> None:
        """Handle the texture requests, then draw ``draw_data`` into the bound framebuffer."""
        self.update_textures(draw_data.textures)
        scale_x, scale_y = draw_data.framebuffer_scale.x, draw_data.framebuffer_scale.y
        fb_w = int(draw_data.display_size.x * scale_x)
        fb_h = int(draw_data.display_size.y * scale_y)
        if fb_w <= 0 or fb_h <= 0 or draw_data.cmd_lists_count == 0:
            return
        fbo = self.ctx.fbo
        viewport, scissor = fbo.viewport, self._scissor_state(fbo)
        blend = self._blend_state()
        try:
            with self.ctx.scope(fbo, enable_only=moderngl.BLEND):
                self.ctx.blend_func = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA,
                                       moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)
                self.ctx.blend_equation = moderngl.FUNC_ADD
                fbo.viewport = (0, 0, fb_w, fb_h)
                self.program["u_display_pos"].value = (draw_data.display_pos.x,
                                                       draw_data.display_pos.y)
                self.program["u_display_size"].value = (draw_data.display_size.x,
                                                        draw_data.display_size.y)
                origin = (draw_data.display_pos.x, draw_data.display_pos.y)
                for draw_list in draw_data.cmd_lists:
                    self._draw_list(draw_list, fbo, origin, (scale_x, scale_y), (fb_w, fb_h))
        finally:
            fbo.scissor = scissor
            fbo.viewport = viewport
            self.ctx.blend_func, self.ctx.blend_equation = blend

    def _draw_list(self, draw_list: Any, fbo: moderngl.Framebuffer,
                   origin: tuple[float, float], scale: tuple[float, float],
                   fb_size: tuple[int, int]) -> None:
        n_vtx, n_idx = draw_list.vtx_buffer.size(), draw_list.idx_buffer.size()
        if n_vtx == 0 or n_idx == 0:
            return
        commands = list(draw_list.cmd_buffer)
        vertices = (ctypes.c_char * (n_vtx * self.vertex_size)).from_address(
            draw_list.vtx_buffer.data_address())
        indices = np.frombuffer((ctypes.c_char * (n_idx * self.index_size)).from_address(
            draw_list.idx_buffer.data_address()), dtype=self._index_dtype).astype(np.uint32)
        for cmd in commands:
            if cmd.vtx_offset:
                indices[cmd.idx_offset:cmd.idx_offset + cmd.elem_count] += cmd.vtx_offset
        self._ensure(self.vbo, n_vtx * self.vertex_size)
        self._ensure(self.ibo, n_idx * 4)
        self.vbo.write(memoryview(vertices))
        self.ibo.write(indices.tobytes())
        fb_w, fb_h = fb_size
        for cmd in commands:
            if cmd.elem_count == 0:
                continue
            clip = cmd.clip_rect
            x0 = max(0.0, (clip.x - origin[0]) * scale[0])
            y0 = max(0.0, (clip.y - origin[1]) * scale[1])
            x1 = min(float(fb_w), (clip.z - origin[0]) * scale[0])
            y1 = min(float(fb_h), (clip.w - origin[1]) * scale[1])
            if x1 <= x0 or y1 <= y0:
                continue
            fbo.scissor = (int(x0), int(fb_h - y1), int(x1 - x0), int(y1 - y0))
            texture = self.textures.get(int(cmd.tex_ref.get_tex_id()))
            if texture is None:
                continue                        # an id we never made: nothing to sample
            texture.use(self.unit)
            self.vao.render(moderngl.TRIANGLES, vertices=cmd.elem_count, first=cmd.idx_offset)

    @staticmethod
    def _ensure(buffer: moderngl.Buffer, nbytes: int) -> None:
        """Grow ``buffer`` (orphaned at twice the need) when ``nbytes`` do not fit."""
        if nbytes > buffer.size:
            buffer.orphan(max(nbytes, 2 * buffer.size))

    def _scissor_state(self, fbo: moderngl.Framebuffer) -> tuple[int, int, int, int] | None:
        """The bound framebuffer's scissor box, None when the scissor test is off (moderngl
        reports the full box either way; GL is asked where it can be)."""
        enabled = self.raw.integers(_GL_SCISSOR_TEST) if self.raw is not None else None
        box = tuple(fbo.scissor)
        if enabled is None:
            return None if box == (0, 0, *fbo.size) else box
        return box if enabled[0] else None

    def _blend_state(self) -> tuple[tuple[int, ...], tuple[int, ...]]:
        """The blend function and equation now (GL's defaults where they cannot be read)."""
        if self.raw is None:
            return _DEFAULT_BLEND
        funcs = [self.raw.integers(e) for e in (_GL_BLEND_SRC_RGB, _GL_BLEND_DST_RGB,
                                                _GL_BLEND_SRC_ALPHA, _GL_BLEND_DST_ALPHA)]
        equations = [self.raw.integers(e) for e in (_GL_BLEND_EQUATION_RGB,
                                                    _GL_BLEND_EQUATION_ALPHA)]
        if any(v is None for v in (*funcs, *equations)):
            return _DEFAULT_BLEND
        return (tuple(v[0] for v in funcs), tuple(v[0] for v in equations))  # type: ignore[index]

    @property
    def capacity(self) -> tuple[int, int]:
        """(vertices, indices) the buffers hold now."""
        return self.vbo.size // self.vertex_size, self.ibo.size // 4

    # -- shutdown -------------------------------------------------------------------------------

    def shutdown(self) -> None:
        """Destroy every texture ImGui still holds (status Destroyed), then our GL objects
        (idempotent)."""
        if self._closed:
            return
        self._closed = True
        status = self.imgui.ImTextureStatus
        for tex in list(self.imgui.get_platform_io().textures):
            if tex.ref_count == 1 and tex.status != status.destroyed and tex.tex_id:
                self._destroy(tex)
        for texture in self.textures.values():
            texture.release()
        self.textures.clear()
        io = self.imgui.get_io()
        io.backend_flags &= ~(self.imgui.BackendFlags_.renderer_has_textures
                              | self.imgui.BackendFlags_.renderer_has_vtx_offset)
        for obj in (self.vao, self.vbo, self.ibo, self.program):
            obj.release()
