// hash.glsl - lattice hashes and gradient pickers shared by every noise function.
// Inputs: integer lattice coordinates (ivec2/3/4, any sign). Outputs: uint hash, unit-scale gradients.
// Range: back-end 1 -> [0, 256), back-end 2 -> [0, 289), back-end 3 -> full 32 bits.
// Constants: Perlin 2002 permutation/gradients (app/noise/permutation.py), 289 = 17^2 polynomial
// (webgl-noise), pcg3d/pcg4d (Jarzynski & Olano, JCGT 9(3), 2020). Twin: app/noise/ref_hash.py.
//
// Select the back-end with #define NOISE_HASH 1|2|3 (no default here: Python passes it,
// noisefx.noise.bindings.NoiseBindings.defines; its default is noisefx.noise.params.DEFAULT_HASH):
//   1  permutation texture u_noise_perm (256x257 R8UI, texelFetch only): row y < 256 holds
//      T(x,y) = P[(P[x]+y)&255], row 256 holds P. h2 = T(X,Y); h3 = P[(T(X,Y)+Z)&255];
//      h4 = T((T(X,Y)+Z)&255, W). Lattice ints wrap with & 255 (two's complement). Period 256.
//      Seed = which permutation was uploaded (CPU side). Gradients from the NoiseGradients block.
//   2  permute(x) = (34x + 10)x mod 289 in exact uint arithmetic, lattice ints wrapped mod 289 first,
//      nested as permute(permute(X + s0) + Y + s1)...; s_k = base-289 digits of u_noise_seed.
//   3  pcg3d/pcg4d of the lattice ints as uint; key = u_noise_seed * 0x9E3779B9u xor-ed into the
//      last coordinate (h2 uses it as the third input). No period below 2^32.
// Far origins (#define NOISE_ORIGIN): every hash adds the global ivec4 noise_cell_offset (set by
// the caller before evaluating: the integer lattice cell of a far-away origin, computed in
// float64 on the CPU by app/noise/origin.py); the noise functions then see only the small
// remainder, so no float32 coordinate is ever large. noise_hashN = lattice hash of c + offset.
// Several corners at once (same values as noise_hash3 of each): noise_hash3_corners (the 4
// simplex corners), noise_hash3_cube (the 8 cube corners); back-end 3 shares work between them.
// Standalone (#define NOISE_STANDALONE, what noisefx.noise.glsl exports): no uniform but back-end
// 1's texture - the seed is the constant NOISE_SEED (a uint literal, e.g. 7u), and back-end 1
// computes its gradients as back-ends 2 and 3 do (the NoiseGradients vectors, so the same values)
// instead of reading that block.
#ifndef NOISE_HASH_GLSL
#define NOISE_HASH_GLSL

#ifndef NOISE_HASH
#error "lib/noise/hash.glsl: NOISE_HASH comes from noisefx.noise.bindings.NoiseBindings.defines (or noisefx.noise.glsl_defines)"
#endif

// 16 unit directions at angles k*pi/8 (float32 roundings of cos/sin), all back-ends.
const vec2 NOISE_GRAD2[16] = vec2[16](
    vec2(1.0, 0.0), vec2(0.923879504, 0.382683426),
    vec2(0.707106769, 0.707106769), vec2(0.382683426, 0.923879504),
    vec2(0.0, 1.0), vec2(-0.382683426, 0.923879504),
    vec2(-0.707106769, 0.707106769), vec2(-0.923879504, 0.382683426),
    vec2(-1.0, 0.0), vec2(-0.923879504, -0.382683426),
    vec2(-0.707106769, -0.707106769), vec2(-0.382683426, -0.923879504),
    vec2(0.0, -1.0), vec2(0.382683426, -0.923879504),
    vec2(0.707106769, -0.707106769), vec2(0.923879504, -0.382683426));

// NOISE_GRAD2[h & 15], computed: the first-quadrant direction k = h & 3 turned by (h >> 2) & 3
// quarter turns (exact: quarter turns only swap and negate components). Faster than indexing.
vec2 noise_grad2(in uint h)
{
    uint k = h & 3u;
    vec2 d = k == 0u ? NOISE_GRAD2[0] : k == 1u ? NOISE_GRAD2[1] : k == 2u ? NOISE_GRAD2[2]
           : NOISE_GRAD2[3];
    uint q = (h >> 2u) & 3u;
    return q == 0u ? d : q == 1u ? vec2(-d.y, d.x) : q == 2u ? -d : vec2(d.y, -d.x);
}

