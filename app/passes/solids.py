# setting() returns dataclasses.Field objects (like field()); RUF009 cannot see that.
# ruff: noqa: RUF009
"""The solids service: the scene's solids (spheres, boxes, capsules) as one table kind, their
geometry in float64 (local frames, the uniforms of ``glsl/lib/occluders.glsl``, float64
twins of its signed distance field ``glsl/lib/sdf.glsl`` and of the ray casts
``glsl/lib/ray_shapes.glsl``).

A pass that places solids in the world offers them through its spec (``PassSpec.solids``; the
occluders pass, which only draws them); the host hands every pass the scene's solids in
``BuildContext.services.solids``. Effects that keep out of them (the particles, the fluid)
include ``lib/occluders.glsl``, upload :func:`occluder_uniforms` and test against the twins
here, without importing the pass that draws them.

A solid ``i`` maps a local point ``q`` to the world point ``center_i + R_i q`` with ``R_i = Rz Ry
Rx`` (``rotation`` in degrees; the columns of ``R_i`` are the local axes in world space), so
``q = R_i^T (p - center_i)``. Its parameters (``params``, one vec4 per solid) are the sphere's
``(r, 0, 0, 0)``, the box's half extents ``(hx, hy, hz, 0)`` and the capsule's ``(half length,
r, 0, 0)`` (its segment runs from -half to +half along local x). The shaders get every centre
camera-relative (float64 subtraction here, then float32), never a large coordinate.

A solid with ``on_ground`` is placed here (:func:`grounded`): its centre above the ground at its
(x, z), and a plinth down to the lowest ground under its footprint where the ground falls away
under it (nothing floats).

The limit and the shape ids are owned here and reach the GLSL as defines
(:data:`GLSL_DEFINES`, passed to every pass program: ``noisefx.passes.api.LIBRARY_DEFINES``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from noisefx.passes.ground import ON_GROUND_DOC, Ground, grid_offsets
from noisefx.passes.transform import rotation_matrix
from noisefx.passes.world import POINT
from noisefx.schema.fields import Rule, UsedBy, setting
from noisefx.schema.kinds import Bool, Choice, Float, Vec

Vec3 = tuple[float, float, float]
RGB = Vec(3, Float(0.0, 1.0), label="RGB")
SIZE = 1e5                                  # largest radius, length or extent, metres
MAX_OCCLUDERS = 16                          # solids in a scene: the uniform arrays' size
SHAPES = ("sphere", "box", "capsule")       # index = the shape id the shaders switch on
PLINTH_SINK = 0.5       # metres a plinth reaches below the lowest ground it samples (the rendered
                        # terrain is centimetres off the twin near the camera, more far away)

SPHERE, BOX, CAPSULE = (SHAPES.index(s) for s in SHAPES)
FAR = 1e30                              # occluders_sdf() with no solids (OCCLUDERS_FAR)
GLSL_DEFINES = {"MAX_OCCLUDERS": MAX_OCCLUDERS, "OCCLUDER_SPHERE": SPHERE,
                "OCCLUDER_BOX": BOX, "OCCLUDER_CAPSULE": CAPSULE}


@dataclass(frozen=True)
class Solid:
    """One solid (an `[[occluders]]` table)."""

    shape: str = setting("sphere", Choice(SHAPES),
                         "sphere, box (rotated cuboid) or capsule (a segment along local x, "
                         "swept by a ball)")
    center: Vec3 = setting((0.0, 0.5, 0.0), POINT, "centre in world units (metres)")
    radius: float = setting(0.5, Float(0.0, SIZE, lo_open=True),
                            "sphere and capsule: radius, metres")
    size: Vec3 = setting((1.0, 1.0, 1.0), Vec(3, Float(0.0, SIZE, lo_open=True)),
                         "box: full extents along its local x, y, z, metres")
    length: float = setting(1.0, Float(0.0, SIZE),
                            "capsule: length of its axis segment along local x, metres (0: a "
                            "sphere)")
    rotation: Vec3 = setting((0.0, 0.0, 0.0), Vec(3, Float(-360.0, 360.0)),
                             "box and capsule: degrees about x, then y, then z (R = Rz Ry Rx)")
    color: Vec3 = setting((0.7, 0.7, 0.7), RGB, "sRGB colour (Lambert albedo)")
    on_ground: bool = setting(False, Bool(), f"`center`: {ON_GROUND_DOC}; where the ground "
                              "under its footprint falls below it, it reaches down to "
                              f"{PLINTH_SINK:g} m under the lowest of it (a plinth: an upright "
                              "box extends, other shapes stand on a box of their colour)")

    # a key the shape ignores, written in the file, is an error naming the shape
    RULES: ClassVar[tuple[Rule, ...]] = (UsedBy("shape", (
        ("radius", ("sphere", "capsule")), ("size", ("box",)), ("length", ("capsule",)),
        ("rotation", ("box", "capsule")))),)

    @property
    def shape_id(self) -> int:
        return SHAPES.index(self.shape)


@dataclass(frozen=True)
class SolidArrays:
    """The solids of a scene as float64 arrays (``n`` solids; world coordinates)."""

    shape: np.ndarray      # (n,) int: SPHERE, BOX, CAPSULE
    center: np.ndarray     # (n, 3) world, metres
    axes: np.ndarray       # (n, 3, 3) R (world from local)
    params: np.ndarray     # (n, 4) see the module docstring
    color: np.ndarray      # (n, 3) sRGB as given

    def __len__(self) -> int:
        return len(self.shape)

    def bounds(self) -> np.ndarray:
        """(n, 3) half extents of each solid's bounding box in its local frame (what the pass
        rasterizes, as ``occluder_bounds`` in GLSL)."""
        out = np.empty((len(self), 3))
        for i, (shape, p) in enumerate(zip(self.shape, self.params, strict=True)):
            if shape == SPHERE:
                out[i] = p[0]
            elif shape == BOX:
                out[i] = p[:3]
            else:
                out[i] = (p[0] + p[1], p[1], p[1])
        return out


def solid_arrays(solids: Sequence[Solid]) -> SolidArrays:
    """``[[occluders]]`` tables -> :class:`SolidArrays`."""
    n = len(solids)
    params = np.zeros((n, 4))
    for i, s in enumerate(solids):
        if s.shape == "sphere":
            params[i, 0] = s.radius
        elif s.shape == "box":
            params[i, :3] = np.asarray(s.size, dtype=np.float64) / 2.0
        else:
            params[i, :2] = (s.length / 2.0, s.radius)
    return SolidArrays(
        shape=np.array([s.shape_id for s in solids], dtype=np.int32),
        center=np.array([s.center for s in solids], dtype=np.float64).reshape(n, 3),
        axes=np.array([rotation_matrix(s.rotation) for s in solids]).reshape(n, 3, 3),
        params=params,
        color=np.array([s.color for s in solids], dtype=np.float64).reshape(n, 3))


def gather(offers: Sequence[Sequence[Solid]]) -> tuple[Solid, ...]:
    """The scene's solids: every pass's offer, in registry order; at most
    :data:`MAX_OCCLUDERS` in all (``ValueError`` naming the count otherwise)."""
    found = tuple(s for offer in offers for s in offer)
    if len(found) > MAX_OCCLUDERS:
        raise ValueError(f"{len(found)} solids in the scene (the plinths of grounded solids "
                         f"included); at most {MAX_OCCLUDERS}")
    return found


def _arrays(solids: Sequence[Solid] | SolidArrays) -> SolidArrays:
    return solids if isinstance(solids, SolidArrays) else solid_arrays(solids)


def occluder_uniforms(solids: Sequence[Solid] | SolidArrays,
                      camera_position: Any) -> dict[str, Any]:
    """Uniform values for ``glsl/lib/occluders.glsl`` (arrays of :data:`MAX_OCCLUDERS`, unused
    slots zero): count, shape ids, centres camera-relative (float64 subtraction, then float32),
    R as column-major mat3, params."""
    a = _arrays(solids)
    n = len(a)
    cam = np.asarray(camera_position, dtype=np.float64)
    center = np.zeros((MAX_OCCLUDERS, 3))
    center[:n] = a.center - cam
    axes = np.tile(np.eye(3), (MAX_OCCLUDERS, 1, 1))
    axes[:n] = a.axes
    params = np.zeros((MAX_OCCLUDERS, 4))
    params[:n] = a.params
    shape = np.zeros(MAX_OCCLUDERS, dtype=np.int32)
    shape[:n] = a.shape

    def rows(x: np.ndarray) -> list[tuple[float, ...]]:
        return [tuple(map(float, r)) for r in x.astype(np.float32)]

    return {
        "u_occluder_count": n,
        "u_occluder_shape": [int(s) for s in shape],
        "u_occluder_center": rows(center),
        # GLSL mat3 is column-major: columns R[:, 0], R[:, 1], R[:, 2] one after the other
        "u_occluder_axes": rows(np.transpose(axes, (0, 2, 1)).reshape(MAX_OCCLUDERS, 9)),
        "u_occluder_params": rows(params),
    }


# ---------------------------------------------------------------------------------------------
# signed distances and their gradients in a solid's local frame (twins of lib/sdf.glsl)


def sdf_sphere(p: np.ndarray, r: float) -> np.ndarray:
    return np.linalg.norm(p, axis=-1) - r


def sdf_box(p: np.ndarray, half: Sequence[float]) -> np.ndarray:
    q = np.abs(p) - np.asarray(half, dtype=np.float64)
    return np.linalg.norm(np.maximum(q, 0.0), axis=-1) + np.minimum(q.max(axis=-1), 0.0)


def _segment_offset(p: np.ndarray, half_length: float) -> np.ndarray:
    """p minus its closest point on the capsule's segment (x in [-half, half], y = z = 0)."""
    out = np.array(p, dtype=np.float64, copy=True)
    out[..., 0] -= np.clip(out[..., 0], -half_length, half_length)
    return out


