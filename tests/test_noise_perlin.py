"""Perlin gradient noise (classic 1985, improved 2002, periodic 2D/3D): twin, GPU and reference.

Tolerances and why:
* twin vs ``perlin2002_java`` <= 1e-12: the same float64 operations, so only a different order
  of a few roundings could differ (~1e-16 on O(1) values); measured 0.
* GPU vs twin (and vs the Java reference) <= 2e-5: the GPU evaluates in float32; the points are
  made float32-exact first, so the lattice cell and fraction ``p - floor(p)`` are exact on both
  sides and what remains is float32 rounding in fade, dot and blends - a few dozen ulp(1) = 6e-8
  (measured 2e-7 .. 1.8e-6). Without the float32 input cast, the input rounding alone would cost
  up to L * |x| * 2^-24 = 3.75 * 1000 * 6e-8 = 2.2e-4 at |x| = 1000.
* Lipschitz: ``|n(x + h) - n(x)| <= L ||h||_1`` with L from ``ref_perlin`` (derived there,
  recomputed below); float64 twin exact (mean value theorem, + 1e-12 rounding slack), GPU
  + 2 * 2e-5 (two float32 evaluations).
"""

from __future__ import annotations

import itertools

import numpy as np
import perlin2002_java as java
import pytest

from noisefx.noise import params as noise_params
from noisefx.noise import ref_hash, ref_perlin
from tests.numbers import f32

GPU_TOL = 2e-5
TWIN_JAVA_TOL = 1e-12
BACKENDS = (1, 2, 3)
FUNCS = ("perlin3_improved", "perlin3_classic", "perlin3_periodic", "perlin2_periodic")
DIM = {"perlin3_improved": 3, "perlin3_classic": 3, "perlin3_periodic": 3, "perlin2_periodic": 2}
BOUND = {"perlin3_improved": ref_perlin.IMPROVED3_BOUND,
         "perlin3_classic": ref_perlin.CLASSIC3_BOUND,
         "perlin3_periodic": ref_perlin.IMPROVED3_BOUND,
         "perlin2_periodic": ref_perlin.PERLIN2_BOUND}
LIPSCHITZ = {"perlin3_improved": ref_perlin.IMPROVED3_LIPSCHITZ,
             "perlin3_classic": ref_perlin.CLASSIC3_LIPSCHITZ,
             "perlin3_periodic": ref_perlin.IMPROVED3_LIPSCHITZ,
             "perlin2_periodic": ref_perlin.PERLIN2_LIPSCHITZ}
PERIOD = (5, 7, 3)

def twin(name: str, points: np.ndarray, **kw: object) -> np.ndarray:
    return getattr(ref_perlin, name)(points, **kw)


def extra(name: str) -> dict[str, object]:
    return {"period": PERIOD} if "periodic" in name else {}


def random_points(n: int, dim: int, scale: float, seed: int = 1234) -> np.ndarray:
    return f32(np.random.default_rng(seed).uniform(-scale, scale, (n, dim)))


# -- the bound / Lipschitz derivation (independent of the twin's code) ---------------------------

def _fade_pair(quintic: bool):
    if quintic:
        return (lambda t: t**3 * (t * (6 * t - 15) + 10)), (lambda t: 30 * t**2 * (t - 1) ** 2)
    return (lambda t: t * t * (3 - 2 * t)), (lambda t: 6 * t * (1 - t))