#if NOISE_HASH == 1
// ---- back-end 1: permutation texture -----------------------------------------------------
uniform usampler2D u_noise_perm;
#ifndef NOISE_STANDALONE
layout(std140) uniform NoiseGradients {
    vec4 u_noise_grad3[16];   // Perlin 2002 grad(h & 15): 12 cube edges + 4 repeats (w = 0)
    vec4 u_noise_grad4[32];   // the 32 edges of the 4-cube
};
#endif

uint noise_perm_t(in int x, in int y) { return texelFetch(u_noise_perm, ivec2(x & 255, y & 255), 0).r; }

uint noise_lattice_hash2(in ivec2 c) { return noise_perm_t(c.x, c.y); }

uint noise_lattice_hash3(in ivec3 c)
{
    int t = int(noise_perm_t(c.x, c.y));
    return texelFetch(u_noise_perm, ivec2((t + c.z) & 255, 256), 0).r;
}

uint noise_lattice_hash4(in ivec4 c)
{
    int t = int(noise_perm_t(c.x, c.y));
    return noise_perm_t(t + c.z, c.w);
}

#ifndef NOISE_STANDALONE
vec3 noise_grad3(in uint h) { return u_noise_grad3[h & 15u].xyz; }
float noise_grad3_dot(in uint h, in vec3 x) { return dot(u_noise_grad3[h & 15u].xyz, x); }
vec4 noise_grad4(in uint h) { return u_noise_grad4[h & 31u]; }
#endif

#elif defined(NOISE_STANDALONE)
#ifndef NOISE_SEED
#error "lib/noise/hash.glsl: NOISE_STANDALONE needs NOISE_SEED (a uint literal, e.g. 7u)"
#endif
const uint u_noise_seed = NOISE_SEED;
#else
uniform uint u_noise_seed;
#endif

#if NOISE_HASH != 1 || defined(NOISE_STANDALONE)
// ---- back-ends 2, 3 (and a standalone 1): gradients computed, the NoiseGradients vectors ----
// The NoiseGradients vectors (twin tables GRAD3, GRAD4 in app/noise/ref_hash.py) computed
// instead of looked up: dynamic indexing of a const array is a memory gather per lane on CPU
// rasterizers (measured 1.2-1.4x slower there).
// grad3 is Ken Perlin's 2002 grad(): u = h < 8 ? x : y, v = h < 4 ? y : (h == 12|14 ? x : z).
vec3 noise_grad3(in uint h)
{
    h &= 15u;
    vec3 u = h < 8u ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
    vec3 v = h < 4u ? vec3(0.0, 1.0, 0.0)
           : ((h == 12u || h == 14u) ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 0.0, 1.0));
    return ((h & 1u) != 0u ? -u : u) + ((h & 2u) != 0u ? -v : v);
}
// dot(noise_grad3(h), x) without forming the vector: Perlin's grad() itself - pick two
// components, flip their signs with h's bits 0 and 1 (xor of the float sign bit). Same value
// as the dot (the zero component adds exactly 0); 1.1-1.3x faster simplex3 on llvmpipe.
float noise_grad3_dot(in uint h, in vec3 x)
{
    float u = (h & 8u) == 0u ? x.x : x.y;                                   // h & 15 < 8
    float v = (h & 12u) == 0u ? x.y : ((h & 13u) == 12u ? x.x : x.z);       // < 4; 12, 14
    u = uintBitsToFloat(floatBitsToUint(u) ^ (h << 31));                   // bit 0
    v = uintBitsToFloat(floatBitsToUint(v) ^ ((h << 30) & 0x80000000u));   // bit 1
    return u + v;
}

// grad4: the zero sits on axis (h >> 3) & 3, bit j of h negates the j-th non-zero component.
vec4 noise_grad4(in uint h)
{
    vec3 s = vec3(((h & 1u) != 0u) ? -1.0 : 1.0, ((h & 2u) != 0u) ? -1.0 : 1.0,
                  ((h & 4u) != 0u) ? -1.0 : 1.0);
    uint zero = (h >> 3u) & 3u;
    return zero == 0u ? vec4(0.0, s) : zero == 1u ? vec4(s.x, 0.0, s.yz)
         : zero == 2u ? vec4(s.xy, 0.0, s.z) : vec4(s, 0.0);
}
#endif