def sdf_capsule(p: np.ndarray, half_length: float, r: float) -> np.ndarray:
    return np.linalg.norm(_segment_offset(p, half_length), axis=-1) - r


def _unit_or_up(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    up = np.broadcast_to(np.array([0.0, 1.0, 0.0]), v.shape)
    return np.where(n > 0.0, v / np.where(n > 0.0, n, 1.0), up)


def grad_sphere(p: np.ndarray) -> np.ndarray:
    return _unit_or_up(np.asarray(p, dtype=np.float64))


def _sign(x: np.ndarray) -> np.ndarray:
    return np.where(x < 0.0, -1.0, 1.0)      # sign with sign(0) = +1, as the GLSL


def grad_box(p: np.ndarray, half: Sequence[float]) -> np.ndarray:
    """Outside: towards the nearest point of the box; inside: the nearest face's normal (the
    first axis of the largest ``|p| - half`` wins ties, as in GLSL)."""
    p = np.asarray(p, dtype=np.float64)
    q = np.abs(p) - np.asarray(half, dtype=np.float64)
    outside = _unit_or_up(np.maximum(q, 0.0)) * _sign(p)
    axis = np.argmax(q, axis=-1)
    inside = np.zeros_like(p)
    np.put_along_axis(inside, axis[..., None],
                      np.take_along_axis(_sign(p), axis[..., None], axis=-1), axis=-1)
    return np.where((q.max(axis=-1) > 0.0)[..., None], outside, inside)


def grad_capsule(p: np.ndarray, half_length: float) -> np.ndarray:
    return _unit_or_up(_segment_offset(p, half_length))


def local_sdf(shape: int, params: Sequence[float], q: np.ndarray) -> np.ndarray:
    """Signed distance of local points ``q`` (..., 3) to one shape."""
    if shape == SPHERE:
        return sdf_sphere(q, params[0])
    if shape == BOX:
        return sdf_box(q, params[:3])
    return sdf_capsule(q, params[0], params[1])


def local_grad(shape: int, params: Sequence[float], q: np.ndarray) -> np.ndarray:
    """Unit gradient of :func:`local_sdf` (the outward normal on the surface)."""
    if shape == SPHERE:
        return grad_sphere(q)
    if shape == BOX:
        return grad_box(q, params[:3])
    return grad_capsule(q, params[0])


# ---------------------------------------------------------------------------------------------
# the union of the solids in world space (twins of lib/occluders.glsl)


def to_local(a: SolidArrays, i: int, points: np.ndarray) -> np.ndarray:
    """World points (..., 3) in solid ``i``'s local frame: R^T (p - c)."""
    return (np.asarray(points, dtype=np.float64) - a.center[i]) @ a.axes[i]


def solid_sdf(a: SolidArrays, points: np.ndarray) -> np.ndarray:
    """(n, ...) signed distance of world ``points`` to each solid."""
    pts = np.asarray(points, dtype=np.float64)
    return np.array([local_sdf(int(a.shape[i]), a.params[i], to_local(a, i, pts))
                     for i in range(len(a))]).reshape(len(a), *pts.shape[:-1])


def occluders_sdf(solids: Sequence[Solid] | SolidArrays, points: Any) -> np.ndarray:
    """min over the solids of the signed distance at world ``points`` (..., 3); :data:`FAR`
    without solids (``occluders_sdf`` in GLSL)."""
    a = _arrays(solids)
    pts = np.asarray(points, dtype=np.float64)
    if not len(a):
        return np.full(pts.shape[:-1], FAR)
    return solid_sdf(a, pts).min(axis=0)


def occluders_normal(solids: Sequence[Solid] | SolidArrays, points: Any) -> np.ndarray:
    """Unit gradient of :func:`occluders_sdf` at world ``points``: that of the nearest solid
    (the first one on ties), in world space; +y without solids."""
    a = _arrays(solids)
    pts = np.asarray(points, dtype=np.float64)
    out = np.zeros(pts.shape)
    out[..., 1] = 1.0
    if not len(a):
        return out
    nearest = solid_sdf(a, pts).argmin(axis=0)
    for i in range(len(a)):
        g = local_grad(int(a.shape[i]), a.params[i], to_local(a, i, pts)) @ a.axes[i].T
        out = np.where((nearest == i)[..., None], g, out)
    return out


# ---------------------------------------------------------------------------------------------
# ray casts (twins of lib/ray_shapes.glsl and of the pass's choice of hit)


def _ray_sphere(o: np.ndarray, d: np.ndarray, r: float) -> tuple[np.ndarray, np.ndarray]:
    b = np.sum(o * d, axis=-1)
    c = np.sum(o * o, axis=-1) - r * r
    h = b * b - c
    s = np.sqrt(np.where(h >= 0.0, h, np.nan))
    return -b - s, -b + s


def _ray_box(o: np.ndarray, d: np.ndarray, half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    safe = np.where(np.abs(d) < 1e-20, 1e-20, d)
    t1, t2 = (-half - o) / safe, (half - o) / safe
    tn, tf = np.minimum(t1, t2).max(axis=-1), np.maximum(t1, t2).min(axis=-1)
    miss = tn > tf
    return np.where(miss, np.nan, tn), np.where(miss, np.nan, tf)


def _ray_capsule(o: np.ndarray, d: np.ndarray, half_length: float, r: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The capsule is convex and the union of two balls and a finite cylinder along x: the
    ray's interval through it is the hull of the pieces' intervals."""
    pieces = [_ray_sphere(o - (sx * half_length, 0.0, 0.0), d, r) for sx in (-1.0, 1.0)]
    # infinite cylinder y^2 + z^2 <= r^2, cut by the slab |x| <= half_length
    a = d[..., 1] ** 2 + d[..., 2] ** 2
    b = o[..., 1] * d[..., 1] + o[..., 2] * d[..., 2]
    c = o[..., 1] ** 2 + o[..., 2] ** 2 - r * r
    h = b * b - a * c
    ok = (h >= 0.0) & (a > 0.0)
    s = np.sqrt(np.where(ok, h, 0.0))
    safe_a = np.where(a > 0.0, a, 1.0)
    cn, cf = (-b - s) / safe_a, (-b + s) / safe_a
    dx = np.where(np.abs(d[..., 0]) < 1e-20, 1e-20, d[..., 0])
    x1, x2 = (-half_length - o[..., 0]) / dx, (half_length - o[..., 0]) / dx
    tn, tf = np.maximum(cn, np.minimum(x1, x2)), np.minimum(cf, np.maximum(x1, x2))
    pieces.append((np.where(ok & (tn <= tf), tn, np.nan), np.where(ok & (tn <= tf), tf, np.nan)))
    near = np.fmin(np.fmin(pieces[0][0], pieces[1][0]), pieces[2][0])
    far = np.fmax(np.fmax(pieces[0][1], pieces[1][1]), pieces[2][1])
    return near, far


def local_ray(shape: int, params: Sequence[float], o: np.ndarray, d: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
    """(t_near, t_far) of rays ``o + t d`` (local frame, ``d`` unit) through one shape; NaN
    where they miss. t_near < 0 < t_far: the origin is inside."""
    o, d = np.asarray(o, dtype=np.float64), np.asarray(d, dtype=np.float64)
    p = np.asarray(params, dtype=np.float64)
    if shape == SPHERE:
        return _ray_sphere(o, d, p[0])
    if shape == BOX:
        return _ray_box(o, d, p[:3])
    return _ray_capsule(o, d, p[0], p[1])


def ray_hits(solids: Sequence[Solid] | SolidArrays, origin: Any, directions: Any
             ) -> tuple[np.ndarray, np.ndarray]:
    """(t, index): distance along unit world ``directions`` (..., 3) from ``origin`` to the
    surface the pass draws (the nearest entry; from inside a solid its exit), inf / -1 where no
    solid is hit."""
    a = _arrays(solids)
    d = np.asarray(directions, dtype=np.float64)
    best = np.full(d.shape[:-1], np.inf)
    index = np.full(d.shape[:-1], -1)
    for i in range(len(a)):
        o = np.broadcast_to(to_local(a, i, np.asarray(origin, dtype=np.float64)), d.shape)
        tn, tf = local_ray(int(a.shape[i]), a.params[i], o, d @ a.axes[i])
        t = np.where(tn > 0.0, tn, tf)
        t = np.where(np.isfinite(t) & (t > 0.0), t, np.inf)
        closer = t < best
        best, index = np.where(closer, t, best), np.where(closer, i, index)
    return best, index


# ---------------------------------------------------------------------------------------------
# standing on the ground: nothing floats



def grounded(solids: Sequence[Solid], ground: Ground | None) -> tuple[Solid, ...]:
    """``solids`` with every ``on_ground`` one placed: its centre ``y`` a height above the
    ground at its (x, z), and, where the ground under its footprint falls below the solid, a
    plinth down to :data:`PLINTH_SINK` under the lowest ground there (:func:`footprint`):
    an upright box (turned about y only) extends its own bottom, any other solid stands on a
    box of its colour under its lowest point, as wide as its footprint. ``ValueError`` when a
    solid is grounded and there is no ground."""
    out: list[Solid] = []
    for s in solids:
        if not s.on_ground:
            out.append(s)
            continue
        if ground is None:
            raise ValueError("on_ground needs a [landscape] section")
        x, y, z = s.center
        s = dataclasses.replace(s, center=(x, y + float(ground.height((x, z))[0]), z),
                                on_ground=False)
        out.extend(_on_plinth(s, ground))
    return tuple(out)


@dataclass(frozen=True)
class Footprint:
    """A solid's footprint, sampled in its yaw frame: ``xz`` (n, 2) world points covering the
    rectangle of ``half`` extents (along ``yaw`` degrees about y), ``bottom`` (n,) the solid's
    lowest point over each (NaN where the vertical misses it)."""

    xz: np.ndarray
    bottom: np.ndarray
    yaw: float
    half: tuple[float, float]


def footprint(solid: Solid) -> Footprint:
    """The rectangle (turned with the solid's yaw) its vertical projection fills, sampled
    every :data:`~noisefx.passes.ground.FOOTPRINT_STEP` m (edges included), and the solid's
    underside over it: a vertical ray cast down through the solid at every sample."""
    a = solid_arrays([solid])
    axes, c = a.axes[0], a.center[0]
    ex = next(v[[0, 2]] for v in (axes[:, 0], axes[:, 2], np.array([1.0, 0.0, 0.0]))
              if np.hypot(v[0], v[2]) > 1e-6)
    ex = ex / np.linalg.norm(ex)
    ez = np.array([-ex[1], ex[0]])                   # Ry(yaw) maps local z to (sin, 0, cos)
    corners = np.array([(sx, sy, sz) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    world = (corners * a.bounds()[0]) @ axes.T       # bounding box corners, from the centre
    half = (float(np.abs(world[:, [0, 2]] @ ex).max()), float(np.abs(world[:, [0, 2]] @ ez).max()))
    uv = grid_offsets(*half) * (1.0 - 1e-9)          # just inside: rays on an edge miss it
    xz = c[[0, 2]] + uv[:, :1] * ex + uv[:, 1:] * ez
    top = c[1] + float(np.linalg.norm(a.bounds()[0])) + 1.0
    origin = np.column_stack([xz[:, 0], np.full(len(xz), top), xz[:, 1]])
    down = np.broadcast_to(np.array([0.0, -1.0, 0.0]), origin.shape)
    _, t_far = local_ray(int(a.shape[0]), a.params[0], to_local(a, 0, origin), down @ axes)
    yaw = math.degrees(math.atan2(-ex[1], ex[0]))    # Ry(yaw) maps local x to (cos, 0, -sin)
    return Footprint(xz, top - t_far, yaw, half)


def _on_plinth(s: Solid, ground: Ground) -> tuple[Solid, ...]:
    """``s`` (placed) alone when no point of its footprint has air under it; else ``s`` with
    its plinth (see :func:`grounded`)."""
    f = footprint(s)
    hit = np.isfinite(f.bottom)
    heights = ground.height(f.xz)
    if not (f.bottom[hit] > heights[hit]).any():
        return (s,)
    low = float(heights.min()) - PLINTH_SINK
    axes = rotation_matrix(s.rotation)
    if s.shape == "box" and abs(axes[1, 1]) > 1.0 - 1e-9:    # upright: the box reaches down
        top = s.center[1] + s.size[1] / 2.0
        return (dataclasses.replace(s, center=(s.center[0], (top + low) / 2.0, s.center[2]),
                                    size=(s.size[0], top - low, s.size[2])),)
    top = float(np.nanmin(f.bottom))
    plinth = Solid(shape="box", center=(s.center[0], (top + low) / 2.0, s.center[2]),
                   size=(2.0 * f.half[0], top - low, 2.0 * f.half[1]),
                   rotation=(0.0, f.yaw, 0.0), color=s.color)
    return (s, plinth)
