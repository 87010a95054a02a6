"""The one owner of the GL state that ``glsl/lib/noise`` programs need.

Any program that includes ``lib/noise`` (the samplers' ``sample.frag``, every render pass) is
compiled with :meth:`NoiseBindings.defines` (which carry :attr:`NoiseBindings.GLSL_DEFINES`, the
limits the noise GLSL reads: ``NOISE_MAX_OCTAVES``; every pass program also gets those through
``noisefx.passes.api.LIBRARY_DEFINES``) and, before each draw, bound with
:meth:`NoiseBindings.bind`, which sets whatever the program declares (members the compiler
dropped are skipped):

* ``u_noise_perm`` - back-end 1's permutation texture, one per seed, made on first use, on
  the texture unit :class:`noisefx.gl.slots.Slots` gives ``"noise_perm"``;
* ``NoiseGradients`` - back-end 1's gradient block, made once, when a back-end 1 program is
  first bound (binding point ``"NoiseGradients"``);
* ``NoiseOctaves`` - weights, lacunarity and octave count of fractal sums (binding point
  ``"NoiseOctaves"``). One buffer per distinct content (up to :data:`OCTAVE_BUFFERS`, then one
  shared buffer rewritten per bind): passes drawing with different fractal parameters in one
  frame then only rebind, never rewrite a buffer that an earlier, still queued draw reads
  (a write there makes the driver wait for that draw, or copy);
* ``u_noise_seed`` (back-ends 2 and 3), ``u_noise_time`` (flow noise), ``u_noise_period``
  (periodic Perlin);
* the far-origin uniforms (programs compiled with ``origin=True``) from an
  :class:`noisefx.noise.origin.OriginSplit`: ``u_noise_octave_cell`` / ``u_noise_octave_frac`` for
  fractal sums (declared by ``lib/noise/fractal.glsl``), ``u_noise_cell_origin`` /
  ``u_noise_frac_origin`` for single-octave functions (declared by the program itself, as
  ``glsl/noise/sample.frag`` does: it sets ``noise_cell_offset = u_noise_cell_origin`` and adds
  ``u_noise_frac_origin`` to its local point; for fractal sums they are sent as zeros, the
  octave uniforms carry the origin).

Nothing is created until a program that needs it is bound; every GL object made is listed in
:attr:`NoiseBindings.built` and passed to ``on_build(kind, name, obj)`` (the accounting
callback style of :class:`noisefx.gl.resources.Resources`). Texture units and bindings are shared
GL state: bind right before each draw.

Usage in a render pass (origin = camera in noise units, float64, each frame)::

    p = noise_params(fn, {"hash": 3, "octaves": 6}, far=True)
    prog = res.program(vertex=..., fragment=..., defines=bindings.defines(p, origin=True))
    split = origin_split(fn, camera_position / noise_scale, p.hash, p.lacunarity)
    bindings.bind(prog, fn, p, split)        # the shader gets (world - camera) / noise_scale
    vao.render()
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any

import moderngl
import numpy as np

from noisefx.gl.slots import Slots
from noisefx.noise.origin import OriginSplit, origin_split
from noisefx.noise.params import MAX_COORD, MAX_OCTAVES, NoiseParams, normalize
from noisefx.noise.permutation import perm_texture_data
from noisefx.noise.ref_flow import wrap_time
from noisefx.noise.ref_hash import gradient_block_bytes
from noisefx.noise.registry import NoiseFunction

OCTAVE_BUFFERS = 16          # distinct NoiseOctaves contents kept as their own buffers
_OCTAVE_FLOATS = MAX_OCTAVES + 4   # std140: vec4 weights[MAX_OCTAVES / 4], float lacunarity,
                                   # float octaves (+ pad)
assert MAX_OCTAVES % 4 == 0, "the NoiseOctaves block packs the weights in vec4s"


def noise_params(fn: NoiseFunction, given: Mapping[str, Any], far: bool = False
                 ) -> NoiseParams:
    """Validated parameters (:func:`noisefx.noise.params.normalize`) for ``fn``.

    ``far``: for the far-origin path, where flow-noise time is first wrapped mod 256 s in
    float64 (:func:`noisefx.noise.ref_flow.wrap_time`; every rotation repeats then), so float32
    time stays exact after days.
    """
    values = dict(given)
    if far and "time" in fn.params and "time" in values:
        values["time"] = wrap_time(values["time"])
    return normalize(fn, values)


class NoiseBindings:
    """Permutation textures, noise uniform blocks and noise uniforms; see the module."""

    # The limits glsl/lib/noise reads as defines (it checks each with #ifndef ... #error):
    # Python owns the values.
    GLSL_DEFINES: Mapping[str, int | float] = MappingProxyType(
        {"NOISE_MAX_OCTAVES": MAX_OCTAVES, "NOISE_MAX_COORD": MAX_COORD})

    def __init__(self, ctx: moderngl.Context, slots: Slots | None = None,
                 on_build: Callable[[str, str, Any], None] | None = None) -> None:
        self.ctx = ctx
        self.slots = slots if slots is not None else Slots.for_context(ctx)
        self.on_build = on_build
        self.built: list[tuple[str, str]] = []        # (kind, name) of every GL object made
        self._perm: dict[int, Any] = {}
        self._gradients: Any = None
        self._octaves: dict[bytes, Any] = {}
        self._shared_octaves: Any = None

    # -- compiling ---------------------------------------------------------------------------

    @staticmethod
    def defines(params: NoiseParams, origin: bool = False) -> dict[str, int]:
        """Defines for compiling a program that includes ``lib/noise``: the limits
        (:attr:`GLSL_DEFINES`), ``NOISE_HASH`` and, with ``origin``, ``NOISE_ORIGIN`` (the
        far-origin variant)."""
        defines = {**NoiseBindings.GLSL_DEFINES, "NOISE_HASH": int(params.hash)}
        if origin:
            defines["NOISE_ORIGIN"] = 1
        return defines

    # -- GL objects, made on first need ------------------------------------------------------

    def _note(self, kind: str, name: str, obj: Any) -> Any:
        self.built.append((kind, name))
        if self.on_build:
            self.on_build(kind, name, obj)
        return obj

    def permutation_texture(self, seed: int) -> Any:
        """Back-end 1's 256x257 R8UI texture for ``seed`` (made once per seed)."""
        if seed not in self._perm:
            tex = self.ctx.texture((256, 257), 1, perm_texture_data(seed).tobytes(),
                                   dtype="u1")
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self._perm[seed] = self._note("texture", f"noise_perm:seed{seed}", tex)
        return self._perm[seed]

    def gradient_buffer(self) -> Any:
        """The ``NoiseGradients`` uniform buffer (made once)."""
        if self._gradients is None:
            self._gradients = self._note("buffer", "NoiseGradients",
                                         self.ctx.buffer(gradient_block_bytes()))
        return self._gradients

    def octave_buffer(self, params: NoiseParams, size: int = 4 * _OCTAVE_FLOATS) -> Any:
        """A ``NoiseOctaves`` uniform buffer holding ``params``' weights, lacunarity and octave
        count (``size`` bytes: the block size the program reports)."""
        data = np.zeros(max(size // 4, _OCTAVE_FLOATS), dtype=np.float32)
        data[:MAX_OCTAVES] = params.weights
        data[MAX_OCTAVES], data[MAX_OCTAVES + 1] = params.lacunarity, params.octaves
        content = data.tobytes()
        buf = self._octaves.get(content)
        if buf is not None:
            return buf
        if len(self._octaves) < OCTAVE_BUFFERS:
            buf = self.ctx.buffer(content)
            self._octaves[content] = self._note("buffer",
                                                f"NoiseOctaves:{len(self._octaves) + 1}", buf)
            return buf
        if self._shared_octaves is None or self._shared_octaves.size != len(content):
            if self._shared_octaves is not None:
                self._shared_octaves.release()
            self._shared_octaves = self._note("buffer", "NoiseOctaves:shared",
                                              self.ctx.buffer(content))
        else:
            self._shared_octaves.write(content)
        return self._shared_octaves

    # -- binding -----------------------------------------------------------------------------

    def bind(self, program: Any, fn: NoiseFunction, params: NoiseParams,
             split: OriginSplit | None = None) -> None:
        """Set everything ``program`` declares for evaluating ``fn`` with ``params``.

        ``program`` was compiled with :meth:`defines` of the same hash back-end (a program whose
        members show another back-end is refused). ``split``: the far-origin split of the
        origin the program's points are local to (:func:`noisefx.noise.origin.origin_split`);
        ``None`` sends a zero origin to a far-origin program (for a fractal sum: the split of
        the zero origin, which carries the octaves' shifts).
        """
        p = params
        has = program.get
        perm, seed = has("u_noise_perm", None), has("u_noise_seed", None)
        if (perm is not None and p.hash != 1) or (seed is not None and p.hash == 1):
            raise ValueError(f"{fn.name}: program compiled for another hash back-end than "
                             f"{p.hash}; compile it with NoiseBindings.defines(params)")
        self._bind_origin(program, fn, p, split)
        if perm is not None:
            unit = self.slots.texture_unit("noise_perm")
            self.permutation_texture(p.seed).use(unit)
            perm.value = unit
        block = has("NoiseGradients", None)
        if block is not None:
            binding = self.slots.uniform_binding("NoiseGradients")
            block.binding = binding
            self.gradient_buffer().bind_to_uniform_block(binding)
        block = has("NoiseOctaves", None)
        if block is not None:
            binding = self.slots.uniform_binding("NoiseOctaves")
            block.binding = binding
            self.octave_buffer(p, block.size).bind_to_uniform_block(binding)
        if seed is not None:
            seed.value = p.seed
        for name, value in (("u_noise_time", p.time), ("u_noise_period", p.period)):
            member = has(name, None)
            if member is not None:
                member.value = value

    def _bind_origin(self, program: Any, fn: NoiseFunction, p: NoiseParams,
                     split: OriginSplit | None) -> None:
        fractal = "octaves" in fn.params
        rows = MAX_OCTAVES if fractal else 1
        cells = np.zeros((rows, 4), dtype=np.int32)
        fracs = np.zeros((rows, 4), dtype=np.float32)
        if split is None and fractal:     # a zero origin: the octaves' shifts alone
            split = origin_split(fn, np.zeros(fn.dim), p.hash, p.lacunarity)
        if split is not None:
            need = int(np.ceil(p.octaves)) if fractal else 1
            count, dim = np.shape(split.cells)
            if dim != fn.dim or count < need or (not fractal and count != 1):
                raise ValueError(f"{fn.name}: origin split of shape ({count}, {dim}) does not "
                                 f"fit (need {'>= ' if fractal else ''}{need} rows of {fn.dim});"
                                 " make it with origin_split() for this function")
            count = min(count, rows)
            cells[:count, :dim] = split.cells[:count]
            fracs[:count, :dim] = split.fracs[:count]
        single = {"u_noise_cell_origin": cells[:1], "u_noise_frac_origin": fracs[:1]}
        if fractal:   # the per-point origin is the octave's, not this one
            single = {name: np.zeros_like(v) for name, v in single.items()}
            arrays = {"u_noise_octave_cell": cells, "u_noise_octave_frac": fracs}
        else:
            arrays = {}
        for name, data in (*single.items(), *arrays.items()):
            member = program.get(name, None)
            if member is not None:
                member.write(data[: max(1, member.array_length)].tobytes())

    def release(self) -> None:
        """Release every GL object made here (later binds make them again)."""
        for obj in [*self._perm.values(), self._gradients, *self._octaves.values(),
                    self._shared_octaves]:
            if obj is not None:
                obj.release()
        self._perm.clear()
        self._octaves.clear()
        self._gradients = self._shared_octaves = None
