"""The particles' voxel render path (:mod:`noisefx.effects.particles.voxels`): the splat's
voxels and trilinear weights, its fixed-point mass (exact), unborn and non-finite particles,
the march of a uniform block against the closed form c (1 - e^(-sigma l)) from outside, from
inside and cut by an occluder, determinism, and what the particles pass builds for each render path.

Most tests drive a :class:`VoxelRenderer` through the scene host from a test pass
(``voxel_probe``, translucent) that holds a hand-made pool: the state buffers of a
ParticleSimulation ("4f 4f 1u": position + age, velocity + life, generation) written from
numpy, so the splat sees exactly the particles the test chose. Scenes are black, without a sky:
with premultiplied blending over black the HDR pixel is the march's L. The HDR target is
RGBA16F: tolerances are relative to float16's ulp (2^-11, llvmpipe rounds to within 2^-10).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from noisefx.effects.particles.voxels import VoxelRenderer, mass_unit, split_shares
from noisefx.passes.api import BuildContext, FrameInputs, GLState, Pass
from noisefx.passes.spec import PassSpec, Phase
from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import parse_document
from tests.frames import hosted, pixel_rays, read_hdr
from tests.pools import pool

SIZE = (160, 90)
SOURCE = Path(__file__).parent / "scenes" / "voxels_test.toml"    # not a file
COLOR = (1.0, 0.5, 0.25)
SMOKE = (0.1, 0.1, 0.1)
REL, ABS = 2e-3, 2e-5       # float16 target (1 ulp <= 2^-10 relative) + float32 march


# ---------------------------------------------------------------------------------------------
# a pool the test chooses, voxelized through the host


def voxel_settings(count: int, cells=(8, 8, 8), lo=(0.0, 0.0, 0.0), hi=(1.0, 1.0, 1.0),
                   density: float = 1e-3, emission: float = 1.0, colors=(COLOR,)
                   ) -> SimpleNamespace:
    """What VoxelRenderer reads of ParticlesSettings (one emitter per colour)."""
    emitters = tuple(SimpleNamespace(color=c) for c in colors)
    return SimpleNamespace(count=count, emitters=emitters, smoke=SMOKE,
                           fluid=SimpleNamespace(lo=lo, hi=hi), voxel_cells=cells,
                           voxel_density=density, voxel_emission=emission)


@dataclass(frozen=True)
class ProbeSettings:
    """No keys: the pool and its settings come from the test (``probe_spec``)."""


class FakeSimulation:
    """The parts of ParticleSimulation the voxel renderer reads."""

    def __init__(self, build: BuildContext, state: np.ndarray, origin: Any,
                 first: tuple[int, ...]) -> None:
        self.buffers = [build.res.buffer(f"voxel_probe/state{i}", state.tobytes())
                        for i in range(2)]
        self.current = 1                       # the second buffer: `current` is honoured
        self.origin = np.asarray(origin, dtype=np.float64)
        self.layout = SimpleNamespace(first=first)


class ProbePass(Pass):
    name = "voxel_probe"
    state = GLState(depth_test=False, cull="front", blend="premultiplied")   # ParticlesPass's

    def __init__(self, build: BuildContext, state: np.ndarray, settings: SimpleNamespace,
                 origin: Any, render: bool, first: tuple[int, ...], full: bool) -> None:
        self.sim = FakeSimulation(build, state, origin, first)
        self.voxels = VoxelRenderer(build, settings, self.sim)
        self.enabled, self.full = render, full

    def render(self, frame: FrameInputs) -> None:
        if not self.enabled:
            return
        vox = self.voxels
        vox.splat()
        vox.resolve()
        if self.full:                          # every brick occupied: no sample skipped
            vox.bricks.write(b"\x01" * int(np.prod(vox.brick_cells)))
        vox.march(frame)


def probe_spec(state: np.ndarray, settings: SimpleNamespace, origin: Any = (0.0, 0.0, 0.0),
               render: bool = True, first: tuple[int, ...] = (0,), full: bool = False
               ) -> PassSpec:
    """The test pass holding ``state``; ``first``: each emitter's first particle; ``full``:
    march without skipping empty bricks."""
    return PassSpec("voxel_probe", ProbeSettings,
                    lambda build, _: ProbePass(build, state, settings, origin, render, first,
                                               full),
                    Phase.TRANSLUCENT)


def config(spec: PassSpec, camera: dict[str, Any] | None = None,
           occluders: list[dict[str, Any]] | None = None, background: float = 0.0
           ) -> SceneConfig:
    from noisefx.scene.registry import active_specs

    raw: dict[str, Any] = {
        "render": {"size": list(SIZE), "fps": 30.0, "seed": 3, "background": [background] * 3},
        "camera": camera or {"position": [0.5, 0.9, 3.0], "target": [0.5, 0.5, 0.5],
                             "fov": 40.0, "near": 0.05, "far": 100.0},
        "voxel_probe": {},
    }
    specs = [s for s in active_specs() if s.name == "occluders"] + [spec]
    if occluders is not None:
        raw["occluders"] = occluders
    return parse_document(raw, SOURCE, specs)


def probe(host: SceneHost) -> VoxelRenderer:
    return next(p for spec, p, _ in host.passes if spec.name == "voxel_probe").voxels


def box_lengths(origin: np.ndarray, dirs: np.ndarray, lo: Any, hi: Any,
                s_max: np.ndarray | None = None) -> np.ndarray:
    """Length of each ray (from ``origin``) inside the box [lo, hi], up to ``s_max``."""
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / np.where(np.abs(dirs) < 1e-30, 1e-30, dirs)
        t0 = (np.asarray(lo) - origin) * inv
        t1 = (np.asarray(hi) - origin) * inv
    near = np.maximum(np.minimum(t0, t1).max(axis=1), 0.0)
    far = np.maximum(t0, t1).min(axis=1)
    if s_max is not None:
        far = np.minimum(far, s_max)
    return np.maximum(far - near, 0.0)


def lattice(cells: tuple[int, int, int], lo: Any, hi: Any) -> np.ndarray:
    """One position at every voxel centre: a uniform block of density."""
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    h = (hi - lo) / np.asarray(cells)
    idx = np.stack(np.meshgrid(*(np.arange(n) for n in cells), indexing="ij"), -1)
    return (lo + (idx.reshape(-1, 3) + 0.5) * h).astype(np.float32)


# ---------------------------------------------------------------------------------------------
# 1. the splat


def test_mass_unit_never_overflows_a_voxel() -> None:
    """The fixed-point unit is a power of two, 2^16 for small pools, and count x unit fits in
    32 bits for every pool size up to the schema's 2M (2048 there)."""
    assert mass_unit(1) == 1 << 16
    assert mass_unit(200_000) == 1 << 14
    assert mass_unit(2_000_000) == 2048
    for count in (1, 65_535, 65_536, 65_537, 200_000, 1_999_999, 2_000_000):
        unit = mass_unit(count)
        assert unit & (unit - 1) == 0                       # a power of two: exact floats
        assert count * unit < 1 << 32                       # no sum can overflow
        assert unit == 1 << 16 or 2 * count * unit >= 1 << 32   # the finest that fits