def corner_terms(x: np.ndarray, quintic: bool) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Per cube corner: offset d, weight w and d/dx of w at cell positions x (N, dim)."""
    fade, dfade = _fade_pair(quintic)
    f, df = fade(x), dfade(x)
    out = []
    for c in itertools.product((0, 1), repeat=x.shape[1]):
        c = np.array(c)
        parts = np.where(c == 1, f, 1 - f)
        w = parts.prod(axis=1)
        dw = np.where(c[0] == 1, df[:, 0], -df[:, 0]) * parts[:, 1:].prod(axis=1)
        out.append((x - c, w, dw))
    return out


def value_sup_terms(x: np.ndarray, quintic: bool, grads: np.ndarray | None = None,
                    length: float = 1.0) -> np.ndarray:
    """sum_i w_i max_g g.d_i (grads given) or sum_i w_i |g| |d_i| (any direction)."""
    total = np.zeros(len(x))
    for d, w, _ in corner_terms(x, quintic):
        if grads is not None:
            best = (d @ grads.T).max(axis=1)
        else:
            best = length * np.linalg.norm(d, axis=1)
        total += w * best
    return total


def dx_sup_terms(x: np.ndarray, quintic: bool, grads: np.ndarray | None = None,
                 length: float = 1.0) -> np.ndarray:
    """sum_i max_g |g.c_i|, c_i = dw_i/dx d_i + w_i e_x: the sup of |dn/dx| at x."""
    total = np.zeros(len(x))
    for d, w, dw in corner_terms(x, quintic):
        c = dw[:, None] * d
        c[:, 0] += w
        if grads is not None:
            total += np.abs(c @ grads.T).max(axis=1)
        else:
            total += length * np.linalg.norm(c, axis=1)
    return total


def cell_sup(fun, dim: int, grid: int = 40, rounds: int = 120) -> float:
    """max of fun over [0, 1]^dim: a grid, then a shrinking random local search (seeded)."""
    rng = np.random.default_rng(7)
    axis = np.linspace(0.0, 1.0, grid + 1)
    pts = np.stack(np.meshgrid(*[axis] * dim, indexing="ij"), -1).reshape(-1, dim)
    vals = fun(pts)
    best_v, best = vals.max(), pts[vals.argmax()]
    step = 1.0 / grid
    for _ in range(rounds):
        cand = np.clip(best + rng.normal(0.0, step, (2000, dim)), 0.0, 1.0)
        v = fun(cand)
        if v.max() > best_v:
            best_v, best = v.max(), cand[v.argmax()]
        else:
            step *= 0.7
    return float(best_v)


def test_stated_bounds_and_lipschitz_constants_are_the_sup_for_the_gradient_sets() -> None:
    # Tolerance 1e-6 relative: the local search converges to ~1e-10; the constants carry 1e-8.
    g3, g2 = ref_hash.GRAD3, ref_hash.GRAD2
    cases = [
        (ref_perlin.IMPROVED3_BOUND, lambda x: value_sup_terms(x, True, g3), 3),
        (ref_perlin.CLASSIC3_BOUND, lambda x: value_sup_terms(x, False, g3), 3),
        (ref_perlin.PERLIN2_BOUND, lambda x: value_sup_terms(x, True, g2), 2),
        (ref_perlin.IMPROVED3_LIPSCHITZ, lambda x: dx_sup_terms(x, True, g3), 3),
        (ref_perlin.CLASSIC3_LIPSCHITZ, lambda x: dx_sup_terms(x, False, g3), 3),
        (ref_perlin.PERLIN2_LIPSCHITZ, lambda x: dx_sup_terms(x, True, g2), 2),
    ]
    for stated, fun, dim in cases:
        assert cell_sup(fun, dim) == pytest.approx(stated, rel=1e-6)
    # the closed forms: 2 * max fade' (quintic 30/16, cubic 6/4) at the cell centre
    assert ref_perlin.IMPROVED3_LIPSCHITZ == 2 * 30 / 16
    assert ref_perlin.CLASSIC3_LIPSCHITZ == 2 * 6 / 4


# -- Perlin's 2002 reference ---------------------------------------------------------------------

def reference_points() -> np.ndarray:
    """Random points with negatives, points at/near lattice planes and near the 256 wrap."""
    rng = np.random.default_rng(1234)
    pts = [rng.uniform(-600.0, 600.0, (3000, 3)), rng.uniform(-3.0, 3.0, (1000, 3)),
           rng.integers(-300, 300, (500, 3)) + rng.choice([0.0, 1e-9, 0.5, 1 - 1e-9], (500, 3)),
           rng.uniform(250.0, 262.0, (500, 3)) * rng.choice([-1.0, 1.0], (500, 3))]
    return np.vstack(pts)


def test_java_transcription_reproduces_published_values() -> None:
    # exact: these are the values his Java class prints (float64 arithmetic, same order)
    assert java.noise(3.14, 42, 7) == 0.13691995878400012
    assert java.noise(-4.20, 10, 6) == 0.14208000000000043
    assert sorted(java.p[:256]) == list(range(256))


def test_twin_reproduces_perlin_2002_reference_value_for_value() -> None:
    pts = reference_points()
    ours = ref_perlin.perlin3_improved(pts, seed=0, hash=1)
    ref = np.array([java.noise(*p) for p in pts])
    err = np.abs(ours - ref).max()
    print(f"twin vs Perlin 2002 reference: max abs error {err:.3g} over {len(pts)} points")
    assert err <= TWIN_JAVA_TOL


def test_gpu_reproduces_perlin_2002_reference(ctx, sampler) -> None:
    pts = f32(reference_points())
    gpu = sampler.evaluate("perlin3_improved", pts, seed=0, hash=1)
    ref = np.array([java.noise(*p) for p in pts])
    err = np.abs(gpu - ref).max()
    print(f"GPU vs Perlin 2002 reference: max abs error {err:.3g}")
    assert err <= GPU_TOL


def test_his_values_need_the_permutation_hash_and_every_claim_names_it() -> None:
    """Perlin's 2002 values come from his permutation table: hash back-end 1 with seed 0 (the
    test above). The default hash (3, pcg) gives another noise - same fade and gradients,
    other corners' gradients (measured max |difference| 1.26 over these points) - so every
    place that says perlin3_improved is his noise names back-end 1: the registry's doc (the
    noise table in docs/noise.md, ``noisefx noise --help``), the README, the GLSL header and
    the twin's docstring."""
    from pathlib import Path

    from noisefx.noise import registry

    assert ref_hash.DEFAULT_HASH == 3
    pts = reference_points()
    ref = np.array([java.noise(*p) for p in pts])
    assert np.abs(ref_perlin.perlin3_improved(pts, seed=0) - ref).max() > 0.5
    assert np.abs(ref_perlin.perlin3_improved(pts, seed=0, hash=1) - ref).max() <= TWIN_JAVA_TOL
    doc = registry.get("perlin3_improved").doc
    assert "hash back-end 1" in doc and "seed 0" in doc, doc
    root = Path(__file__).resolve().parents[1]
    claims = 0
    for path in ("README.md", "docs/noise.md", "docs/cli.md", "glsl/lib/noise/perlin3d.glsl",
                 "app/noise/ref_perlin.py", "app/noise/params.py"):
        text = " ".join((root / path).read_text().split())
        for sentence in text.split(". "):
            if "reference value" in sentence or "his values" in sentence:
                claims += 1
                assert any(k in sentence for k in ("back-end 1", "hash=1", "hash = 1")), (
                    path, sentence)
    assert claims >= 7


