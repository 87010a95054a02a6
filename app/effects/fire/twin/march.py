"""The float64 twin of the fire's ray march (``glsl/fire/march.glsl``): the same discrete
integral as the GPU, and the same per-pixel jitter (:func:`ign`).

Vectorised numpy over a batch of rays, for tests and the error sweep. Turbulence is zero unless
a callable ``turbulence(points_world (N, 3)) -> (N,)`` is given (a noise twin; it closes over
time and its own parameters, and maps world points to its noise input: the shader feeds the
camera-relative sample position / noise scale through the far-origin split).

Model (the GPU's, step for step):

- Unit: base centre P (world, metres), height H (``size``), radius ratio w (radius w H),
  rotation R (3x3, local -> world; its columns are the local axes). Local coordinates
  q(x) = R^T (x - P) / H; the marched box |q.x| <= b, 0 <= q.y <= 1, |q.z| <= b with b = w,
  or ``box_width`` < w where the pass shrinks it to the profile's non-empty radius (the step
  and rho still use w; a smaller box moves where the segments start).
- Ray: origin C, direction d (normalised here), distance s in metres. [s0, s1]: the box
  interval from a slab test in local space, s0 = max(entry, 0), s1 = min(exit, s_occ) (s_occ:
  the opaque surface along the ray, inf if none). A miss or s1 <= s0 gives L = 0, alpha = 0.
- Step D = 2 w H / steps (``steps`` = samples per unit diameter, >= 1); n = ceil((s1 - s0) / D)
  segments [a_k, b_k] = [s0 + k D, min(s0 + (k + 1) D, s1)], len_k = b_k - a_k, one sample
  each at s = a_k + j len_k (j in [0, 1): the ray's jitter; 0.5 = none). Where n would pass
  ``max_samples`` (the shader's FIRE_MAX_SAMPLES, 8192) n = max_samples and D = (s1 - s0) / n.
- Sample at x: q = q(x), rho = |q.xz| / w,
  v = q.y - roughness turb(x) sqrt(height_bias + max(q.y, 0)) (``height_bias`` 0: the pass's
  shader, the offset vanishing at the base; 0.5: the NVIDIA sample's sqrt(0.5 + y));
  texel = GL_LINEAR + CLAMP_TO_EDGE lookup of the (H, W, 4) bottom-up profile at (rho, v)
  (texel centres at (i + 0.5) / W), zero if rho > 1 or v > 1, v < 0 read as v = 0 (which
  CLAMP_TO_EDGE alone would also give: both read the base row).
  rgb = texel.rgb intensity, sigma = density texel.a (optical depth per unit height H).
- "absorb" (emission-absorption, exact for piecewise-constant density; Hillaire 2015):
  tau = sigma len_k / H, L += T rgb (1 - e^-tau), T *= e^-tau from T = 1; alpha = 1 - T.
  (Emission S = sigma rgb integrated over a step: S (1 - e^-tau) / sigma.)
- "additive" (the NVIDIA sample, emission only): L += rgb sigma len_k / H; alpha = 0.
- Occluders: adaptive: as above (the last segment ends on the surface, weighted by its
  length). Fixed (``adaptive=False``, the NVIDIA sample): segments as if s1 = exit, and the
  march stops at the first sample with s >= s_occ (it and all later ones are dropped; earlier
  ones keep their full length).
- Early exit: the GPU stops once T < 1e-4. Mirrored only when ``t_min`` is given (a sample is
  taken iff T before it >= t_min); by default every sample is taken (the exact discrete sum).

:func:`continuous` is the same integral with a very fine step (adaptive, no jitter): the
limit the discrete one converges to. :func:`ign` is the ray's jitter (interleaved gradient
noise of the pixel, ``fire_jitter`` in march.glsl) and :func:`jitter_of` where float32 agrees
with it.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Protocol

import numpy as np

from noisefx.effects.fire.settings import MAX_SAMPLES  # the shader's FIRE_MAX_SAMPLES

MODES = ("absorb", "additive")
CHUNK_SAMPLES = 1 << 20          # rays x segments evaluated at once (memory bound)


class Turbulence(Protocol):
    def __call__(self, points: np.ndarray, /) -> np.ndarray: ...


@dataclass(frozen=True, eq=False)
class UnitParams:
    """One fire unit and the march settings it is drawn with (names as in the ``[fire]``
    section: ``size`` = H, ``width`` = w)."""

    profile: np.ndarray                       # (H, W, 4) float, row 0 = the base, linear RGB
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    size: float = 1.0
    width: float = 0.35
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    roughness: float = 0.0
    density: float = 6.0
    intensity: float = 1.0
    mode: str = "absorb"
    steps: float = 16.0
    adaptive: bool = True
    height_bias: float = 0.0                  # v offset grows as sqrt(height_bias + y)
    box_width: float | None = None            # marched box's half side / H (None: width)

    def __post_init__(self) -> None:
        prof = np.asarray(self.profile, dtype=np.float64)
        if prof.ndim != 3 or prof.shape[2] != 4 or min(prof.shape[:2]) < 1:
            raise ValueError(f"profile must be (H, W, 4), got {prof.shape}")
        rot = np.asarray(self.rotation, dtype=np.float64)
        if rot.shape != (3, 3):
            raise ValueError(f"rotation must be 3x3, got {rot.shape}")
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {self.mode!r}")
        if not self.steps >= 1.0:
            raise ValueError(f"steps must be >= 1, got {self.steps}")
        if not (self.size > 0.0 and self.width > 0.0):
            raise ValueError("size and width must be > 0")
        if self.box_width is not None and not 0.0 < self.box_width <= self.width:
            raise ValueError(f"box_width must lie in (0, width], got {self.box_width}")
        object.__setattr__(self, "profile", prof)
        object.__setattr__(self, "rotation", rot)
        object.__setattr__(self, "position", np.asarray(self.position, dtype=np.float64))

    @property
    def step(self) -> float:
        """Step length D in metres."""
        return 2.0 * self.width * self.size / self.steps

    @property
    def half_side(self) -> float:
        """Half side of the marched box in unit heights (b)."""
        return self.width if self.box_width is None else self.box_width

    def local(self, points: np.ndarray) -> np.ndarray:
        """World points (..., 3) -> unit-local q = R^T (x - P) / H."""
        return (np.asarray(points, dtype=np.float64) - self.position) @ self.rotation / self.size


def bilinear(profile: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """GL_LINEAR with CLAMP_TO_EDGE of a (H, W, C) array (row 0 = t = 0) at texture
    coordinates (u, v) of any shape -> (..., C). Texel centres at (i + 0.5) / W."""
    h, w = profile.shape[:2]

    def axis(t: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        x = np.asarray(t, dtype=np.float64) * n - 0.5
        i0 = np.floor(x)
        f = x - i0
        i0 = i0.astype(np.int64)
        return np.clip(i0, 0, n - 1), np.clip(i0 + 1, 0, n - 1), f

    x0, x1, fx = axis(u, w)
    y0, y1, fy = axis(v, h)
    fx, fy = fx[..., None], fy[..., None]
    top = profile[y1, x0] * (1.0 - fx) + profile[y1, x1] * fx
    bottom = profile[y0, x0] * (1.0 - fx) + profile[y0, x1] * fx
    return bottom * (1.0 - fy) + top * fy


def profile_lookup(profile: np.ndarray, rho: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The march's profile read: zero where rho > 1 or v > 1, v < 0 read as 0, else
    :func:`bilinear` at (rho, v)."""
    texel = bilinear(profile, rho, np.maximum(v, 0.0))
    empty = (rho > 1.0) | (v > 1.0)
    return np.where(empty[..., None], 0.0, texel)


