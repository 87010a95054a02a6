"""Integer twins of the three lattice-hash back-ends in ``glsl/lib/noise/hash.glsl``.

All functions take int64 lattice coordinates of shape (N, dim) and return int64 hashes (N,):

1. permutation texture (the paper's hash): ``h2 = T(X, Y)``, ``h3 = P[(T(X, Y) + Z) & 255]``,
   ``h4 = T((T(X, Y) + Z) & 255, W)`` with ``T(x, y) = P[(P[x] + y) & 255]`` and ``P`` the seeded
   permutation (:mod:`noisefx.noise.permutation`); lattice ints wrapped with ``& 255``; period 256.
2. permutation polynomial ``permute(x) = (34 x + 10) x mod 289`` (a permutation of Z/289: it is
   10 x mod 17 and its derivative 68 x + 10 is never 0 mod 17), nested like Perlin's
   ``p[p[p[X] + Y] + Z]`` on lattice ints wrapped mod 289 first. The seed adds the base-289 digits
   ``s_k = (seed // 289**k) % 289`` at nesting level k, which translates the lattice: a seed picks
   another window of one 289-periodic field (different values, same statistics). Result in [0, 289).
3. pcg3d / pcg4d (Jarzynski & Olano 2020, JCGT 9(3)) on the lattice ints as uint32 (negatives wrap
   mod 2**32); the seed enters as ``key = seed * 0x9E3779B9 mod 2**32``:
   ``h2 = pcg3d(X, Y, key).x``, ``h3 = pcg3d(X, Y, Z ^ key).x``,
   ``h4 = pcg4d(X, Y, Z, W ^ key).x``; 32-bit result, no period.

Gradient tables (float64 copies of the float32 GLSL constants, so GPU and twin use identical
vectors): :data:`GRAD2` 16 unit vectors at angles k*pi/8; :data:`GRAD3` Ken Perlin's 2002
``grad(h & 15)`` selection (12 cube edges + (1,1,0), (0,-1,1), (-1,1,0), (0,-1,-1) for h = 12..15,
as his reference code computes it); :data:`GRAD4` the 32 edges of the 4-cube (one 0, three +-1),
ordered by the zero's axis, then sign bits (bit j set = j-th non-zero component negative).
Back-end 2 indexes them with ``h & 15`` / ``h & 31`` over [0, 289): index 0 is picked 19/289
(resp. 10/289) of the time instead of 18/289 (9/289), a 5.6 % (11 %) excess on one direction.
"""

from __future__ import annotations

import numpy as np

from noisefx.noise.permutation import perm_texture_data

# the back-end every twin, sampler and effect uses unless told otherwise (why:
# app/noise/params.py); the GPU side gets it through NoiseBindings.defines
DEFAULT_HASH = 3

BACKENDS = (1, 2, 3)
PERIOD = {1: 256, 2: 289, 3: None}   # per lattice axis; None = 2**32 (no useful period)
SEED_KEY = 0x9E3779B9   # back-end 3: golden-ratio multiplier, odd so seed -> key is 1:1


def _grad2_table() -> np.ndarray:
    angle = np.arange(16) * (np.pi / 8.0)
    table = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    table[np.abs(table) < 1e-12] = 0.0
    return table.astype(np.float32).astype(np.float64)


def _grad3_table() -> np.ndarray:
    # Perlin 2002: u = h < 8 ? x : y; v = h < 4 ? y : (h == 12 || h == 14 ? x : z);
    # grad = (h & 1 ? -u : u) + (h & 2 ? -v : v), written out as vectors.
    table = np.zeros((16, 3))
    for h in range(16):
        u = 0 if h < 8 else 1
        v = 1 if h < 4 else (0 if h in (12, 14) else 2)
        table[h, u] += -1.0 if h & 1 else 1.0
        table[h, v] += -1.0 if h & 2 else 1.0
    return table


def _grad4_table() -> np.ndarray:
    rows = []
    for zero in range(4):
        others = [a for a in range(4) if a != zero]
        for bits in range(8):
            g = np.zeros(4)
            for j, axis in enumerate(others):
                g[axis] = -1.0 if bits >> j & 1 else 1.0
            rows.append(g)
    return np.array(rows)


GRAD2: np.ndarray = _grad2_table()
GRAD3: np.ndarray = _grad3_table()
GRAD4: np.ndarray = _grad4_table()
for _t in (GRAD2, GRAD3, GRAD4):
    _t.setflags(write=False)


def _coords(c: np.ndarray, dim: int) -> np.ndarray:
    c = np.asarray(c, dtype=np.int64)
    if c.ndim != 2 or c.shape[1] != dim:
        raise ValueError(f"lattice coordinates must have shape (N, {dim}), got {c.shape}")
    return c


def _backend(backend: int) -> int:
    if backend not in BACKENDS:
        raise ValueError(f"hash back-end must be one of {BACKENDS}, got {backend!r}")
    return int(backend)


# -- back-end 1: permutation texture -----------------------------------------------------------

