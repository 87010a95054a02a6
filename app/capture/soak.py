"""Soak: render a scene for many frames headless and watch what the process holds.

:func:`soak_host` renders frames ``0 .. N-1`` of a built scene in order, as capture does (each
frame read back, nothing written), and after every ``K``-th frame, the end of the warm-up and
the last frame takes a :class:`SoakSample`: the resident memory, the GL objects the host's
:class:`~noisefx.gl.resources.Resources` hold and their bytes, the GL errors seen (``ctx.error``
is read after every frame), the passes' ``nan_respawns`` counters summed over the run (the
particles'; None when no pass counts them), and the simulation snapshots held.

:func:`judge` then gives the verdict. The first frames are a warm-up, not judged: first binds,
lazily made noise tables, the driver's caches, Python's allocator, and above all the work
growing while the simulations fill up. A particle pool fills in ``count / rate`` seconds (4 s
in the bundled particle scenes, 5 s in ``showcase_far``), and until then llvmpipe's rasteriser
holds more memory with every frame, for the particles drawn (measured: +16 MiB from frame 60 to
120 of ``particles`` at 160x90, with the GL objects unchanged, then flat). So the warm-up is
:data:`WARMUP_SHARE` (20 %) of the frames, but at least :data:`WARMUP_SECONDS` (6 s) of scene
time (180 frames at 30 fps), unless the caller names it. From the sample at its last frame on,
the run is *flat* when

- the resident memory never rises more than :data:`RSS_TOLERANCE` (8 MiB) above its highest
  sample in the warm-up. The high-water mark, because what a frame holds goes up and down with
  its work: a pool respawns in a ``count / rate`` cycle, and ``particles_fire`` rises and falls
  by 9 MiB every 4-5 s (after ``malloc_trim``; by 35 MiB without it). A leak raises the peaks
  without bound; the cycle does not;
- the number of GL objects and their bytes stay exactly what they were there (a pass makes
  what it needs once; one more object per frame, or per hour, is a leak), and
- no frame, warm-up included, left a GL error.

The absolute tolerance makes a run's sensitivity grow with its length: a leak is caught when
it exceeds 8 MiB over the frames after the warm-up (about 68 KiB a frame over the 120 of a
300-frame run at 30 fps, 1 KiB over the 8,000 of a 10,000-frame run). Resident memory
includes llvmpipe's buffers and textures (they live in host memory), so an object made outside
``Resources`` shows there too. It is read from ``/proc/self/status`` (``VmRSS``) after a
garbage collection and glibc's ``malloc_trim(0)`` (:func:`release_free_memory`: freed heap
pages go back to the system, so a sample is memory in use, not allocator slack); without
``/proc`` the peak from ``getrusage`` stands in (it can only grow, so it still catches growth).
Snapshots a scene keeps (``render.snapshot_every``) count in the resident memory: without
``render.snapshot_memory_mb`` they grow with the frames, by design, and a soak says so.
"""

from __future__ import annotations

import ctypes
import gc
import math
import resource
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass

from noisefx.gl.context import create_headless
from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost

WARMUP_SHARE = 0.2           # the first 20 % of the frames are not judged ...
WARMUP_SECONDS = 6.0         # ... nor the first 6 s of scene time (particle pools fill up)
RSS_TOLERANCE = 8 * 2**20    # bytes the resident memory may grow after the warm-up
MIN_JUDGED = 5               # frames after the warm-up, at least
NAN_COUNTER = "nan_respawns"  # the counter a pass reports NaN/Inf respawns under
MIB = 2**20

SampleHook = Callable[["SoakSample"], None]
FrameHook = Callable[[int, int, float], None]   # (frames done, frames in all, seconds so far)


@dataclass(frozen=True)
class SoakSample:
    """What the process held after ``frame`` was rendered."""

    frame: int
    rss: int                   # resident bytes
    objects: int               # GL objects the host's resources hold
    object_bytes: int          # their bytes
    gl_errors: int             # frames so far that left a GL error
    nan_respawns: int | None   # NaN/Inf particles respawned so far (None: nothing counts them)
    snapshots: int             # simulation snapshots held in memory
    snapshot_bytes: int

    def as_json(self) -> dict[str, object]:
        return asdict(self)


@dataclass(frozen=True)
class Verdict:
    """Whether the run stayed flat after the warm-up, and why (one line)."""

    flat: bool
    reason: str
    warmup: int                # frames of warm-up (0 .. warmup-1)
    rss_growth: int            # the largest growth after the warm-up, bytes
    object_change: int         # the largest change of the object count after it
    byte_change: int           # the largest change of the objects' bytes after it

    def as_json(self) -> dict[str, object]:
        return asdict(self)