#if NOISE_HASH == 1
// (its hashes are above)
#elif NOISE_HASH == 2
// ---- back-end 2: permutation polynomial mod 289 ---------------------------------------------
// c mod 289 in [0, 289) for any int (GLSL's % is undefined for negative operands).
uint noise_mod289(in int c) { return c >= 0 ? uint(c) % 289u : 288u - uint(-(c + 1)) % 289u; }

// (34x + 10)x mod 289; x < 867 here, so (34x + 10)x < 2.6e7 is exact in uint.
uint noise_permute289(in uint x) { return ((34u * x + 10u) * x) % 289u; }

// base-289 digit k of the seed: the offset added at nesting level k
uint noise_seed289(in uint k)
{
    uint s = u_noise_seed;
    for (uint i = 0u; i < k; ++i) s /= 289u;
    return s % 289u;
}

uint noise_lattice_hash2(in ivec2 c)
{
    uint h = noise_permute289(noise_mod289(c.x) + noise_seed289(0u));
    return noise_permute289(h + noise_mod289(c.y) + noise_seed289(1u));
}

uint noise_lattice_hash3(in ivec3 c)
{
    return noise_permute289(noise_lattice_hash2(c.xy) + noise_mod289(c.z) + noise_seed289(2u));
}

uint noise_lattice_hash4(in ivec4 c)
{
    return noise_permute289(noise_lattice_hash3(c.xyz) + noise_mod289(c.w) + noise_seed289(3u));
}

#elif NOISE_HASH == 3
// ---- back-end 3: pcg3d / pcg4d ----------------------------------------------------------------
// pcg3d after its LCG step (split so corners sharing a coordinate share that step)
uvec3 noise_pcg3d_mix(in uvec3 v)
{
    v.x += v.y * v.z; v.y += v.z * v.x; v.z += v.x * v.y;
    v ^= v >> 16u;                           // fold high bits down
    v.x += v.y * v.z; v.y += v.z * v.x; v.z += v.x * v.y;
    return v;
}
uvec3 noise_pcg3d_lcg(in uvec3 v) { return v * 1664525u + 1013904223u; }   // per lane
uvec3 noise_pcg3d(in uvec3 v) { return noise_pcg3d_mix(noise_pcg3d_lcg(v)); }

uvec4 noise_pcg4d(in uvec4 v)
{
    v = v * 1664525u + 1013904223u;
    v.x += v.y * v.w; v.y += v.z * v.x; v.z += v.x * v.y; v.w += v.y * v.z;
    v ^= v >> 16u;
    v.x += v.y * v.w; v.y += v.z * v.x; v.z += v.x * v.y; v.w += v.y * v.z;
    return v;
}

uint noise_seed_key() { return u_noise_seed * 0x9E3779B9u; }

uint noise_lattice_hash2(in ivec2 c) { return noise_pcg3d(uvec3(uvec2(c), noise_seed_key())).x; }

// a 3D lattice point as pcg3d input: the seed key xor-ed into z
uvec3 noise_pcg3d_input(in ivec3 c) { return uvec3(c) ^ uvec3(0u, 0u, noise_seed_key()); }
uint noise_lattice_hash3(in ivec3 c) { return noise_pcg3d(noise_pcg3d_input(c)).x; }