# -- GPU vs twin ---------------------------------------------------------------------------------

@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", FUNCS)
def test_gpu_matches_twin_1e5_points(ctx, sampler, name: str, backend: int) -> None:
    pts = random_points(100_000, DIM[name], 1000.0)
    gpu = sampler.evaluate(name, pts, hash=backend, **extra(name))
    ref = twin(name, pts, hash=backend, **extra(name))
    err = np.abs(gpu - ref).max()
    print(f"{name} hash {backend}: max abs error {err:.3g}")
    assert err <= GPU_TOL


# -- lattice points, bounds, continuity ----------------------------------------------------------

@pytest.mark.parametrize("backend", BACKENDS)
def test_exactly_zero_at_integer_lattice_points(ctx, sampler, backend: int) -> None:
    rng = np.random.default_rng(1234)
    for name in FUNCS:
        ints = rng.integers(-5000, 5000, (4096, DIM[name])).astype(np.float64)
        ints[:4] = [[0] * DIM[name], [-1] * DIM[name], [255] * DIM[name], [289] * DIM[name]]
        assert np.all(twin(name, ints, hash=backend, **extra(name)) == 0.0), name
        gpu = sampler.evaluate(name, ints, hash=backend, **extra(name))
        assert np.all(gpu == 0.0), name


def test_values_stay_within_the_stated_bounds(ctx, sampler) -> None:
    # The bounds are sups over gradient choices; sampled values stay inside (GPU + tolerance).
    for name in FUNCS:
        pts = random_points(200_000, DIM[name], 300.0, seed=99)
        values = twin(name, pts, **extra(name))
        gpu = sampler.evaluate(name, pts, **extra(name))
        print(f"{name}: max |n| {np.abs(values).max():.4f} (bound {BOUND[name]:.7f})")
        assert np.abs(values).max() <= BOUND[name]
        assert np.abs(gpu).max() <= BOUND[name] + GPU_TOL


def test_lipschitz_continuity_of_the_twin() -> None:
    rng = np.random.default_rng(1234)
    for name in FUNCS:
        dim = DIM[name]
        x = rng.uniform(-40.0, 40.0, (50_000, dim))
        h = rng.uniform(-1.0, 1.0, (50_000, dim)) * rng.choice([1e-4, 1e-2, 0.5], (50_000, 1))
        diff = np.abs(twin(name, x + h, **extra(name)) - twin(name, x, **extra(name)))
        bound = LIPSCHITZ[name] * np.abs(h).sum(axis=1)
        print(f"{name}: max |dn| / (L |h|_1) = {(diff / bound).max():.3f}")
        assert np.all(diff <= bound + 1e-12)