@dataclass(frozen=True)
class SoakResult:
    samples: list[SoakSample]
    verdict: Verdict
    seconds: float
    first_error: str | None    # the first GL error seen, "frame I: GL_..."


def warmup_frames(frames: int, fps: float, warmup: int | None = None) -> int:
    """Frames of warm-up in a run of ``frames`` at ``fps``: ``warmup`` when given, else
    :data:`WARMUP_SHARE` of them but at least :data:`WARMUP_SECONDS` of scene time."""
    if warmup is not None:
        return warmup
    return max(1, math.ceil(frames * WARMUP_SHARE), math.ceil(WARMUP_SECONDS * fps))


def check_plan(frames: int, every: int, fps: float, warmup: int | None = None) -> int:
    """The warm-up of the run; ValueError (one line) when the run cannot give a verdict."""
    if every < 1:
        raise ValueError(f"--every must be at least 1, got {every}")
    if warmup is not None and warmup < 1:
        raise ValueError(f"--warmup must be at least 1 frame, got {warmup}")
    w = warmup_frames(frames, fps, warmup)
    if frames - w < MIN_JUDGED:
        why = "" if warmup is not None else (f" ({WARMUP_SHARE:.0%} of the frames, at least "
                                             f"{WARMUP_SECONDS:g} s at {fps:g} fps)")
        raise ValueError(f"--frames {frames} leaves {max(frames - w, 0)} frame(s) after the "
                         f"warm-up of {w}{why}; need {MIN_JUDGED}: render more frames or set "
                         "--warmup")
    return w


def sample_frames(frames: int, every: int, warmup: int) -> list[int]:
    """The frames after which a sample is taken: every ``every``-th, the warm-up's last and
    the run's last, ascending."""
    return sorted(set(range(every - 1, frames, every)) | {warmup - 1, frames - 1})


def rss_bytes() -> int:
    """The process's resident memory now (``VmRSS``), or its peak where /proc is missing."""
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak if sys.platform == "darwin" else peak * 1024


def soak_host(host: SceneHost, frames: int, every: int, warmup: int | None = None,
              on_sample: SampleHook | None = None, on_frame: FrameHook | None = None
              ) -> SoakResult:
    """Render frames ``0 .. frames-1`` of ``host`` in order and judge what it held after
    ``warmup`` frames (default: :func:`warmup_frames`; see the module docstring);
    ``on_sample`` gets each sample as it is taken, ``on_frame`` the progress after each
    frame (with the seconds since the first one began: the result's ``seconds`` is the last
    frame's, so a bar and the summary show the same ms/frame)."""
    warmup = check_plan(frames, every, host.config.render.fps, warmup)
    start = time.perf_counter()
    wanted = set(sample_frames(frames, every, warmup))
    samples: list[SoakSample] = []
    errors, first_error = 0, None
    nan: int | None = None
    seconds = 0.0
    for index in range(frames):
        host.collect_stats = index in wanted    # the counters add up between measured frames
        host.frame(index)
        host.read_rgb()
        error = host.ctx.error
        if error != "GL_NO_ERROR":
            errors += 1
            first_error = first_error or f"frame {index}: {error}"
        if index in wanted:
            nan = _add_nan(nan, host)
            sample = _sample(host, index, errors, nan)
            samples.append(sample)
            if on_sample is not None:
                on_sample(sample)
        seconds = time.perf_counter() - start
        if on_frame is not None:
            on_frame(index + 1, frames, seconds)
    host.collect_stats = False
    verdict = judge(samples, warmup, first_error)
    return SoakResult(samples, verdict, seconds, first_error)


def _add_nan(total: int | None, host: SceneHost) -> int | None:
    counts = [p.counters[NAN_COUNTER] for p in (host.stats.passes if host.stats else ())
              if NAN_COUNTER in p.counters]
    if not counts:
        return total
    return (total or 0) + int(sum(counts))


def release_free_memory() -> None:
    """Collect Python's garbage and hand the C heap's free pages back to the system (glibc's
    ``malloc_trim``; elsewhere only the collection), so the resident memory read next is what
    is in use, not what the allocator happened to keep."""
    gc.collect()
    try:
        libc = ctypes.CDLL(None)
        trim = libc.malloc_trim
    except (OSError, AttributeError):
        return
    trim.argtypes, trim.restype = [ctypes.c_size_t], ctypes.c_int
    trim(0)