@pytest.mark.parametrize(("position", "age"), [((0.40, 0.55, 0.30), 0.0),
                                             ((0.5625, 0.1875, 0.9375), 1.2),
                                             ((0.03, 0.97, 0.5), 4.0)])
def test_one_particle_splats_trilinear_weights_into_its_eight_voxels(ctx, position, age
                                                                      ) -> None:
    """A particle at a known point of an 8^3 grid over the unit cube (voxel 1/8 m) adds mass to
    exactly the 8 voxels whose centres surround it, in shares equal to the trilinear weights
    (within 1.5 fixed-point units: three integer roundings) that sum to the unit exactly; the
    touched range is those voxels. At a voxel centre (second case) all the mass goes to one
    voxel. Near the border (third case) the shares of voxels outside the grid are dropped.
    Each share is split between the emitter's colour channel and the smoke's by s =
    smoothstep(0, 0.6, age / life): s = 0, 0.5 and 1 at ages 0, 1.2 and 4 s of a 4 s life."""
    state = pool([position], age)
    s = voxel_settings(1)
    with hosted(ctx, config(probe_spec(state, s, render=False))) as host:
        vox = probe(host)
        vox.splat()
        sums = vox.sums()
        lo, hi = vox.touched()
        vox.clear()
    unit = vox.unit
    assert sums.shape == (8, 8, 8, 2)                        # one emitter colour + smoke
    g = np.asarray(position, dtype=np.float64) * 8.0 - 0.5
    i0 = np.floor(g).astype(int)
    f = g - i0
    expected = np.zeros((8, 8, 8), dtype=np.int64)           # (z, y, x)
    weights = np.zeros((8, 8, 8))
    shares = split_shares(unit, f)
    for x in (0, 1):
        for y in (0, 1):
            for z in (0, 1):
                c = i0 + np.array((x, y, z))
                if ((c >= 0) & (c < 8)).all():
                    w = (f[0] if x else 1 - f[0]) * (f[1] if y else 1 - f[1]) \
                        * (f[2] if z else 1 - f[2])
                    expected[c[2], c[1], c[0]] = shares[x, y, z]
                    weights[c[2], c[1], c[0]] = w * unit
    mass = sums.astype(np.int64).sum(-1)
    print(f"{position}: unit {unit}, shares {sorted(expected[expected > 0].tolist())}")
    assert (mass == expected).all()
    assert np.abs(mass - weights).max() <= 1.5
    assert shares.sum() == unit
    dropped = position[0] < 1 / 16          # the third case: x below the first centre
    assert (int(mass.sum()) < unit) == dropped
    smoke = {0.0: 0.0, 1.2: 0.5, 4.0: 1.0}[age]
    assert (np.abs(sums[..., 1] - np.floor(smoke * expected + 0.5)) <= 1).all()
    touched = np.argwhere(expected > 0)[:, ::-1]             # (x, y, z)
    assert lo == tuple(np.maximum(i0, 0)) and hi == tuple(np.minimum(i0 + 1, 7))
    assert (touched >= lo).all() and (touched <= hi).all()


