"""GPU evaluation of registered noise functions: ``NoiseSampler(ctx).evaluate(name, points)``.

One fragment pass per chunk (the fastest path on llvmpipe): points go into a float32 texture,
``CHUNK_WIDTH`` points a row, exactly in numpy's (N, dim) row order, so a float32 C-contiguous
array is uploaded as it is (no copy; only a ragged last row is padded). ``glsl/noise/sample.frag``
reads them with ``texelFetch``, evaluates the function and writes RGBA32F. Scalar functions
evaluate 4 consecutive points per output texel (:func:`points_per_texel`) and write their values
as RGBA (a quarter of the fragments: 1.3-1.9x faster on llvmpipe, where each fragment has a
fixed cost); their points are read from an RGBA32F texture, ``dim`` texels per 4 points
(point-major: float ``k * dim + c`` of a row is coordinate c of point k). Others read one point
per texel of a ``dim``-component texture and write their first ``out`` components. Results are
read back into a preallocated array (only the rows used). Up to ``CHUNK_WIDTH * chunk_rows``
points per pass (2^21 by default), so 10^7 points are a few passes with bounded memory.

Programs are built on first use per (function, hash back-end), with the registry entry's include
and call pasted into ``sample.frag`` through the GLSL loader (include-once, ``#line`` mapping,
driver errors as :class:`noisefx.gl.shaders.ShaderError`). The noise GL state (permutation textures,
``NoiseGradients`` and ``NoiseOctaves`` blocks, noise uniforms) is owned by
:class:`noisefx.noise.bindings.NoiseBindings`, made only when a program needs it; texture units and
binding points come from :class:`noisefx.gl.slots.Slots`. :attr:`NoiseSampler.built` lists every GL
object made (the bindings' included).

The default hash back-end is pcg (3, :data:`noisefx.noise.params.DEFAULT_HASH`): on llvmpipe it is
2-6x faster than the permutation texture (simplex3 ~3.3x; see :mod:`noisefx.noise.params`).
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import moderngl
import numpy as np

from noisefx.gl.shaders import Preprocessed, compile_error, note_stages, preprocess
from noisefx.gl.slots import Slots
from noisefx.gl.timing import WARMUP_S, time_gpu
from noisefx.noise.bindings import NoiseBindings, noise_params
from noisefx.noise.origin import OriginSplit, safe_inputs
from noisefx.noise.params import DEFAULT_HASH, MAX_OCTAVES, NoiseParams
from noisefx.noise.registry import NoiseFunction, get
from noisefx.paths import GLSL_ROOT

CHUNK_WIDTH = 2048
CHUNK_ROWS = 1024
VERTEX = "noise/sample.vert"
FRAGMENT = "noise/sample.frag"
POINTS_SLOT = "noise_points"      # the Slots name of the point texture's unit


def points_per_texel(out: int) -> int:
    """Points per output texel for a function of ``out`` components: 4 for scalar functions
    (RGBA holds 4 values), else 1."""
    return 4 if out == 1 else 1


def input_layout(dim: int, out: int) -> tuple[int, int]:
    """(texels per row, components) of the point texture for ``dim``-point functions: scalar
    functions RGBA32F, ``CHUNK_WIDTH * dim / 4`` texels a row; others ``dim`` components, one
    point per texel. Either way a row is ``CHUNK_WIDTH`` points in numpy's row order."""
    if points_per_texel(out) == 4:
        return CHUNK_WIDTH * dim // 4, 4
    return CHUNK_WIDTH, dim


def fragment_source(fn: NoiseFunction) -> str:
    """``sample.frag`` with ``fn``'s include and call pasted in (before preprocessing)."""
    template = (GLSL_ROOT / FRAGMENT).read_text(encoding="utf-8")
    call = fn.call.strip()
    body = call if ";" in call else f"r = {call};"
    return (template.replace("//@NOISE_INCLUDE", f'#include "{fn.include}"')
            .replace("//@NOISE_CALL", "    " + body))


def program_sources(fn: NoiseFunction, hash: int = DEFAULT_HASH, origin: bool = False,
                    grid: bool = False) -> tuple[Preprocessed, Preprocessed]:
    """The vertex and fragment stages :meth:`NoiseSampler.program` compiles for ``fn`` with
    hash back-end ``hash`` (``origin``: the far-origin variant, ``grid``: points from the pixel
    position), preprocessed; no GL needed."""
    defines: dict[str, int] = {
        **NoiseBindings.defines(NoiseParams(hash=int(hash)), origin),
        "NOISE_DIM": fn.dim, "NOISE_OUT": fn.out, "NOISE_PACK": points_per_texel(fn.out)}
    if grid:
        defines["NOISE_GRID"] = 1
    return preprocess(VERTEX, defines), preprocess(FRAGMENT, defines, read=_reader(fn))


