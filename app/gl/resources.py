"""GL object creation with accounting: what a scene built, and how many bytes it holds.

Passes allocate through :class:`Resources` instead of the raw moderngl context, so the host can
list exactly what a scene needs (``host.built()``) and tests can assert that an absent section
built nothing.
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import moderngl

from noisefx.gl.shaders import ShaderCache

_TEXTURE_BYTES = {"f1": 1, "u1": 1, "i1": 1, "f2": 2, "u2": 2, "i2": 2, "f4": 4, "u4": 4,
                  "i4": 4}


@dataclass(frozen=True)
class Built:
    """One GL object a scene created."""

    kind: str    # "program", "buffer", "texture", "framebuffer", "vertex_array"
    name: str    # who made it and what for, e.g. "sky/sky.frag" or "target/color"
    bytes: int   # GPU memory it holds (0 for programs and framebuffers)
    owner: str = ""  # the pass it was made for ("" = the host: targets, output step)


class Resources:
    """Creates GL objects on ``ctx`` and records each one."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.items: list[tuple[Built, Any]] = []
        self.shaders = ShaderCache(ctx, on_build=self._record_program)
        self.owner = ""

    @contextlib.contextmanager
    def owned_by(self, owner: str) -> Iterator[None]:
        """Objects made inside the block are recorded as ``owner``'s (a pass name)."""
        previous, self.owner = self.owner, owner
        try:
            yield
        finally:
            self.owner = previous

    def _record_program(self, kind: str, name: str, obj: Any) -> None:
        self.items.append((Built(kind, name, 0, self.owner), obj))

    def record(self, kind: str, name: str, obj: Any) -> None:
        """Take over an object made elsewhere (e.g. by the noise bindings): it is listed in
        :meth:`built`, counted in :meth:`total_bytes` and released with the rest."""
        nbytes = 0
        if kind == "buffer":
            nbytes = obj.size
        elif kind == "texture":
            w, h = obj.size
            nbytes = w * h * obj.components * _TEXTURE_BYTES.get(obj.dtype, 4)
        self._add(kind, name, nbytes, obj)

    def _add(self, kind: str, name: str, nbytes: int, obj: Any) -> Any:
        self.items.append((Built(kind, name, int(nbytes), self.owner), obj))
        return obj

    def program(self, **stages: Any) -> moderngl.Program:
        """See :meth:`ShaderCache.program` (stage files, ``defines``, ``varyings``,
        ``search``); cached programs are recorded once."""
        return self.shaders.program(**stages)

    def buffer(self, name: str, data: bytes | None = None, reserve: int = 0) -> moderngl.Buffer:
        buf = self.ctx.buffer(data, reserve=reserve) if data is not None else \
            self.ctx.buffer(reserve=reserve)
        return self._add("buffer", name, buf.size, buf)

    def texture(self, name: str, size: tuple[int, int], components: int,
                data: bytes | None = None, dtype: str = "f1") -> moderngl.Texture:
        tex = self.ctx.texture(size, components, data, dtype=dtype)
        nbytes = size[0] * size[1] * components * _TEXTURE_BYTES.get(dtype, 4)
        return self._add("texture", name, nbytes, tex)

    def texture3d(self, name: str, size: tuple[int, int, int], components: int,
                  data: bytes | None = None, dtype: str = "f4") -> moderngl.Texture3D:
        tex = self.ctx.texture3d(size, components, data, dtype=dtype)
        nbytes = size[0] * size[1] * size[2] * components * _TEXTURE_BYTES.get(dtype, 4)
        return self._add("texture", name, nbytes, tex)

    def compute(self, path: str, defines: Any = None) -> moderngl.ComputeShader:
        """A compute shader (see :meth:`ShaderCache.compute`), recorded like programs."""
        return self.shaders.compute(path, defines)

    def depth_texture(self, name: str, size: tuple[int, int]) -> moderngl.Texture:
        tex = self.ctx.depth_texture(size)
        return self._add("texture", name, size[0] * size[1] * 4, tex)

    def framebuffer(self, name: str, color: list[Any], depth: Any = None) -> moderngl.Framebuffer:
        return self._add("framebuffer", name, 0, self.ctx.framebuffer(color, depth))

    def vertex_array(self, name: str, program: moderngl.Program, content: list[Any] | None = None,
                     **kwargs: Any) -> moderngl.VertexArray:
        vao = self.ctx.vertex_array(program, content or [], **kwargs)
        return self._add("vertex_array", name, 0, vao)

    def built(self) -> list[Built]:
        """Every object created so far, in creation order."""
        return [b for b, _ in self.items]

    def total_bytes(self) -> int:
        return sum(b.bytes for b in self.built())

    def release_prefix(self, prefix: str) -> None:
        """Release the objects whose name starts with ``prefix`` (e.g. ``"target/"``)."""
        self._unbind()
        for item in [i for i in self.items if i[0].name.startswith(prefix)][::-1]:
            item[1].release()
            self.items.remove(item)

    def release_owned(self, owner: str, keep: Callable[[Built, Any], bool]) -> None:
        """Release ``owner``'s objects except those ``keep(built, obj)`` holds on to (a pass
        built again: its cached programs and the shared noise tables stay)."""
        self._unbind()
        for item in [i for i in self.items if i[0].owner == owner][::-1]:
            if not keep(*item):
                item[1].release()
                self.items.remove(item)

    def retag(self, old: str, new: str) -> None:
        """Record ``old``'s objects as ``new``'s (a trial build that succeeded or failed)."""
        self.items = [(dataclasses.replace(b, owner=new) if b.owner == old else b, obj)
                      for b, obj in self.items]

    def release_objects(self, objs: list[Any]) -> None:
        """Release these objects (made here) and forget them."""
        ids = {id(o) for o in objs}
        self._unbind()
        for item in [i for i in self.items if id(i[1]) in ids]:
            item[1].release()
            self.items.remove(item)

    def _unbind(self) -> None:
        # Deleting the bound framebuffer leaves moderngl re-binding a dead name later
        # (GL_INVALID_OPERATION): bind the default framebuffer first.
        self.ctx.detect_framebuffer(0).use()

    def release(self) -> None:
        """Release everything (programs included) in reverse creation order."""
        self._unbind()
        for _, obj in reversed(self.items):
            obj.release()
        self.items.clear()
        self.shaders = ShaderCache(self.ctx, on_build=self._record_program)