def test_total_mass_is_the_live_count_times_the_unit_exactly(ctx) -> None:
    """20000 seeded particles inside a 16 x 24 x 16 grid (between the outermost voxel
    centres, so no share falls outside), a third of them unborn (age < 0): the channels sum
    to (live count) x unit exactly (fixed point, no rounding at all), and the resolved sigma
    integrates to live count x voxel_density (float32 sums)."""
    rng = np.random.default_rng(7)
    n = 20_000
    lo, hi = (-1.0, 0.0, -1.0), (1.0, 3.0, 1.0)
    half = 0.5 * (np.asarray(hi) - lo) / (16, 24, 16)
    pos = rng.uniform(np.asarray(lo) + half, np.asarray(hi) - half, (n, 3))
    ages = np.where(rng.random(n) < 1 / 3, -rng.uniform(0.01, 3.0, n), rng.uniform(0, 4, n))
    live = int((ages >= 0).sum())
    s = voxel_settings(n, cells=(16, 24, 16), lo=lo, hi=hi, density=2e-4)
    with hosted(ctx, config(probe_spec(pool(pos, ages), s, render=False))) as host:
        vox = probe(host)
        vox.splat()
        total = int(vox.sums().astype(np.int64).sum())
        vox.resolve()
        after = vox.sums()
        volume = vox.volume_array()
    voxel = np.prod((np.asarray(hi) - lo) / (16, 24, 16))
    print(f"live {live} of {n}, unit {vox.unit}, total {total}")
    assert total == live * vox.unit
    assert not after.any()                                    # the resolve zeroes the sums
    assert volume[..., 3].sum() * voxel == pytest.approx(live * 2e-4, rel=1e-5)