def _perm_t(tex: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return tex[y & 255, x & 255].astype(np.int64)


# -- back-end 2: permutation polynomial mod 289 ------------------------------------------------

def permute289(x: np.ndarray) -> np.ndarray:
    """``(34 x + 10) x mod 289`` for non-negative ints (exact in int64)."""
    x = np.asarray(x, dtype=np.int64)
    return ((34 * x + 10) * x) % 289


def _digits289(seed: int) -> list[int]:
    return [(int(seed) // 289**k) % 289 for k in range(4)]


def _poly_chain(c: np.ndarray, seed: int) -> np.ndarray:
    s = _digits289(seed)
    h = np.zeros(len(c), dtype=np.int64)
    for k in range(c.shape[1]):
        h = permute289(h + s[k] + c[:, k] % 289)   # Python % is floored: negatives wrap right
    return h


# -- back-end 3: pcg3d / pcg4d ------------------------------------------------------------------

def pcg3d(v: np.ndarray) -> np.ndarray:
    """pcg3d on uint32 rows (N, 3) -> uint32 (N, 3) (Jarzynski & Olano 2020)."""
    v = np.array(v, dtype=np.uint32)
    v = v * np.uint32(1664525) + np.uint32(1013904223)
    x, y, z = v[:, 0], v[:, 1], v[:, 2]
    x += y * z
    y += z * x
    z += x * y
    v ^= v >> np.uint32(16)
    x += y * z
    y += z * x
    z += x * y
    return v


def pcg4d(v: np.ndarray) -> np.ndarray:
    """pcg4d on uint32 rows (N, 4) -> uint32 (N, 4) (Jarzynski & Olano 2020)."""
    v = np.array(v, dtype=np.uint32)
    v = v * np.uint32(1664525) + np.uint32(1013904223)
    x, y, z, w = v[:, 0], v[:, 1], v[:, 2], v[:, 3]
    x += y * w
    y += z * x
    z += x * y
    w += y * z
    v ^= v >> np.uint32(16)
    x += y * w
    y += z * x
    z += x * y
    w += y * z
    return v


def _u32(c: np.ndarray) -> np.ndarray:
    return (c & 0xFFFFFFFF).astype(np.uint32)


def _key(seed: int) -> np.uint32:
    return np.uint32((int(seed) * SEED_KEY) & 0xFFFFFFFF)


# -- public hashes ------------------------------------------------------------------------------

def hash2(c: np.ndarray, seed: int = 0, backend: int = 1) -> np.ndarray:
    """``noise_hash2`` of int lattice points (N, 2) -> int64 (N,)."""
    c, backend = _coords(c, 2), _backend(backend)
    if backend == 1:
        return _perm_t(perm_texture_data(seed), c[:, 0], c[:, 1])
    if backend == 2:
        return _poly_chain(c, seed)
    v = np.empty((len(c), 3), dtype=np.uint32)
    v[:, :2], v[:, 2] = _u32(c), _key(seed)
    return pcg3d(v)[:, 0].astype(np.int64)


def hash3(c: np.ndarray, seed: int = 0, backend: int = 1) -> np.ndarray:
    """``noise_hash3`` of int lattice points (N, 3) -> int64 (N,)."""
    c, backend = _coords(c, 3), _backend(backend)
    if backend == 1:
        tex = perm_texture_data(seed)
        t = _perm_t(tex, c[:, 0], c[:, 1])
        return tex[256, (t + c[:, 2]) & 255].astype(np.int64)
    if backend == 2:
        return _poly_chain(c, seed)
    v = _u32(c)
    v[:, 2] ^= _key(seed)
    return pcg3d(v)[:, 0].astype(np.int64)


def hash4(c: np.ndarray, seed: int = 0, backend: int = 1) -> np.ndarray:
    """``noise_hash4`` of int lattice points (N, 4) -> int64 (N,)."""
    c, backend = _coords(c, 4), _backend(backend)
    if backend == 1:
        tex = perm_texture_data(seed)
        t = _perm_t(tex, c[:, 0], c[:, 1])
        return _perm_t(tex, t + c[:, 2], c[:, 3])
    if backend == 2:
        return _poly_chain(c, seed)
    v = _u32(c)
    v[:, 3] ^= _key(seed)
    return pcg4d(v)[:, 0].astype(np.int64)


def grad2(h: np.ndarray) -> np.ndarray:
    """``noise_grad2``: :data:`GRAD2` ``[h & 15]`` -> float64 (N, 2)."""
    return GRAD2[np.asarray(h, dtype=np.int64) & 15]


def grad3(h: np.ndarray) -> np.ndarray:
    """``noise_grad3``: :data:`GRAD3` ``[h & 15]`` -> float64 (N, 3)."""
    return GRAD3[np.asarray(h, dtype=np.int64) & 15]


def grad4(h: np.ndarray) -> np.ndarray:
    """``noise_grad4``: :data:`GRAD4` ``[h & 31]`` -> float64 (N, 4)."""
    return GRAD4[np.asarray(h, dtype=np.int64) & 31]


def gradient_block_bytes() -> bytes:
    """The ``NoiseGradients`` uniform block (std140): ``vec4 u_noise_grad3[16]`` (w = 0) then
    ``vec4 u_noise_grad4[32]``, 768 bytes of float32."""
    block = np.zeros((48, 4), dtype=np.float32)
    block[:16, :3] = GRAD3
    block[16:] = GRAD4
    return block.tobytes()