uint noise_lattice_hash4(in ivec4 c)
{
    uvec4 v = uvec4(c);
    v.w ^= noise_seed_key();
    return noise_pcg4d(v).x;
}
// noise_lattice_hash3 of the simplex corners c, c + o1, c + o2, c + 1 (o1, o2 in {0, 1}^3):
// each axis takes only two values, so the LCG step runs 6 times instead of 12 (same hashes).
#define NOISE_HASH3_CORNERS_DEFINED
uvec3 noise_select(in uvec3 a, in uvec3 b, in bvec3 m)   // mix(a, b, m); GLSL 4.10 has none
{
    return uvec3(m.x ? b.x : a.x, m.y ? b.y : a.y, m.z ? b.z : a.z);
}
// noise_lattice_hash3 of the 8 cube corners (i0 or i1 per axis; i1 need not be i0 + 1 for
// periodic noise): lo = z0 layer (x0y0, x1y0, x0y1, x1y1), hi = the same at z1. LCG step 6x.
#define NOISE_HASH3_CUBE_DEFINED
void noise_lattice_hash3_cube(in ivec3 i0, in ivec3 i1, out uvec4 lo, out uvec4 hi)
{
    uvec3 a = noise_pcg3d_lcg(noise_pcg3d_input(i0));
    uvec3 b = noise_pcg3d_lcg(noise_pcg3d_input(i1));
    lo = uvec4(noise_pcg3d_mix(uvec3(a.x, a.y, a.z)).x, noise_pcg3d_mix(uvec3(b.x, a.y, a.z)).x,
               noise_pcg3d_mix(uvec3(a.x, b.y, a.z)).x, noise_pcg3d_mix(uvec3(b.x, b.y, a.z)).x);
    hi = uvec4(noise_pcg3d_mix(uvec3(a.x, a.y, b.z)).x, noise_pcg3d_mix(uvec3(b.x, a.y, b.z)).x,
               noise_pcg3d_mix(uvec3(a.x, b.y, b.z)).x, noise_pcg3d_mix(uvec3(b.x, b.y, b.z)).x);
}
uvec4 noise_lattice_hash3_corners(in ivec3 c, in bvec3 o1, in bvec3 o2)
{
    uvec3 l0 = noise_pcg3d_lcg(noise_pcg3d_input(c));
    uvec3 l1 = noise_pcg3d_lcg(noise_pcg3d_input(c + 1));
    return uvec4(noise_pcg3d_mix(l0).x, noise_pcg3d_mix(noise_select(l0, l1, o1)).x,
                 noise_pcg3d_mix(noise_select(l0, l1, o2)).x, noise_pcg3d_mix(l1).x);
}

#else
#error "NOISE_HASH must be 1, 2 or 3"
#endif

#ifndef NOISE_HASH3_CORNERS_DEFINED
// back-ends 1 and 2: the four corner hashes one by one
uvec4 noise_lattice_hash3_corners(in ivec3 c, in bvec3 o1, in bvec3 o2)
{
    return uvec4(noise_lattice_hash3(c), noise_lattice_hash3(c + ivec3(o1)),
                 noise_lattice_hash3(c + ivec3(o2)), noise_lattice_hash3(c + 1));
}
#endif
#ifndef NOISE_HASH3_CUBE_DEFINED
void noise_lattice_hash3_cube(in ivec3 i0, in ivec3 i1, out uvec4 lo, out uvec4 hi)
{
    lo = uvec4(noise_lattice_hash3(i0), noise_lattice_hash3(ivec3(i1.x, i0.y, i0.z)),
               noise_lattice_hash3(ivec3(i0.x, i1.y, i0.z)),
               noise_lattice_hash3(ivec3(i1.x, i1.y, i0.z)));
    hi = uvec4(noise_lattice_hash3(ivec3(i0.x, i0.y, i1.z)),
               noise_lattice_hash3(ivec3(i1.x, i0.y, i1.z)),
               noise_lattice_hash3(ivec3(i0.x, i1.y, i1.z)), noise_lattice_hash3(i1));
}
#endif
// the entry points every noise function calls
#ifdef NOISE_ORIGIN
ivec4 noise_cell_offset;   // no initializer: the caller sets it (sample.frag, fractal octaves)
uint noise_hash2(in ivec2 c) { return noise_lattice_hash2(c + noise_cell_offset.xy); }
uint noise_hash3(in ivec3 c) { return noise_lattice_hash3(c + noise_cell_offset.xyz); }
uint noise_hash4(in ivec4 c) { return noise_lattice_hash4(c + noise_cell_offset); }
uvec4 noise_hash3_corners(in ivec3 c, in bvec3 o1, in bvec3 o2)
{
    return noise_lattice_hash3_corners(c + noise_cell_offset.xyz, o1, o2);
}
void noise_hash3_cube(in ivec3 i0, in ivec3 i1, out uvec4 lo, out uvec4 hi)
{
    noise_lattice_hash3_cube(i0 + noise_cell_offset.xyz, i1 + noise_cell_offset.xyz, lo, hi);
}
#else
uint noise_hash2(in ivec2 c) { return noise_lattice_hash2(c); }
uint noise_hash3(in ivec3 c) { return noise_lattice_hash3(c); }
uint noise_hash4(in ivec4 c) { return noise_lattice_hash4(c); }
uvec4 noise_hash3_corners(in ivec3 c, in bvec3 o1, in bvec3 o2)
{
    return noise_lattice_hash3_corners(c, o1, o2);
}
void noise_hash3_cube(in ivec3 i0, in ivec3 i1, out uvec4 lo, out uvec4 hi)
{
    noise_lattice_hash3_cube(i0, i1, lo, hi);
}
#endif

#endif  // NOISE_HASH_GLSL