def test_unborn_particles_add_nothing(ctx) -> None:
    """A pool of only unborn particles (ages -1e-6 to -4 s) leaves every sum 0, the touched
    range empty and draws nothing (the HDR target keeps its clear: black, alpha 1)."""
    rng = np.random.default_rng(3)
    pos = rng.uniform(0.0, 1.0, (500, 3))
    state = pool(pos, -rng.uniform(1e-6, 4.0, 500))
    with hosted(ctx, config(probe_spec(state, voxel_settings(500), render=False))) as host:
        vox = probe(host)
        vox.splat()
        assert not vox.sums().any()
        lo, hi = vox.touched()
        vox.clear()
    assert any(a > b for a, b in zip(lo, hi, strict=True))
    with hosted(ctx, config(probe_spec(state, voxel_settings(500)))) as host:
        host.frame(0)
        hdr = read_hdr(host, alpha=True)
    assert not hdr[..., :3].any() and (hdr[..., 3] == 1.0).all()     # the clear, untouched


def test_non_finite_and_far_particles_add_nothing(ctx) -> None:
    """NaN and Inf positions or ages, and particles far outside the grid (1e30 m), add
    nothing; one ordinary particle beside them still adds exactly one unit."""
    bad = [(np.nan, 0.5, 0.5), (0.5, np.inf, 0.5), (-np.inf, 0.5, 0.5), (1e30, 0.5, 0.5),
           (0.5, -1e30, 0.5), (5.0, 0.5, 0.5), (0.5, 0.5, 0.5)]
    ages = [0.0] * 6 + [1.0]
    state = pool(bad, ages)
    state["pos_age"][5, 3] = np.nan          # also a NaN age
    with hosted(ctx, config(probe_spec(state, voxel_settings(len(bad)), render=False))) as host:
        vox = probe(host)
        vox.splat()
        sums = vox.sums()
        vox.clear()
    assert int(sums.astype(np.int64).sum()) == vox.unit
    assert np.count_nonzero(sums.sum(-1)) == 8


def test_emitter_colours_share_channels_and_mix_by_mass(ctx) -> None:
    """Four emitters, two of them the same colour: three colour channels (the distinct
    colours) plus the smoke's. Particles of each at one voxel centre, at birth (s = 0): the
    resolved colour there (sigma * colour / sigma) is the mean of their colours, sigma is 4
    particles' worth; a fifth particle of emitter 0 at the end of its life (s = 1) adds the
    smoke colour."""
    colors = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 0.5))
    centre = (0.5625, 0.5625, 0.5625)          # voxel (4, 4, 4)'s centre
    state = pool([centre] * 5, [0.0, 0.0, 0.0, 0.0, 4.0])
    first = (0, 2, 3, 4)                       # particles 0, 1 -> emitter 0; 2, 3, 4 -> 1, 2, 3
    order = [0, 4, 1, 2, 3]                    # the dying one belongs to emitter 0
    state = state[order]
    s = voxel_settings(5, colors=colors)
    with hosted(ctx, config(probe_spec(state, s, render=False, first=first))) as host:
        vox = probe(host)
        vox.splat()
        sums = vox.sums()
        vox.resolve()
        volume = vox.volume_array()
    assert vox.channel_colors == [colors[0], colors[1], colors[3], SMOKE]
    assert vox.emitter_channel == (0, 1, 0, 2)
    assert sums.shape[-1] == 4
    u = vox.unit
    assert sums[4, 4, 4].tolist() == [2 * u, u, u, u]   # red x2 (emitters 0, 2), green, blue, smoke
    assert np.count_nonzero(sums.sum(-1)) == 1
    sigma = volume[4, 4, 4, 3]
    assert sigma == pytest.approx(5 * vox.sigma_per_particle, rel=1e-6)
    want = (2 * np.array(colors[0]) + colors[1] + colors[3] + SMOKE) / 5
    assert volume[4, 4, 4, :3] / sigma == pytest.approx(want, rel=1e-6, abs=1e-7)


# ---------------------------------------------------------------------------------------------
# 2. the march


GREY = 0.5                              # sRGB background of the march tests
GREY_LINEAR = float(np.float16(GREY ** 2.2))   # as cleared into the RGBA16F target
OUTSIDE = {"position": [3.9, 1.4, 2.2], "target": [2.6, 0.5, 0.4], "fov": 50.0,
           "near": 0.05, "far": 50.0}


