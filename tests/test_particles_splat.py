"""The particles' sprites by compute splat (``particles.sprites = "splat"``,
:mod:`noisefx.effects.particles.splat`) against the GL points they replace and the float64
twin (:mod:`noisefx.effects.particles.twin.sprite`).

Most tests drive the real :class:`~noisefx.effects.particles.particles.ParticlesPass` from a
test pass (``sprite_probe``, translucent) that writes a hand-made pool into its current state
buffer and hides its simulation from the host (never stepped), so both paths draw exactly the
particles the test chose. Scenes are black without a sky: the HDR pixel is what the sprites
added (plus an occluder's shading where there is one). The HDR target is RGBA16F (1 ulp =
2^-10 relative at most).

Measured on llvmpipe (LLVM 15.0.6, 256 bits):

- isolated sprites of 1 to 64 px (the largest through the tiled kernel): the same pixels as
  the points but 1-2 of ~54,000 at the footprint's edge, where the weight is ~0; values within
  1-3 float16 ulp, and up to 6e-4 of the peak at the edge of small sprites (llvmpipe's
  ``gl_PointCoord``); ``err / tol`` 0.6 for the bound below;
- the particles scene (the ball occludes part of the plume), frame 45 at 256x144: what the
  splat adds is the twin's exact sum within 1.7 float16 ulp; the points lose 3.3 % of it
  (the target rounds to float16 after every fragment, and in the plume's core a sprite adds
  less than half an ulp: up to 10.8 % low there). Points against splat: HDR RMS 0.0071, the
  largest difference 0.84 at a pixel of 8.0 (11.8 %); in 8 bits RMS 0.16 levels, 75 px off by
  more than 2 levels, at most 8 levels.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from noisefx.effects.particles.fluid_settings import FluidSettings
from noisefx.effects.particles.limits import SPRITE_GROUP, SPRITE_MAX_SCALE
from noisefx.effects.particles.particles import ParticlesPass
from noisefx.effects.particles.settings import Emitter, ParticlesSettings
from noisefx.effects.particles.splat import fixed_scale
from noisefx.effects.particles.twin.sprite import sprite_colors, sprite_image
from noisefx.effects.particles.vortex import VortexSettings
from noisefx.passes.api import BuildContext, FrameInputs, Pass
from noisefx.passes.spec import PassSpec, Phase
from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import load_scene, parse_document
from noisefx.scene.overrides import apply_sets
from tests.frames import hosted, read_hdr
from tests.pools import pool
from tests.scenes import GOLDEN_SIZE

SIZE = (320, 180)
SOURCE = Path(__file__).parent / "scenes" / "splat_test.toml"     # not a file
CAMERA = {"position": [0.0, 0.0, 3.0], "target": [0.0, 0.0, 0.0], "fov": 40.0,
          "near": 0.05, "far": 100.0}
COLORS = ((1.0, 0.5, 0.25), (0.2, 0.6, 1.5))
BALL = [{"shape": "sphere", "center": [0.0, 0.0, 0.0], "radius": 0.3}]
ULP = 2.0 ** -10                # float16's largest relative spacing


# ---------------------------------------------------------------------------------------------
# a pool the test chooses, drawn by the particles pass


def particles_settings(count: int, sprites: str, size: float = 0.03,
                       brightness: float = 1.0, colors: tuple[Any, ...] = COLORS[:1]
                       ) -> ParticlesSettings:
    """A pool of ``count`` split evenly between one emitter per colour; no fluid, no vortex
    (the pool is never stepped)."""
    return ParticlesSettings(
        count=count, sprites=sprites, size=size, brightness=brightness, smoke=(0.1, 0.1, 0.1),
        emitters=tuple(Emitter(color=c, rate=1000.0) for c in colors),
        fluid=dataclasses.replace(FluidSettings(), enabled=False),
        vortex=VortexSettings(enabled=False))


@dataclass(frozen=True)
class ProbeSettings:
    """No keys: the pool and its settings come from the test (``probe_spec``)."""


class ProbePass(Pass):
    """A ParticlesPass whose current state is ``state`` and whose simulation the host never
    sees (so never steps)."""

    name = "sprite_probe"

    def __init__(self, build: BuildContext, settings: ParticlesSettings,
                 state: np.ndarray) -> None:
        self.inner = ParticlesPass(build, settings)
        sim = self.inner.simulation
        sim.buffers[sim.current].write(state.tobytes())
        self.state = self.inner.state

    def render(self, frame: FrameInputs) -> None:
        self.inner.render(frame)


def config(state: np.ndarray, settings: ParticlesSettings, size: tuple[int, int] = SIZE,
           occluders: list[dict[str, Any]] | None = None,
           camera: dict[str, Any] | None = None) -> SceneConfig:
    from noisefx.scene.registry import active_specs

    spec = PassSpec("sprite_probe", ProbeSettings,
                    lambda build, _: ProbePass(build, settings, state), Phase.TRANSLUCENT)
    raw: dict[str, Any] = {
        "render": {"size": list(size), "fps": 30.0, "seed": 3, "background": [0.0] * 3},
        "camera": camera or CAMERA, "sprite_probe": {}}
    if occluders is not None:
        raw["occluders"] = occluders
    specs = [s for s in active_specs() if s.name == "occluders"] + [spec]
    return parse_document(raw, SOURCE, specs)


def probe(host: SceneHost) -> ParticlesPass:
    return next(p for spec, p, _ in host.passes if spec.name == "sprite_probe").inner


def render(ctx: Any, state: np.ndarray, sprites: str, **kwargs: Any) -> np.ndarray:
    """The HDR image (row 0 = the bottom row) of ``state`` drawn by ``sprites``."""
    target = kwargs.pop("target", SIZE)
    occluders = kwargs.pop("occluders", None)
    with hosted(ctx, config(state, particles_settings(len(state), sprites, **kwargs), target,
                            occluders)) as host:
        host.frame(0)
        return read_hdr(host)


def point_tolerance(points: np.ndarray, peak: float) -> np.ndarray:
    """What the splat may differ from the points by at each pixel: 4 float16 ulp of the value
    (both round once; llvmpipe's blend rounds towards zero) and 1e-3 of the brightest sprite's
    peak (the points' ``gl_PointCoord`` at a footprint's edge)."""
    return 4.0 * ULP * np.abs(points) + 1e-3 * peak


# ---------------------------------------------------------------------------------------------
# 1. the fixed-point scale


@pytest.mark.parametrize(("count", "brightness", "colors"), [
    (200_000, 0.04, [(1.0, 0.5, 0.15), (0.05, 0.05, 0.055)]),      # the particles scene
    (2_000_000, 0.02, [(4.0, 1.4, 0.3), (0.035, 0.033, 0.032)]),
    (1, 1e-6, [(0.1, 0.1, 0.1)]),
    (2_000_000, 1e6, [(1e3, 0.0, 0.0)]),                           # the keys' upper limits
])
def test_the_fixed_point_scale_never_overflows_a_pixel(count, brightness, colors) -> None:
    """The scale is a power of two, at most SPRITE_MAX_SCALE, and every particle on one pixel
    at full weight, each rounded up, still fits 32 bits."""
    scale = fixed_scale(count, brightness, colors)
    bound = brightness * max(max(c) for c in colors)
    assert scale <= SPRITE_MAX_SCALE
    assert float(np.log2(scale)).is_integer()
    assert count * (bound * scale + 1.0) < 2.0 ** 32
    assert count * (bound * 2.0 * scale + 1.0) >= 2.0 ** 32 or scale == SPRITE_MAX_SCALE
    assert fixed_scale(count, 0.0, colors) == SPRITE_MAX_SCALE


def test_the_largest_pool_fits_one_dispatch_row() -> None:
    """The splat dispatches ceil(count / SPRITE_GROUP) work groups along x alone."""
    from noisefx.effects.particles.settings import MAX_COUNT
    from noisefx.effects.particles.splat import MAX_GROUPS

    assert -(-MAX_COUNT // SPRITE_GROUP) <= MAX_GROUPS


def test_the_particles_scene_gets_a_fine_scale() -> None:
    """200,000 particles of brightness 0.04: 2^19 units (2e-6 per sprite and pixel)."""
    assert fixed_scale(200_000, 0.04, [(1.0, 0.5, 0.15), (0.05, 0.05, 0.055)]) == 2.0 ** 19


# ---------------------------------------------------------------------------------------------
# 2. the footprint, the colour and the clipping of a GL point


def scattered(rng: np.random.Generator) -> np.ndarray:
    """50 particles on a jittered 10 x 5 grid in the view, at depths -1 .. 0.5 (1.5 to 4 m
    from the camera), ages over their whole life: isolated sprites of every colour mix."""
    xs, ys = np.meshgrid(np.arange(10), np.arange(5), indexing="ij")
    pos = np.stack([-1.6 + 0.36 * xs.ravel(), -0.8 + 0.4 * ys.ravel(),
                    rng.uniform(-1.0, 0.5, 50)], axis=1)
    pos[:, :2] += rng.uniform(-0.03, 0.03, (50, 2))
    return pool(pos, rng.uniform(0.0, 4.0, 50))


@pytest.mark.parametrize("size", [0.004, 0.03, 0.3, 1.0])
def test_isolated_sprites_are_the_points(ctx, size: float) -> None:
    """Sprites of 1 px (0.004 m), ~3 px, ~25 px and 64 px (1 m: the clamp, every one drawn by
    the tiled kernel) of two emitters fading to smoke: the splat covers the points' pixels
    (but for 3 where the weight is ~0) with their values within :func:`point_tolerance`."""
    state = scattered(np.random.default_rng(5))
    points = render(ctx, state, "points", size=size, colors=COLORS)
    splat = render(ctx, state, "splat", size=size, colors=COLORS)
    peak = max(max(c) for c in COLORS)
    covered_points, covered_splat = points.sum(-1) > 0, splat.sum(-1) > 0
    ratio = float((np.abs(splat - points) / point_tolerance(points, peak)).max())
    print(f"size {size}: {covered_points.sum()} px, {(covered_points ^ covered_splat).sum()} "
          f"differ in coverage; err / tol {ratio:.2f}")
    assert covered_points.sum() >= 25          # (a 1 px sprite off its pixel centre adds 0)
    assert (covered_points ^ covered_splat).sum() <= 3
    assert ratio <= 1.0


def test_the_largest_sprites_go_to_the_tiled_kernel(ctx) -> None:
    """Sprites of 64 px (size 1 m at 1 and 3 m: the clamp) are drawn by the tiled kernel (one
    work group per sprite), the same particles' 3-7 px sprites (0.03 m) inline."""
    state = pool([(0.0, 0.0, 2.0), (0.5, 0.3, 0.0)])
    counts = []
    for size in (0.03, 1.0):
        with hosted(ctx, config(state, particles_settings(2, "splat", size=size))) as host:
            host.frame(0)
            counts.append(probe(host).splat.tiled())
    assert counts == [0, 2]


def test_nothing_is_added_by_particles_the_points_do_not_draw(ctx) -> None:
    """Behind the camera, nearer than the near plane, beyond the far plane, unborn, NaN, and
    centred just off the screen with a footprint reaching into it (a GL point is clipped by its
    centre): neither path adds anything; the splat leaves no sum, no box and no tiled
    sprite. The same pool with one particle in view does add (the test can fail)."""
    half_w = 3.0 * np.tan(np.radians(20.0)) * SIZE[0] / SIZE[1]   # the view's edge at z = 0
    unseen = [(0.0, 0.0, 4.0),                  # behind the camera (w < 0)
              (0.0, 0.0, 2.97),                 # 0.03 m in front: nearer than near = 0.05
              (0.0, 0.0, -150.0),               # beyond far = 100
              (half_w + 0.01, 0.0, 0.0),        # centre 0.5 px off the right edge
              (0.0, 0.0, 0.0),                  # unborn (below)
              (float("nan"), 0.0, 0.0)]
    ages = [0.0, 0.0, 0.0, 0.0, -1.0, 0.0]
    visible = [(half_w - 0.01, 0.0, 0.0)]
    for positions, ages_, seen in ((unseen, ages, False), (unseen + visible, [*ages, 0.0], True)):
        state = pool(positions, ages_)
        images = []
        for sprites in ("points", "splat"):
            with hosted(ctx, config(state, particles_settings(len(state), sprites, size=0.3))
                        ) as host:
                host.frame(0)
                images.append(read_hdr(host))
                splat = probe(host).splat
                if splat is not None:
                    splat.splat(host.inputs(0, 0.0, host.camera_at(0.0)))
                    sums = splat.sums()
                    box = np.frombuffer(splat.bounds.read(), dtype=np.uint32)
                    tiled = splat.tiled()
                    splat.add(host.inputs(0, 0.0, host.camera_at(0.0)))
        if seen:
            assert all(img.max() > 0.05 for img in images)
            assert sums.any()
        else:
            assert all((img == 0.0).all() for img in images)
            assert not sums.any()
            assert box[0] > box[4] and box[1] > box[5]      # empty box: lo > hi
            assert tiled == 0


# ---------------------------------------------------------------------------------------------
# 3. the depth test


def test_a_particle_behind_the_occluder_adds_nothing(ctx) -> None:
    """A ball of radius 0.3 m at the origin: a particle behind its centre adds nothing (the
    image equals the ball's alone, bit for bit, in both paths); one in front of it adds; a
    large sprite straddling its silhouette from behind adds nothing on the ball's pixels
    and something on every other pixel of its footprint."""
    behind, front, edge = (0.0, 0.0, -0.6), (0.0, 0.0, 0.6), (0.25, 0.1, -0.5)
    for sprites in ("points", "splat"):
        ball = render(ctx, pool([behind], -1.0), sprites, occluders=BALL)
        hidden = render(ctx, pool([behind]), sprites, size=0.1, occluders=BALL)
        shown = render(ctx, pool([front]), sprites, size=0.1, occluders=BALL)
        assert ball.max() > 0.05                        # the ball is lit
        assert (hidden == ball).all(), sprites
        assert (shown - ball).max() > 0.1, sprites
    # the large sprite behind the silhouette: nothing where the ball is, all of it elsewhere
    free = render(ctx, pool([edge]), "splat", size=0.4).sum(-1) > 0
    with hosted(ctx, config(pool([edge], -1.0), particles_settings(1, "splat"),
                            occluders=BALL)) as host:
        host.frame(0)
        ball = read_hdr(host)
        on_ball = host.targets.read_depth()[::-1] != host.depth.clear
    for sprites in ("points", "splat"):
        image = render(ctx, pool([edge]), sprites, size=0.4, occluders=BALL)
        added = (image - ball).sum(-1)
        print(f"edge sprite, {sprites}: {(free & on_ball).sum()} px behind the ball, "
              f"{(free & ~on_ball).sum()} px beside it")
        assert (free & on_ball).sum() > 100 and (free & ~on_ball).sum() > 100
        assert (added[free & on_ball] == 0.0).all(), sprites
        assert (added[free & ~on_ball] > 0.0).all(), sprites


# ---------------------------------------------------------------------------------------------
# 4. a whole scene: the exact sum, and the points it replaces


def scene_frame(ctx: Any, sprites: str, frame: int = 45) -> dict[str, Any]:
    """Frame ``frame`` of the bundled particles scene at the golden size: the HDR image, the
    same frame with the sprites' brightness 0 (a live change: the simulation is the same),
    the 8-bit image and the float64 twin of what the sprites add."""
    cfg = apply_sets(load_scene("particles"), [
        f"render.size=[{GOLDEN_SIZE[0]}, {GOLDEN_SIZE[1]}]", f'particles.sprites="{sprites}"'])
    with hosted(ctx, cfg) as host:
        host.frame(frame)
        out: dict[str, Any] = {"hdr": read_hdr(host), "rgb": host.read_rgb()}
        p = next(p for spec, p, _ in host.passes if spec.name == "particles")
        s, sim = p.settings, p.simulation
        t = host.clock.time(frame)
        inputs = host.inputs(frame, t, host.camera_at(t))
        colors = sprite_colors(sim.state(), sim.layout.first, [e.color for e in s.emitters],
                               s.smoke, s.brightness)
        out["twin"] = sprite_image(sim.state(), colors, inputs.view_projection_relative,
                                   inputs.relative(sim.origin), s.size * inputs.focal_px,
                                   inputs.size, host.targets.read_depth()[::-1],
                                   host.depth.reversed)
        assert host.update_pass("particles", dataclasses.replace(cfg.passes["particles"],
                                                                 brightness=0.0))
        host.frame(frame)
        out["background"] = read_hdr(host)
    return out


def test_the_splat_adds_the_exact_sum_and_matches_the_points(ctx) -> None:
    """The particles scene (the ball hides part of the plume), frame 45: what the splat adds
    is the twin's exact sum within 3 float16 ulp of the pixel (its fixed point rounds each
    sprite by 2^-20 at most, the target once); the points, rounding after every sprite, add
    less in the dense core. The two images differ by HDR RMS <= 0.015 and at most 20 % of a
    pixel (measured: 0.0071, 11.8 %)."""
    from noisefx.testing import compare

    points, splat = scene_frame(ctx, "points"), scene_frame(ctx, "splat")
    twin = splat["twin"]
    assert np.array_equal(points["twin"], twin)          # the same state, camera and depth
    assert (points["background"] == splat["background"]).all()
    result = {}
    for name, run in (("points", points), ("splat", splat)):
        added = run["hdr"] - run["background"]
        ulps = np.abs(added - twin) / (ULP * np.maximum(run["hdr"], 2.0 ** -14))
        result[name] = ulps
        print(f"{name}: adds {added.sum():.2f} of the twin's {twin.sum():.2f}; "
              f"max {ulps.max():.1f} ulp")
    diff = np.abs(points["hdr"] - splat["hdr"])
    rms = float(np.sqrt(np.mean(diff ** 2)))
    rel = float((diff / np.maximum(points["hdr"], 0.05)).max())
    print(f"points - splat: HDR RMS {rms:.4f}, max {diff.max():.3f} ({rel:.1%}); 8-bit "
          f"{compare(splat['rgb'], points['rgb']).summary()}")
    assert twin.max() > 4.0                               # a dense core
    assert (result["splat"] > 3.0).sum() == 0
    assert result["points"].max() > 10.0                  # float16 rounding per sprite
    assert rms <= 0.015
    assert rel <= 0.2


def test_the_splat_does_not_depend_on_the_order_of_the_pool(ctx) -> None:
    """Integer sums: 5000 overlapping sprites and the same pool shuffled give the same bits."""
    rng = np.random.default_rng(11)
    pos = rng.normal((0.0, 0.0, 0.0), 0.2, (5000, 3))
    ages = rng.uniform(0.0, 4.0, 5000)
    order = rng.permutation(5000)
    a = render(ctx, pool(pos, ages), "splat", size=0.05, brightness=0.2)
    b = render(ctx, pool(pos[order], ages[order]), "splat", size=0.05, brightness=0.2)
    assert a.max() > 1.0
    assert (a == b).all()


# ---------------------------------------------------------------------------------------------
# 5. the pass: only the chosen path, live keys, a new size


@pytest.mark.parametrize("sprites", ["points", "splat"])
def test_only_the_chosen_sprite_path_is_built(ctx, sprites: str) -> None:
    """``sprites = "points"`` builds the point program and its vertex arrays but no splat
    kernel, resolve or buffer; ``"splat"`` the splat's and none of the points'."""
    cfg = apply_sets(load_scene("particles"), [f'particles.sprites="{sprites}"',
                                               "particles.count=2000", "render.size=[64,36]"])
    with hosted(ctx, cfg) as host:
        host.frame(1)
        names = [b.name for b in host.built() if b.owner == "particles"]
        img = host.read_rgb()
    splat = [n for n in names if "splat" in n]
    points = [n for n in names if "sprite.vert" in n or n.startswith("particles/sprites")]
    print(sprites, names)
    assert np.isfinite(img).all()
    if sprites == "splat":
        assert {"particles/sprite_splat.comp", "particles/sprite_resolve.vert+"
                "particles/sprite_resolve.frag", "particles/splat_accum"} <= set(names)
        assert points == []
    else:
        assert splat == []
        assert {"particles/sprite.vert+particles/sprite.frag", "particles/sprites0"} \
            <= set(names)


def test_live_size_and_brightness_and_a_new_target_size(ctx) -> None:
    """The splat takes ``size`` and ``brightness`` live (the image equals a fresh build's,
    bit for bit) and a resized target (its sums are made again at the new size)."""
    state = scattered(np.random.default_rng(2))
    s = particles_settings(len(state), "splat", size=0.05, brightness=0.5)
    changed = dataclasses.replace(s, size=0.2, brightness=2.0)
    with hosted(ctx, config(state, s)) as host:
        host.frame(0)
        assert probe(host).update(changed)
        host.frame(0)
        live = read_hdr(host)
        host.resize((160, 90))
        host.frame(0)
        resized = read_hdr(host)
    with hosted(ctx, config(state, changed)) as host:
        host.frame(0)
        fresh = read_hdr(host)
    with hosted(ctx, config(state, changed, size=(160, 90))) as host:
        host.frame(0)
        fresh_small = read_hdr(host)
    assert fresh.max() > 0.5
    assert (live == fresh).all()
    assert (resized == fresh_small).all()
