"""GPU evaluation of registered noise functions: ``NoiseSampler(ctx).evaluate(name, points)``.

One fragment pass per chunk (the fastest path on llvmpipe): points go into an RGBA32F texture,
row-major, ``CHUNK_WIDTH`` points a row; ``glsl/noise/sample.frag`` reads them with
``texelFetch``, evaluates the function and writes RGBA32F. Scalar functions evaluate 4
consecutive points per output texel (:func:`points_per_texel`) and write their values as RGBA
(a quarter of the fragments: 1.3-1.9x faster on llvmpipe, where each fragment has a fixed
cost); their points are stored coordinate-major (``dim`` texels per 4 points, fewer fetches).
Others read one point per texel and write its first ``out`` components. Up to
``CHUNK_WIDTH * chunk_rows`` points per pass (2^21 by default), so 10^7 points are a few passes
with bounded memory.

Programs are built on first use per (function, hash back-end), with the registry entry's include
and call pasted into ``sample.frag`` through the GLSL loader (include-once, ``#line`` mapping,
driver errors as :class:`app.gl.shaders.ShaderError`). The noise GL state (permutation textures,
``NoiseGradients`` and ``NoiseOctaves`` blocks, noise uniforms) is owned by
:class:`app.noise.bindings.NoiseBindings`, made only when a program needs it; texture units and
binding points come from :class:`app.gl.slots.Slots`. :attr:`NoiseSampler.built` lists every GL
object made (the bindings' included).

The default hash back-end is pcg (3, :data:`app.noise.params.DEFAULT_HASH`): on llvmpipe it is
3-4x faster than the permutation texture (see :mod:`app.noise.params`).
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import moderngl
import numpy as np

from app.gl.shaders import compile_error, preprocess
from app.gl.slots import Slots
from app.gl.timing import WARMUP_S, time_gpu
from app.noise.bindings import NoiseBindings, noise_params
from app.noise.origin import OriginSplit, safe_inputs
from app.noise.params import DEFAULT_HASH, MAX_OCTAVES, NoiseParams
from app.noise.registry import NoiseFunction, get
from app.paths import GLSL_ROOT

CHUNK_WIDTH = 2048
CHUNK_ROWS = 1024
VERTEX = "noise/sample.vert"
FRAGMENT = "noise/sample.frag"
POINTS_SLOT = "noise_points"      # the Slots name of the point texture's unit


def points_per_texel(out: int) -> int:
    """Points per output texel for a function of ``out`` components: 4 for scalar functions
    (RGBA holds 4 values), else 1."""
    return 4 if out == 1 else 1


def fragment_source(fn: NoiseFunction) -> str:
    """``sample.frag`` with ``fn``'s include and call pasted in (before preprocessing)."""
    template = (GLSL_ROOT / FRAGMENT).read_text(encoding="utf-8")
    call = fn.call.strip()
    body = call if ";" in call else f"r = {call};"
    return (template.replace("//@NOISE_INCLUDE", f'#include "{fn.include}"')
            .replace("//@NOISE_CALL", "    " + body))


@dataclass(frozen=True)
class Prepared:
    """A validated evaluation, its program built and bound (:meth:`NoiseSampler.prepare`)."""

    fn: NoiseFunction
    params: NoiseParams
    points: np.ndarray            # as given, or local to the origin (float64) on the far path
    split: OriginSplit | None     # the far-origin split, None on the plain path
    program: Any
    vao: Any