def test_no_jump_across_cell_faces_on_gpu(ctx, sampler) -> None:
    # Pairs straddling integer planes (negative ones too): floor/int mistakes would show as jumps.
    rng = np.random.default_rng(1234)
    h = 2.0**-10
    for name in FUNCS:
        dim = DIM[name]
        base = rng.uniform(-500.0, 500.0, (20_000, dim))
        axis = rng.integers(0, dim, 20_000)
        rows = np.arange(20_000)
        base[rows, axis] = np.round(base[rows, axis]) - h / 2
        step = np.zeros_like(base)
        step[rows, axis] = h
        a, b = f32(base), f32(base + step)
        ga = sampler.evaluate(name, a, **extra(name))
        gb = sampler.evaluate(name, b, **extra(name))
        bound = LIPSCHITZ[name] * np.abs(b - a).sum(axis=1) + 2 * GPU_TOL
        assert np.all(np.abs(gb - ga) <= bound), name


# -- periodic variants ---------------------------------------------------------------------------

def dyadic_points(n: int, dim: int, scale: int = 500) -> np.ndarray:
    """Multiples of 2^-12 with |x| < scale: x + period is exact in float32 and float64."""
    rng = np.random.default_rng(1234)
    return rng.integers(-scale * 4096, scale * 4096, (n, dim)) / 4096.0


@pytest.mark.parametrize("backend", BACKENDS)
def test_periodic_shift_by_the_period_is_exact_in_the_twin(backend: int) -> None:
    for name, dim in (("perlin2_periodic", 2), ("perlin3_periodic", 3)):
        pts = dyadic_points(20_000, dim)
        for period in ((1, 1, 1), (3, 5, 7), (16, 16, 16), (256, 1, 300)):
            per = np.array(period[:dim])
            base = twin(name, pts, hash=backend, period=period)
            for k in (1, -2, 7):
                assert np.array_equal(twin(name, pts + k * per, hash=backend, period=period), base)
            # one axis at a time, too
            for axis in range(dim):
                shifted = pts.copy()
                shifted[:, axis] += per[axis]
                assert np.array_equal(twin(name, shifted, hash=backend, period=period), base)


@pytest.mark.parametrize("backend", BACKENDS)
def test_periodic_tiles_join_seamlessly_on_gpu(ctx, sampler, backend: int) -> None:
    for name, dim in (("perlin2_periodic", 2), ("perlin3_periodic", 3)):
        for period in ((1, 1, 1), (3, 5, 7), (256, 1, 300)):
            per = np.array(period[:dim], dtype=np.float64)
            pts = dyadic_points(20_000, dim, scale=200)
            a = sampler.evaluate(name, pts, hash=backend, period=period)
            b = sampler.evaluate(name, pts + per, hash=backend, period=period)
            err = np.abs(a - b).max()
            assert err <= GPU_TOL, (name, period, err)
            # the tile's faces: x = 0 against x = period (and both sides of the seam)
            face = pts.copy()
            face[:, 0] = 0.0
            far = face.copy()
            far[:, 0] = per[0]
            fa = sampler.evaluate(name, face, hash=backend, period=period)
            fb = sampler.evaluate(name, far, hash=backend, period=period)
            assert np.abs(fa - fb).max() <= GPU_TOL
            h = 2.0**-12
            inside, outside = far.copy(), far.copy()
            inside[:, 0] -= h
            outside[:, 0] += h
            gi = sampler.evaluate(name, inside, hash=backend, period=period)
            go = sampler.evaluate(name, outside, hash=backend, period=period)
            lip = ref_perlin.PERLIN2_LIPSCHITZ if dim == 2 else ref_perlin.IMPROVED3_LIPSCHITZ
            assert np.abs(gi - go).max() <= lip * 2 * h + 2 * GPU_TOL


def test_periodic_equals_plain_noise_when_the_period_is_the_hash_period() -> None:
    pts = random_points(20_000, 3, 700.0)
    for backend, hp in ((1, 256), (2, 289)):
        plain = ref_perlin.perlin3_improved(pts, hash=backend)
        assert np.array_equal(ref_perlin.perlin3_periodic(pts, hash=backend, period=hp), plain)
    # a period <= 0 (an unset uniform) leaves an axis unwrapped
    for backend in BACKENDS:
        plain = ref_perlin.perlin3_improved(pts, hash=backend)
        assert np.array_equal(ref_perlin.perlin3_periodic(pts, hash=backend, period=0), plain)
    assert ref_perlin.DEFAULT_PERIOD == noise_params.DEFAULT_PERIOD