def _sample(host: SceneHost, index: int, errors: int, nan: int | None) -> SoakSample:
    release_free_memory()
    built = host.built()
    return SoakSample(index, rss_bytes(), len(built), sum(b.bytes for b in built), errors, nan,
                      len(host.stepper.snapshots), host.stepper.snapshot_bytes())


def judge(samples: list[SoakSample], warmup: int, first_error: str | None = None,
          rss_tolerance: int = RSS_TOLERANCE) -> Verdict:
    """The verdict on ``samples`` (one at frame ``warmup - 1``) after a warm-up of ``warmup``
    frames (see the module docstring)."""
    base = next(s for s in samples if s.frame == warmup - 1)
    after = [s for s in samples if s.frame > base.frame]
    warm_peak = max((s for s in samples if s.frame <= base.frame), key=lambda s: s.rss)
    peak = max(after, key=lambda s: s.rss, default=warm_peak)
    growth = peak.rss - warm_peak.rss
    count = max((s.objects - base.objects for s in after), key=abs, default=0)
    nbytes = max((s.object_bytes - base.object_bytes for s in after), key=abs, default=0)
    changed = next((s for s in after if (s.objects, s.object_bytes) !=
                    (base.objects, base.object_bytes)), None)
    if first_error is not None:
        reason = f"GL error at {first_error}"
    elif changed is not None:
        reason = (f"GL objects changed after the warm-up: {base.objects} objects, "
                  f"{base.object_bytes} bytes at frame {base.frame} -> {changed.objects}, "
                  f"{changed.object_bytes} bytes at frame {changed.frame}")
    elif growth > rss_tolerance:
        reason = (f"resident memory peaked {growth / MIB:.1f} MiB above the warm-up's peak "
                  f"({warm_peak.rss / MIB:.1f} MiB at frame {warm_peak.frame} -> "
                  f"{peak.rss / MIB:.1f} MiB at frame {peak.frame}), more than "
                  f"{rss_tolerance / MIB:g} MiB")
    else:
        return Verdict(True, f"after the warm-up (frames 0-{warmup - 1}) resident memory "
                       f"peaked {max(growth, 0) / MIB:.1f} MiB above the warm-up's peak (<= "
                       f"{rss_tolerance / MIB:g} MiB), {base.objects} GL objects "
                       f"({base.object_bytes / MIB:.2f} MiB) stayed exactly, no GL error",
                       warmup, growth, count, nbytes)
    return Verdict(False, reason, warmup, growth, count, nbytes)


def soak(config: SceneConfig, frames: int, every: int, warmup: int | None = None,
         backend: str = "auto", on_sample: SampleHook | None = None,
         on_frame: FrameHook | None = None,
         on_context: Callable[[object], None] | None = None) -> SoakResult:
    """:func:`soak_host` on a fresh headless context (``on_context(gl)`` once it exists,
    before any frame: the renderer for a header)."""
    check_plan(frames, every, config.render.fps, warmup)
    gl = create_headless(backend)
    try:
        if on_context is not None:
            on_context(gl)
        host = SceneHost(gl.ctx, config)
        try:
            return soak_host(host, frames, every, warmup, on_sample, on_frame)
        finally:
            host.release()
    finally:
        gl.release()


def table_header() -> str:
    """The header of :func:`table_row` lines."""
    return (f"{'frame':>7} {'RSS MiB':>9} {'objects':>8} {'obj MiB':>9} {'GL err':>7} "
            f"{'NaN resp':>9} {'snapshots':>10} {'snap MiB':>9}")


def table_row(s: SoakSample) -> str:
    """One sample as a line under :func:`table_header`."""
    nan = "-" if s.nan_respawns is None else str(s.nan_respawns)
    return (f"{s.frame:>7} {s.rss / MIB:>9.1f} {s.objects:>8} {s.object_bytes / MIB:>9.2f} "
            f"{s.gl_errors:>7} {nan:>9} {s.snapshots:>10} {s.snapshot_bytes / MIB:>9.2f}")


__all__ = ["MIN_JUDGED", "RSS_TOLERANCE", "WARMUP_SECONDS", "WARMUP_SHARE", "SoakResult",
           "SoakSample", "Verdict", "check_plan", "judge", "release_free_memory", "rss_bytes",
           "sample_frames", "soak", "soak_host", "table_header", "table_row", "warmup_frames"]