class NoiseSampler:
    """Evaluates registry functions on the GPU; see the module docstring.

    ``bindings``: share a :class:`NoiseBindings` (e.g. a scene host's) instead of making one;
    a shared one is not released by :meth:`release` and its objects are not in :attr:`built`.
    """

    def __init__(self, ctx: moderngl.Context, *, chunk_rows: int = CHUNK_ROWS,
                 on_build: Callable[[str, str, Any], None] | None = None,
                 slots: Slots | None = None, bindings: NoiseBindings | None = None) -> None:
        self.ctx = ctx
        self.chunk_rows = int(chunk_rows)
        self.on_build = on_build
        self.built: list[tuple[str, str]] = []        # (kind, name) of every GL object made
        self._own_bindings = bindings is None
        self.bindings = bindings if bindings is not None else NoiseBindings(
            ctx, slots, on_build=self.record)
        self.slots = self.bindings.slots
        self._programs: dict[tuple[str, int, bool, bool], tuple[Any, Any]] = {}
        self._targets: tuple[Any, Any, Any] | None = None   # points texture, output, fbo
        self._rows = 0

    # -- building ----------------------------------------------------------------------------

    def record(self, kind: str, name: str, obj: Any) -> None:
        """Account for a GL object made for this sampler (or a :class:`GridSampler` on it)."""
        self.built.append((kind, name))
        if self.on_build:
            self.on_build(kind, name, obj)

    def program(self, name: str | NoiseFunction, hash: int = DEFAULT_HASH, origin: bool = False,
                grid: bool = False) -> Any:
        """The linked program for ``name`` with hash back-end ``hash`` (built once).

        ``name`` may also be an unregistered :class:`NoiseFunction` (tests probe hashes so).
        ``origin`` builds the far-origin variant (points are local to a split origin); ``grid``
        the variant that makes its points from the pixel position (:mod:`app.noise.grid`).
        """
        fn = _resolve(name)
        key = (fn.name, int(hash), bool(origin), bool(grid))
        if key not in self._programs:
            defines: dict[str, int] = {
                **self.bindings.defines(NoiseParams(hash=int(hash)), origin),
                "NOISE_DIM": fn.dim, "NOISE_OUT": fn.out, "NOISE_PACK": points_per_texel(fn.out)}
            if grid:
                defines["NOISE_GRID"] = 1
            frag_text = fragment_source(fn)

            def read(path: str) -> str:
                if path == FRAGMENT:
                    return frag_text
                return (GLSL_ROOT / path).read_text(encoding="utf-8")

            vert = preprocess(VERTEX, defines)
            frag = preprocess(FRAGMENT, defines, read=read)
            try:
                prog = self.ctx.program(vertex_shader=vert.source, fragment_shader=frag.source)
            except Exception as exc:      # moderngl.Error carries the driver log
                raise compile_error(str(exc), {"vertex_shader": vert, "fragment_shader": frag},
                                    read, prefix=f"{fn.name}: ") from None
            vao = self.ctx.vertex_array(prog, [])
            self._programs[key] = (prog, vao)
            suffix = (":origin" if origin else "") + (":grid" if grid else "")
            self.record("program", f"noise:{fn.name}:hash{hash}{suffix}", prog)
        return self._programs[key][0]

    def prepare(self, name: str | NoiseFunction, points: np.ndarray,
                params: Mapping[str, Any], grid: bool = False) -> Prepared:
        """Validate ``params``, split off a far ``origin``, build and bind the program.

        ``points`` (N, dim); ``params`` as :meth:`evaluate` (not modified). ``grid`` selects the
        program that makes its points from the pixel position (:class:`GridSampler`).
        """
        fn = _resolve(name)
        given = dict(params)
        origin = given.pop("origin", None)
        p = noise_params(fn, given, far=origin is not None)
        pts = np.asarray(points)
        if pts.ndim != 2 or pts.shape[1] != fn.dim:
            raise ValueError(f"{fn.name}: points must have shape (N, {fn.dim}), got {pts.shape}")
        split = None
        if origin is not None:
            safe = safe_inputs(fn, pts, origin, p.hash, p.lacunarity, MAX_OCTAVES)
            pts, split = safe.local, safe.split
        prog = self.program(fn, p.hash, origin=split is not None, grid=grid)
        vao = self._programs[(fn.name, p.hash, split is not None, grid)][1]
        self.bindings.bind(prog, fn, p, split)
        return Prepared(fn, p, pts, split, prog, vao)

    def _ensure_targets(self, rows: int) -> tuple[Any, Any, Any]:
        if self._targets is None or self._rows < rows:
            old = self._targets
            size = (CHUNK_WIDTH, rows)
            src = self.ctx.texture(size, 4, dtype="f4")
            dst = self.ctx.texture(size, 4, dtype="f4")
            for tex in (src, dst):
                tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            # make the new framebuffer before dropping the old one: moderngl rebinds the
            # previously bound framebuffer after creating one, which must still exist
            self._targets = (src, dst, self.ctx.framebuffer(color_attachments=[dst]))
            self._rows = rows
            self._drop_targets(old)
            self.record("texture", f"noise_points:{CHUNK_WIDTH}x{rows}x2", src)
        return self._targets

    def _drop_targets(self, targets: tuple[Any, Any, Any] | None) -> None:
        if targets is None:
            return
        if self.ctx.fbo is targets[2]:
            # moderngl re-binds ctx.fbo after making any framebuffer: never leave it on a
            # deleted one (GL_INVALID_OPERATION later); framebuffer 0 is always valid
            self.ctx.detect_framebuffer(0).use()
        for obj in targets:
            obj.release()

    # -- evaluation --------------------------------------------------------------------------

    def _upload(self, chunk: np.ndarray, per_texel: int = 1) -> tuple[int, Any, Any]:
        """Pack ``chunk`` into the point texture: (rows used, point texture, output fbo).

        ``per_texel`` 1: one point per texel. 4: coordinate-major, as ``sample.frag`` reads it:
        texel (dim * i + c, row) holds coordinate c of points 4i .. 4i+3 of that row.
        """
        n, dim = chunk.shape
        rows = math.ceil(n / CHUNK_WIDTH)
        src, _, fbo = self._ensure_targets(rows)
        points = np.zeros((rows * CHUNK_WIDTH, dim if per_texel == 4 else 4), dtype=np.float32)
        points[:n, :dim] = chunk
        if per_texel == 4:
            texels = points.reshape(rows, CHUNK_WIDTH // 4, 4, dim).transpose(0, 1, 3, 2)
            width = CHUNK_WIDTH // 4 * dim
        else:
            texels, width = points, CHUNK_WIDTH
        src.write(np.ascontiguousarray(texels).tobytes(), viewport=(0, 0, width, rows))
        return rows, src, fbo

    @staticmethod
    def _download(fbo: Any, rows: int, n: int, components: int, per_texel: int = 1
                  ) -> np.ndarray:
        """The first ``n`` results, ``components`` each, as float64 (n, components).

        ``per_texel`` 4: packed scalar results, 4 points' values per texel.
        """
        width = CHUNK_WIDTH // per_texel
        raw = fbo.read(viewport=(0, 0, width, rows), components=4, dtype="f4")
        values = np.frombuffer(raw, dtype=np.float32).reshape(-1, 4 // per_texel)
        return values[:n, :components].astype(np.float64)

    def _run_chunk(self, prep: Prepared, chunk: np.ndarray) -> tuple[int, Any]:
        fn = prep.fn
        rows, tex, fbo = self._upload(chunk, points_per_texel(fn.out))
        unit = self.slots.texture_unit(POINTS_SLOT)
        tex.use(unit)
        member = prep.program.get("u_points", None)
        if member is not None:
            member.value = unit
        fbo.use()
        fbo.viewport = (0, 0, CHUNK_WIDTH // points_per_texel(fn.out), rows)
        prep.vao.render(moderngl.TRIANGLES, vertices=3)
        return rows, fbo

    def evaluate(self, name: str | NoiseFunction, points: np.ndarray, **params: Any
                 ) -> np.ndarray:
        """GPU values of ``name`` at (N, dim) points (sent as float32): (N,) or (N, out) float64.

        ``params`` as :func:`app.noise.reference.evaluate`: seed, hash (default
        :data:`~app.noise.params.DEFAULT_HASH`), time, period, weights, lacunarity, octaves.
        ``origin`` (a float64 point near ``points``) selects the precision-safe path: the GPU
        gets ``points - origin`` and the origin wrapped along true lattice periods in float64
        (per octave for fractal sums; time wrapped for flow noise), see :mod:`app.noise.origin`.
        Leaves the sampler's framebuffer bound.
        """
        prep = self.prepare(name, points, params)
        fn, pts = prep.fn, prep.points
        out = np.empty((len(pts), fn.out), dtype=np.float64)
        step = CHUNK_WIDTH * self.chunk_rows
        for start in range(0, len(pts), step):
            chunk = pts[start: start + step]
            rows, fbo = self._run_chunk(prep, chunk)
            out[start: start + len(chunk)] = self._download(fbo, rows, len(chunk), fn.out,
                                                            points_per_texel(fn.out))
        return out[:, 0] if fn.out == 1 else out

    def time_evaluate(self, name: str | NoiseFunction, points: np.ndarray, repeats: int = 5,
                      **params: Any) -> dict[str, float]:
        """Median wall time of the GPU pass alone (``ctx.finish()``, upload/readback excluded).

        Uses the first chunk of ``points``; returns seconds and samples per second.
        """
        prep = self.prepare(name, points, params)
        chunk = prep.points[: CHUNK_WIDTH * self.chunk_rows]
        self._run_chunk(prep, chunk)
        median = statistics.median(time_gpu(
            self.ctx, lambda: prep.vao.render(moderngl.TRIANGLES, vertices=3), repeats,
            warmup=1, warmup_s=WARMUP_S))
        rows = math.ceil(len(chunk) / CHUNK_WIDTH)
        texels = rows * CHUNK_WIDTH
        return {"seconds": median, "samples": float(texels), "samples_per_s": texels / median}

    def time_transfer(self, points: np.ndarray, components: int = 1, repeats: int = 3
                      ) -> dict[str, float]:
        """Median seconds to upload the first chunk of ``points`` and read ``components``
        float32 results back (the part of :meth:`evaluate` that is not the pass)."""
        chunk = np.asarray(points)[: CHUNK_WIDTH * self.chunk_rows]

        def move() -> None:
            rows, _, fbo = self._upload(chunk, points_per_texel(components))
            self._download(fbo, rows, len(chunk), components, points_per_texel(components))

        times = time_gpu(self.ctx, move, max(1, repeats), warmup=0)
        return {"seconds": statistics.median(times), "samples": float(len(chunk))}

    def release(self) -> None:
        """Release every GL object this sampler made (its own bindings' included)."""
        for prog, vao in self._programs.values():
            vao.release()
            prog.release()
        self._drop_targets(self._targets)
        if self._own_bindings:
            self.bindings.release()
        self._programs.clear()
        self._targets = None
        self._rows = 0


def _resolve(name: str | NoiseFunction) -> NoiseFunction:
    return name if isinstance(name, NoiseFunction) else get(name)