# -- determinism, seeds, back-ends ---------------------------------------------------------------

def test_gpu_is_deterministic_and_seeds_change_the_field(ctx, sampler) -> None:
    pts = random_points(50_000, 3, 200.0)
    for backend in BACKENDS:
        for name in FUNCS:
            p = pts[:, : DIM[name]]
            # a 64-cell period keeps >= 4096 distinct cells, so correlations are well resolved
            kw = {"period": 64} if "periodic" in name else {}
            a = sampler.evaluate(name, p, hash=backend, seed=0, **kw)
            assert np.array_equal(a, sampler.evaluate(name, p, hash=backend, seed=0, **kw))
            # back-end 2's seed translates the lattice by its base-289 digits (ref_hash), so
            # seed 1 is seed 0 moved by one cell (lag-1 correlation ~ -0.13 in 2D): use a seed
            # whose digits move it far away; back-ends 1 and 3 get seed 1 as well.
            for seed in (123_456_789,) if backend == 2 else (1, 123_456_789):
                b = sampler.evaluate(name, p, hash=backend, seed=seed, **kw)
                assert np.abs(b - twin(name, p, hash=backend, seed=seed, **kw)).max() <= GPU_TOL
                corr = np.corrcoef(a, b)[0, 1]
                # independent fields: |corr| ~ 1/sqrt(number of cells sampled) << 0.1
                assert abs(corr) < 0.1 and np.abs(a - b).mean() > 0.1, (name, backend, corr)


def test_backends_agree_statistically() -> None:
    # Same lattice and gradient set, different hashes: mean ~ 0 and equal spread. 1e5 points over
    # ~1e5 cells: sampling error of the std ~1 %, so 5 % separates real differences from noise.
    pts = random_points(100_000, 3, 1000.0, seed=5)
    for name in FUNCS:
        stats = []
        for backend in BACKENDS:
            kw = {"period": 64} if "periodic" in name else {}   # enough distinct cells
            v = twin(name, pts[:, : DIM[name]], hash=backend, **kw)
            stats.append((v.mean(), v.std()))
        print(name, [(f"{m:+.4f}", f"{sd:.4f}") for m, sd in stats])
        for mean, std in stats:
            assert abs(mean) < 0.01
            assert abs(std / stats[0][1] - 1.0) < 0.05


# -- extreme inputs ------------------------------------------------------------------------------

def extreme_points(dim: int) -> np.ndarray:
    rows = [(1e9, 0.3, 0.7), (-1e9, 0.25, -0.5), (3e9, 0.5, 0.5), (-3e9, -0.5, 0.125),
            (1e20, 0.1, 0.2), (-1e30, 1e30, 0.5), (2147483520.0, 0.5, 0.5),
            (-2147483648.0, 0.5, 0.5), (16777215.0, 16777216.0, -16777217.0),
            (0.0, 0.0, 0.0), (-1.0, -2.0, -3.0), (-1e-30, 1e-30, -0.0), (-0.5, -0.25, -1e-7)]
    return f32(np.array(rows)[:, :dim])


@pytest.mark.parametrize("backend", BACKENDS)
def test_extreme_inputs_huge_negative_lattice_and_period_one(ctx, sampler, backend: int) -> None:
    for name in FUNCS:
        pts = extreme_points(DIM[name])
        for kw in (extra(name), {"period": 1}) if "periodic" in name else (extra(name),):
            ref = twin(name, pts, hash=backend, **kw)
            gpu = sampler.evaluate(name, pts, hash=backend, **kw)
            assert np.all(np.isfinite(ref)) and np.all(np.isfinite(gpu))
            assert np.abs(gpu - ref).max() <= GPU_TOL, (name, kw)


def test_lattice_cell_wraps_like_glsl_int_conversion() -> None:
    pf = np.array([0.0, -1.0, 2.0**31 - 128, -(2.0**31), 2.0**31, 3e9, -3e9, 2.0**32, 1e20, -1e30])
    cell = ref_perlin.lattice_cell(pf)
    assert list(cell[:4]) == [0, -1, 2**31 - 128, -(2**31)]
    assert np.all((cell >= -(2**31)) & (cell < 2**31))
    # the same 32 bits as the exact integer mod 2^32 (what int(uint(mod(pf, 2^32))) gives)
    exact = [int(v) % 2**32 for v in pf]
    assert [int(c) % 2**32 for c in cell] == exact