def _reader(fn: NoiseFunction) -> Callable[[str], str]:
    """File text for the loader: ``sample.frag`` with ``fn`` pasted in, the rest from glsl/."""
    frag_text = fragment_source(fn)

    def read(path: str) -> str:
        if path == FRAGMENT:
            return frag_text
        return (GLSL_ROOT / path).read_text(encoding="utf-8")

    return read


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
        self._inputs: dict[tuple[int, int], tuple[int, Any]] = {}   # layout -> (rows, texture)
        self._output: tuple[int, Any, Any] | None = None          # rows, texture, fbo
        self._staging = np.empty(0, dtype=np.float32)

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
        the variant that makes its points from the pixel position (:mod:`noisefx.noise.grid`).
        """
        fn = _resolve(name)
        key = (fn.name, int(hash), bool(origin), bool(grid))
        if key not in self._programs:
            vert, frag = program_sources(fn, hash, origin, grid)
            read = _reader(fn)
            note_stages({"vertex_shader": vert, "fragment_shader": frag})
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

    def _input_texture(self, dim: int, out: int, rows: int) -> Any:
        layout = input_layout(dim, out)
        have = self._inputs.get(layout)
        if have is None or have[0] < rows:
            if have is not None:
                have[1].release()
            tex = self.ctx.texture((layout[0], rows), layout[1], dtype="f4")
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self._inputs[layout] = (rows, tex)
            self.record("texture", f"noise_points:{layout[0]}x{rows}x{layout[1]}", tex)
        return self._inputs[layout][1]

    def _output_fbo(self, rows: int) -> Any:
        if self._output is None or self._output[0] < rows:
            old = self._output
            tex = self.ctx.texture((CHUNK_WIDTH, rows), 4, dtype="f4")
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            # make the new framebuffer before dropping the old one: moderngl rebinds the
            # previously bound framebuffer after creating one, which must still exist
            self._output = (rows, tex, self.ctx.framebuffer(color_attachments=[tex]))
            self._drop_output(old)
            self.record("texture", f"noise_values:{CHUNK_WIDTH}x{rows}x4", tex)
        return self._output[2]

    def _drop_output(self, output: tuple[int, Any, Any] | None) -> None:
        if output is None:
            return
        if self.ctx.fbo is output[2]:
            # moderngl re-binds ctx.fbo after making any framebuffer: never leave it on a
            # deleted one (GL_INVALID_OPERATION later); framebuffer 0 is always valid
            self.ctx.detect_framebuffer(0).use()
        output[2].release()
        output[1].release()

    # -- evaluation --------------------------------------------------------------------------

    def _upload(self, chunk: np.ndarray, out: int) -> tuple[int, Any]:
        """Write ``chunk`` (n, dim) into the point texture: (rows used, texture).

        float32 C-contiguous rows go in as they are; only a ragged last row is copied (padded).
        """
        data = np.ascontiguousarray(chunk, dtype=np.float32)
        n, dim = data.shape
        rows = math.ceil(n / CHUNK_WIDTH)
        tex = self._input_texture(dim, out, rows)
        width = input_layout(dim, out)[0]
        full = n // CHUNK_WIDTH
        if full:
            tex.write(data[: full * CHUNK_WIDTH], viewport=(0, 0, width, full))
        if full < rows:
            tail = np.zeros((CHUNK_WIDTH, dim), dtype=np.float32)
            tail[: n - full * CHUNK_WIDTH] = data[full * CHUNK_WIDTH:]
            tex.write(tail, viewport=(0, full, width, 1))
        return rows, tex

    def _download(self, fbo: Any, rows: int, dest: np.ndarray, per_texel: int) -> None:
        """Read the first ``len(dest)`` results into ``dest`` (n, components), any float dtype.

        float32 destinations take the whole rows directly; others go through one float32
        staging array (then one converting copy).
        """
        n, comps = dest.shape
        width = CHUNK_WIDTH // per_texel
        texel = 4 if per_texel == 4 else comps      # components read per texel
        row = CHUNK_WIDTH * comps                    # floats per row
        flat = dest.reshape(-1)                      # a view: dest is a C-contiguous slice
        full = n // CHUNK_WIDTH if dest.dtype == np.float32 else 0
        if full:
            fbo.read_into(flat[: full * row], viewport=(0, 0, width, full), components=texel,
                          dtype="f4")
        if full < rows:
            need = (rows - full) * row
            if self._staging.size < need:
                self._staging = np.empty(need, dtype=np.float32)
            fbo.read_into(self._staging, viewport=(0, full, width, rows - full),
                          components=texel, dtype="f4")
            flat[full * row:] = self._staging[: n * comps - full * row]

    def _run_chunk(self, prep: Prepared, chunk: np.ndarray) -> tuple[int, Any]:
        fn = prep.fn
        rows, tex = self._upload(chunk, fn.out)
        unit = self.slots.texture_unit(POINTS_SLOT)
        tex.use(unit)
        member = prep.program.get("u_points", None)
        if member is not None:
            member.value = unit
        fbo = self._output_fbo(rows)
        fbo.use()
        fbo.viewport = (0, 0, CHUNK_WIDTH // points_per_texel(fn.out), rows)
        prep.vao.render(moderngl.TRIANGLES, vertices=3)
        return rows, fbo

    def evaluate(self, name: str | NoiseFunction, points: np.ndarray, *,
                 dtype: Any = np.float64, **params: Any) -> np.ndarray:
        """GPU values of ``name`` at (N, dim) points (sent as float32): (N,) or (N, out).

        ``params`` as :func:`noisefx.noise.reference.evaluate`: seed, hash (default
        :data:`~noisefx.noise.params.DEFAULT_HASH`), time, period, weights, lacunarity, octaves.
        ``origin`` (a float64 point near ``points``) selects the precision-safe path: the GPU
        gets ``points - origin`` and the origin wrapped along true lattice periods in float64
        (per octave for fractal sums; time wrapped for flow noise), see :mod:`noisefx.noise.origin`.
        ``dtype``: of the result, float64 by default (the documented contract; the GPU computes
        float32, so ``np.float32`` loses nothing and skips one converting copy). Fastest with
        float32 C-contiguous points (uploaded without a copy). Leaves the sampler's
        framebuffer bound.
        """
        kind = np.dtype(dtype)
        if kind not in (np.float32, np.float64):
            raise ValueError(f"dtype must be float32 or float64, got {kind}")
        prep = self.prepare(name, points, params)
        fn, pts = prep.fn, prep.points
        out = np.empty((len(pts), fn.out), dtype=kind)
        step = CHUNK_WIDTH * self.chunk_rows
        for start in range(0, len(pts), step):
            chunk = pts[start: start + step]
            rows, fbo = self._run_chunk(prep, chunk)
            self._download(fbo, rows, out[start: start + len(chunk)], points_per_texel(fn.out))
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
        results per point back as float64 (what :meth:`evaluate` does besides the pass)."""
        chunk = np.asarray(points)[: CHUNK_WIDTH * self.chunk_rows]
        dest = np.empty((len(chunk), components), dtype=np.float64)
        fbo = self._output_fbo(math.ceil(len(chunk) / CHUNK_WIDTH))

        def move() -> None:
            rows, _ = self._upload(chunk, components)
            self._download(fbo, rows, dest, points_per_texel(components))

        times = time_gpu(self.ctx, move, max(1, repeats), warmup=0)
        return {"seconds": statistics.median(times), "samples": float(len(chunk))}

    def time_end_to_end(self, name: str | NoiseFunction, points: np.ndarray, repeats: int = 3,
                        **params: Any) -> dict[str, float]:
        """Median wall time of :meth:`evaluate` over all ``points``, uploads, readbacks and the
        result array included (float64 unless ``dtype=np.float32`` is among ``params``), after
        warm-up calls on the first chunk for :data:`noisefx.gl.timing.WARMUP_S` (compiles, sizes
        the targets, wakes llvmpipe's threads). Returns seconds, samples, samples_per_s."""
        warm = np.asarray(points)[: CHUNK_WIDTH * self.chunk_rows]
        time_gpu(self.ctx, lambda: self.evaluate(name, warm, **params), repeats=0,
                 warmup_s=WARMUP_S)
        times = time_gpu(self.ctx, lambda: self.evaluate(name, points, **params),
                         max(1, repeats), warmup=0)
        seconds = statistics.median(times)
        n = float(len(points))
        return {"seconds": seconds, "samples": n, "samples_per_s": n / seconds}

    def release(self) -> None:
        """Release every GL object this sampler made (its own bindings' included)."""
        for prog, vao in self._programs.values():
            vao.release()
            prog.release()
        for _, tex in self._inputs.values():
            tex.release()
        self._drop_output(self._output)
        if self._own_bindings:
            self.bindings.release()
        self._programs.clear()
        self._inputs.clear()
        self._output = None
        self._staging = np.empty(0, dtype=np.float32)


def _resolve(name: str | NoiseFunction) -> NoiseFunction:
    return name if isinstance(name, NoiseFunction) else get(name)