def uniform_block(ctx, camera: dict[str, Any], occluders: list[dict[str, Any]] | None = None,
                  cells: tuple[int, int, int] = (12, 10, 8), scale: float = 1.0
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """A grid of ``cells`` over [0, 1.2] x [0, 1] x [0, 0.8] x ``scale`` with one particle
    (age 0: the emitter colour) at every voxel centre, i.e. uniform sigma = density / voxel
    volume = 2 / scale (1/m); the pool's origin is world (2, 0, 0) x scale, the camera's
    position, target and clip distances are scaled alike. Rendered over the grey background
    (behind the box, or a black occluder). Returns (hdr rgb (h*w, 3), the float64 length of
    every pixel's ray inside the box, up to the occluder's surface, the radiance behind it
    (grey, or 0 where the depth buffer holds a surface), sigma)."""
    lo, hi = (0.0, 0.0, 0.0), tuple(scale * v for v in (1.2, 1.0, 0.8))
    origin = (2.0 * scale, 0.0, 0.0)
    voxel = float(np.prod(np.asarray(hi) / cells))
    state = pool(lattice(cells, lo, hi))
    s = voxel_settings(len(state), cells=cells, lo=lo, hi=hi, density=2.0 / scale * voxel,
                       emission=1.5)
    cam = {**camera, **{k: [scale * v for v in camera[k]] for k in ("position", "target")},
           "near": scale * camera["near"], "far": scale * camera["far"]}
    cfg = config(probe_spec(state, s, origin), cam, occluders, background=GREY)
    with hosted(ctx, cfg) as host:
        host.frame(0)
        hdr = read_hdr(host).reshape(-1, 3)                # row 0 = the bottom row
        cam = host.camera_at(host.clock.time(0))
        dirs, forward = pixel_rays(host, cam)
        depth = host.targets.read_depth()[::-1].astype(np.float64).ravel()
        surface = depth != host.depth.clear
        view = host.depth.distance(depth, cam.near, cam.far)
        s_occ = np.where(surface, view / np.maximum(dirs @ forward, 1e-6), np.inf)
        sigma = probe(host).sigma_per_particle
    eye = np.asarray(cam.position, dtype=np.float64)
    length = box_lengths(eye, dirs, np.asarray(origin) + lo, np.asarray(origin) + hi, s_occ)
    return hdr, length, np.where(surface, 0.0, GREY_LINEAR), sigma


def check_closed_form(hdr: np.ndarray, length: np.ndarray, behind: np.ndarray, sigma: float
                      ) -> tuple[float, int]:
    """Every pixel is L + behind T: L = 1.5 COLOR (1 - e^(-sigma l)), T = e^(-sigma l) (exact
    for any step: the density is constant along the ray); returns (the largest err / tol, the
    pixels the box covers)."""
    trans = np.exp(-sigma * length)
    want = 1.5 * np.asarray(COLOR)[None, :] * (1.0 - trans)[:, None] + (behind * trans)[:, None]
    assert np.isfinite(hdr).all()
    ratio = np.abs(hdr - want) / (REL * np.abs(want) + ABS)
    return float(ratio.max()), int((length > 0).sum())


def test_uniform_block_matches_the_closed_form(ctx) -> None:
    """From outside, over a grey background: every pixel is c (1 - e^(-sigma l)) + grey
    e^(-sigma l), l = the ray's float64 length through the block, c = voxel_emission x colour,
    within float16 rounding. sigma l reaches 2.3 (density 2e-3 / (0.1 m)^3 = 2 /m over up to
    1.17 m). (Measured: err/tol 0.68 over 2803 covered pixels.)"""
    hdr, length, behind, sigma = uniform_block(ctx, OUTSIDE)
    ratio, covered = check_closed_form(hdr, length, behind, sigma)
    print(f"sigma {sigma:.3f} /m, l max {length.max():.3f} m, {covered} px, err/tol {ratio:.3f}")
    assert sigma == pytest.approx(2.0)
    assert covered > 2500 and sigma * length.max() > 2.0
    assert ratio <= 1.0


def test_camera_inside_the_volume(ctx) -> None:
    """The camera inside the block: every pixel is covered (the box's back faces), finite,
    and matches the closed form with l = the distance to the exit; no GL error (the
    fixture). (Measured: err/tol 0.50 over all 14400 pixels.)"""
    camera = {"position": [2.5, 0.45, 0.35], "target": [3.0, 0.6, 0.6], "fov": 60.0,
              "near": 0.05, "far": 50.0}
    hdr, length, behind, sigma = uniform_block(ctx, camera)
    ratio, covered = check_closed_form(hdr, length, behind, sigma)
    print(f"inside: {covered} px, err/tol {ratio:.3f}")
    assert covered == SIZE[0] * SIZE[1]
    assert ratio <= 1.0


def test_an_occluder_inside_the_volume_cuts_the_march(ctx) -> None:
    """A black ball (occluders pass) inside the block: where it shows, the march stops at its
    surface (l from the depth buffer) and nothing shines through (pixel = L); elsewhere it
    runs to the box's far side (L + grey T). (Measured: err/tol 0.68, 332 pixels cut.)"""
    ball = [{"shape": "sphere", "center": [2.6, 0.5, 0.4], "radius": 0.25,
             "color": [0.0, 0.0, 0.0]}]
    _, l_open, _, sigma = uniform_block(ctx, OUTSIDE)
    hdr, length, behind, _ = uniform_block(ctx, OUTSIDE, ball)
    ratio, _ = check_closed_form(hdr, length, behind, sigma)
    cut = int((length < l_open - 0.05).sum())
    print(f"cut pixels {cut}, err/tol {ratio:.3f}")
    assert cut > 300
    assert ratio <= 1.0


def test_skipping_empty_bricks_changes_no_pixel(ctx) -> None:
    """Three small seeded clusters in a 32^3 grid (most bricks empty, the camera looking
    across them and from inside the grid): the march that skips unmarked bricks renders the
    same bits as the one with every brick marked, and the clusters are on screen."""
    rng = np.random.default_rng(5)
    centres = np.array([(0.2, 0.3, 0.4), (0.7, 0.6, 0.5), (0.45, 0.8, 0.25)])
    pos = (centres[rng.integers(0, 3, 3000)] + rng.normal(0.0, 0.04, (3000, 3)))
    state = pool(pos, rng.uniform(0.0, 4.0, 3000))
    s = voxel_settings(3000, cells=(32, 32, 32), density=2e-5)
    cameras = [None, {"position": [0.5, 0.5, 0.95], "target": [0.45, 0.5, 0.0], "fov": 70.0,
                      "near": 0.01, "far": 10.0}]
    for camera in cameras:
        images = []
        for full in (False, True):
            with hosted(ctx, config(probe_spec(state, s, full=full), camera)) as host:
                host.frame(0)
                images.append(read_hdr(host, alpha=True))
                if not full:
                    marked = float(np.frombuffer(probe(host).bricks.read(), np.uint8).mean())
        lit = int((images[0][..., :3].max(-1) > 1e-3).sum())
        print(f"camera {camera and camera['position']}: {lit} lit px, bricks marked {marked:.2f}")
        assert lit > 200 and marked < 0.5
        assert (images[0] == images[1]).all()


def test_the_same_frame_twice_is_bit_identical(ctx) -> None:
    """Integer atomics: the volume and the image do not depend on the order the particles
    were added in (two hosts, a shuffled pool)."""
    rng = np.random.default_rng(11)
    pos = rng.normal((0.5, 0.5, 0.5), 0.15, (5000, 3))
    ages = rng.uniform(0.0, 4.0, 5000)
    order = rng.permutation(5000)
    images, volumes = [], []
    for perm in (np.arange(5000), order):
        state = pool(pos[perm], ages[perm])
        with hosted(ctx, config(probe_spec(state, voxel_settings(5000, cells=(24, 24, 24))))
                    ) as host:
            host.frame(0)
            images.append(read_hdr(host, alpha=True))
            vox = probe(host)
            vox.splat()
            vox.resolve()
            volumes.append(vox.volume_array())
    assert images[0].max() > 0.01
    assert (images[0] == images[1]).all()
    assert (volumes[0] == volumes[1]).all()


# ---------------------------------------------------------------------------------------------
# 3. the particles pass: only the chosen path is built


def particles_registered() -> bool:
    from noisefx.scene.registry import active_specs

    return any(s.name == "particles" for s in active_specs())


@pytest.mark.parametrize("render", ["voxels", "sprites"])
def test_only_the_chosen_render_path_is_built(ctx, render: str) -> None:
    """The particles scene with render = "voxels" builds the splat, resolve and march
    programs and the voxel objects but no sprite program or sprite vertex arrays; with
    "sprites" none of the voxel objects."""
    if not particles_registered():
        pytest.fail("the particles pass is not registered (app/scene/registry.py)")
    from noisefx.scene.loader import load_scene
    from noisefx.scene.overrides import apply_sets

    cfg = apply_sets(load_scene("particles"),
                     [f'particles.render="{render}"', "particles.count=2000",
                      "render.size=[64,36]"])
    with hosted(ctx, cfg) as host:
        host.frame(1)
        names = [b.name for b in host.built() if b.owner == "particles"]
        img = host.read_rgb()
    voxel = [n for n in names if "voxel" in n]
    sprite = [n for n in names if "sprite" in n]
    print(render, names)
    assert np.isfinite(img).all()
    if render == "voxels":
        assert {"particles/voxel_splat.comp", "particles/voxel_march.vert+"
                "particles/voxel_march.frag"} <= set(names)
        assert sprite == []
    else:
        assert voxel == []
        assert sprite


def test_render_path_stays_float_at_a_far_origin(ctx) -> None:
    """The grid 1e5 m from the world origin (the pool's origin there, the camera beside it):
    the same image as at the origin within float16 rounding (offsets in float64 on the CPU;
    measured: the same bits)."""
    cells, lo, hi = (12, 10, 8), (0.0, 0.0, 0.0), (1.2, 1.0, 0.8)
    state = pool(lattice(cells, lo, hi))
    images = []
    for shift in (0.0, 1e5):
        origin = (2.0 + shift, 0.0, shift)
        camera = {"position": [3.9 + shift, 1.4, 2.2 + shift],
                  "target": [2.6 + shift, 0.5, 0.4 + shift], "fov": 50.0, "near": 0.05,
                  "far": 50.0}
        s = voxel_settings(len(state), cells=cells, lo=lo, hi=hi, density=2e-3)
        with hosted(ctx, config(probe_spec(state, s, origin), camera)) as host:
            host.frame(0)
            images.append(read_hdr(host, alpha=True))
    diff = np.abs(images[0] - images[1])
    print(f"far origin: max |diff| {diff.max():.2e}")
    assert images[0].max() > 0.1
    assert (diff <= 4e-3 * np.abs(images[0]) + 1e-3).all()


@pytest.mark.parametrize(("scale", "cells"), [(1000.0, (3, 4, 2)), (0.01, (96, 80, 64))])
def test_extreme_scales_match_the_closed_form(ctx, scale: float, cells) -> None:
    """Stiff scales: the uniform block 1.2 km across in 3 x 4 x 2 voxels of 400 x 250 x 400 m
    (one march step per 250 m, sigma 2e-3 /m) and 1.2 cm across in 96 x 80 x 64 voxels of
    125 um (491520 particles; sigma 200 /m) match the closed form as at 1 m, both from
    outside. (Measured: err/tol 0.68 and 0.70.)"""
    hdr, length, behind, sigma = uniform_block(ctx, OUTSIDE, cells=cells, scale=scale)
    ratio, covered = check_closed_form(hdr, length, behind, sigma)
    print(f"scale {scale}: sigma {sigma:.3g} /m, {covered} px, err/tol {ratio:.3f}")
    assert sigma == pytest.approx(2.0 / scale)
    assert covered > 2500
    assert ratio <= 1.0