def box_interval(unit: UnitParams, origins: np.ndarray, dirs: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """(entry, exit) distances in metres of the rays through the unit's box (slab test in
    local space); entry > exit where a ray misses. Entry may be negative (origin inside)."""
    o = unit.local(origins)
    d = np.asarray(dirs, dtype=np.float64) @ unit.rotation / unit.size
    b = unit.half_side
    lo = np.array([-b, 0.0, -b])
    hi = np.array([b, 1.0, b])
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (lo - o) / d
        t2 = (hi - o) / d
    near = np.minimum(t1, t2)
    far = np.maximum(t1, t2)
    parallel = d == 0.0
    inside = (o >= lo) & (o <= hi)
    near = np.where(parallel, np.where(inside, -np.inf, np.inf), near)
    far = np.where(parallel, np.where(inside, np.inf, -np.inf), far)
    return near.max(axis=-1), far.min(axis=-1)


def march(unit: UnitParams, origins: np.ndarray, dirs: np.ndarray,
          s_occ: np.ndarray | float | None = None, jitter: np.ndarray | float = 0.5,
          turbulence: Turbulence | None = None, t_min: float = 0.0,
          max_samples: int | None = MAX_SAMPLES) -> tuple[np.ndarray, np.ndarray]:
    """Radiance L (N, 3) and alpha (N,) of N rays through one unit (the model above).

    ``origins``, ``dirs``: (N, 3) world; ``s_occ``: (N,) or scalar distance to the opaque
    surface (None / inf: none); ``jitter``: (N,) or scalar in [0, 1); ``t_min``: mirror the
    GPU's early exit (1e-4) or 0 for none; ``max_samples``: the shader's cap on samples per
    ray (None: none). Radiance is premultiplied (what the blend adds).
    """
    origins = np.atleast_2d(np.asarray(origins, dtype=np.float64))
    dirs = np.atleast_2d(np.asarray(dirs, dtype=np.float64))
    dirs = dirs / np.linalg.norm(dirs, axis=-1, keepdims=True)
    n_rays = origins.shape[0]
    occ = np.broadcast_to(np.inf if s_occ is None else np.asarray(s_occ, np.float64),
                          (n_rays,))
    jit = np.broadcast_to(np.asarray(jitter, dtype=np.float64), (n_rays,))
    if np.any((jit < 0.0) | (jit >= 1.0)):
        raise ValueError("jitter must lie in [0, 1)")

    entry, exit_ = box_interval(unit, origins, dirs)
    s0 = np.maximum(entry, 0.0)
    s1 = np.minimum(exit_, occ) if unit.adaptive else exit_
    hit = (entry <= exit_) & (s1 > s0)
    s0, s1 = np.where(hit, s0, 0.0), np.where(hit, s1, 0.0)     # finite for every ray
    count = np.ceil((s1 - s0) / unit.step).astype(np.int64)     # n segments, 0 on a miss
    step = np.full(n_rays, unit.step)
    if max_samples is not None:
        capped = count > max_samples                    # longer steps, the same integral
        count = np.where(capped, max_samples, count)
        step = np.where(capped, (s1 - s0) / max_samples, step)

    radiance = np.zeros((n_rays, 3))
    alpha = np.zeros(n_rays)
    order = np.argsort(count, kind="stable")            # similar counts share a chunk
    start = 0
    while start < n_rays:
        stop = start + 1
        while stop < n_rays and (stop + 1 - start) * count[order[stop]] <= CHUNK_SAMPLES:
            stop += 1
        idx = order[start:stop]
        if count[idx].max() > 0:
            radiance[idx], alpha[idx] = _march_chunk(
                unit, origins[idx], dirs[idx], s0[idx], s1[idx], occ[idx], jit[idx],
                count[idx], step[idx], turbulence, t_min)
        start = stop
    return radiance, alpha


def _march_chunk(unit: UnitParams, origins: np.ndarray, dirs: np.ndarray, s0: np.ndarray,
                 s1: np.ndarray, occ: np.ndarray, jit: np.ndarray, count: np.ndarray,
                 step: np.ndarray, turbulence: Turbulence | None, t_min: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """One batch of rays as a (rays, segments) grid; unused cells get zero weight."""
    k = np.arange(int(count.max()), dtype=np.float64)[None, :]
    a = s0[:, None] + k * step[:, None]
    b = np.minimum(s0[:, None] + (k + 1.0) * step[:, None], s1[:, None])
    length = b - a
    s = a + jit[:, None] * length
    taken = k < count[:, None]
    if not unit.adaptive:
        taken &= s < occ[:, None]            # stop at the first sample behind the surface

    x = origins[:, None, :] + s[..., None] * dirs[:, None, :]
    q = unit.local(x)
    rho = np.hypot(q[..., 0], q[..., 2]) / unit.width
    v = q[..., 1]
    if turbulence is not None and unit.roughness != 0.0:
        turb = np.zeros(taken.shape)
        turb[taken] = np.asarray(turbulence(x[taken]), dtype=np.float64)
        v = v - unit.roughness * turb * np.sqrt(unit.height_bias + np.maximum(q[..., 1], 0.0))
    texel = profile_lookup(unit.profile, rho, v)
    rgb = texel[..., :3] * unit.intensity
    sigma = unit.density * texel[..., 3]
    tau = np.where(taken, sigma * length / unit.size, 0.0)
    rgb = np.where(taken[..., None], rgb, 0.0)

    if unit.mode == "additive":
        return np.sum(rgb * tau[..., None], axis=1), np.zeros(len(s0))
    depth_before = np.cumsum(tau, axis=1) - tau                  # optical depth before a sample
    if t_min > 0.0:
        tau = np.where(np.exp(-depth_before) >= t_min, tau, 0.0)
    weight = np.exp(-depth_before) * -np.expm1(-tau)               # T (1 - e^-tau)
    radiance = np.sum(rgb * weight[..., None], axis=1)
    alpha = -np.expm1(-np.sum(tau, axis=1))
    return radiance, alpha


def continuous(unit: UnitParams, origins: np.ndarray, dirs: np.ndarray,
               s_occ: np.ndarray | float | None = None,
               turbulence: Turbulence | None = None, steps: float = 16384.0
               ) -> tuple[np.ndarray, np.ndarray]:
    """The continuous integral the discrete march converges to: the same model with a very
    fine step (``steps`` per diameter, adaptive: clipped exactly at the surface, no jitter,
    no sample cap)."""
    fine = replace(unit, steps=float(steps), adaptive=True)
    return march(fine, origins, dirs, s_occ=s_occ, jitter=0.5, turbulence=turbulence,
                 max_samples=None)


def ign(size: tuple[int, int], shift: float = 0.0, dtype: Any = np.float64) -> np.ndarray:
    """Interleaved gradient noise of every pixel (h*w,), row 0 = bottom:
    fract(52.9829189 fract(dot(floor(frag_xy) + shift, (0.06711056, 0.00583715))))."""
    w, h = size
    ys, xs = np.mgrid[0:h, 0:w]
    x, y = xs.ravel().astype(dtype) + dtype(shift), ys.ravel().astype(dtype) + dtype(shift)
    f = x * dtype(0.06711056) + y * dtype(0.00583715)
    f = f - np.floor(f)
    g = dtype(52.9829189) * f
    return (g - np.floor(g)).astype(np.float64)


def jitter_of(size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """(jitter, usable): the float64 IGN and where float32 evaluation agrees with it (a value
    within float32 rounding of the fract wrap could read 0.99999 on one side, 0 on the other)."""
    j64, j32 = ign(size), ign(size, dtype=np.float32)
    return j64, np.abs(j64 - j32) < 1e-3
