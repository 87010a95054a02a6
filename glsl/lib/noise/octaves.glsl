// octaves.glsl - what every fractal sum shares: the NoiseOctaves block, the per-octave far-origin
// uniforms, the octave weights and the octave loop itself (NOISE_OCTAVE_SUM; used by
// lib/noise/fractal.glsl: 3D/4D simplex, lib/noise/fractal2d.glsl: 2D simplex with gradients,
// lib/noise/flow_turbulence.glsl: 3D flow noise).
// Inputs: the NoiseOctaves block (NOISE_MAX_OCTAVES weights, lacunarity, fractional octave
// count; bound by app/noise/bindings.py) and, with NOISE_ORIGIN, u_noise_octave_cell /
// u_noise_octave_frac.
// Limit: NOISE_MAX_OCTAVES comes from Python (noisefx.noise.params.MAX_OCTAVES, a multiple of
// 4, given as a define by NoiseBindings.defines and to every pass program by
// noisefx.passes.api.LIBRARY_DEFINES); nothing here may repeat it.
// Output: noise_octave_weight(i[, count]) = w_i * clamp(count - i, 0, 1) (count defaults to
// u_noise_octaves): octave floor(count) fades in with fract(count); NOISE_OCTAVE_SUM (below).
// Far origins (#define NOISE_ORIGIN): the CPU splits origin * f_i in float64 into a lattice cell
// (u_noise_octave_cell[i]) and a small remainder (u_noise_octave_frac[i]) (app/noise/origin.py);
// NOISE_OCTAVE_BEGIN(i) puts the cell into the hash offset (noise_cell_offset: expand it only
// after lib/noise/hash.glsl is included), NOISE_OCTAVE_OFFSET2/3/4(i) is the remainder to add
// to the octave's coordinate p * f_i (it carries the octave's fixed shift, noise_octave_shift).
// Without NOISE_ORIGIN: nothing, and the shift itself.
// Standalone (#define NOISE_STANDALONE, what noisefx.noise.glsl exports): constants instead of
// the block - NOISE_WEIGHTS (a vec4[NOISE_MAX_OCTAVES / 4] constructor), NOISE_LACUNARITY and
// NOISE_OCTAVES (float literals) - under the block's member names.
// Constants: none. Twin: app/noise/ref_fractal.py (octave_sum).
#ifndef NOISE_OCTAVES_GLSL
#define NOISE_OCTAVES_GLSL

#ifndef NOISE_MAX_OCTAVES
#error "lib/noise/octaves.glsl: NOISE_MAX_OCTAVES comes from noisefx.noise.glsl_defines()"
#endif

#ifdef NOISE_STANDALONE
#if !defined(NOISE_WEIGHTS) || !defined(NOISE_LACUNARITY) || !defined(NOISE_OCTAVES)
#error "lib/noise/octaves.glsl: NOISE_STANDALONE needs NOISE_WEIGHTS, _LACUNARITY, _OCTAVES"
#endif
const vec4 u_noise_weights[NOISE_MAX_OCTAVES / 4] = NOISE_WEIGHTS;
const float u_noise_lacunarity = NOISE_LACUNARITY;
const float u_noise_octaves = NOISE_OCTAVES;
#else
layout(std140) uniform NoiseOctaves {
    vec4 u_noise_weights[NOISE_MAX_OCTAVES / 4];   // octave i's = u_noise_weights[i / 4][i % 4]
    float u_noise_lacunarity;  // frequency ratio between octaves
    float u_noise_octaves;     // fractional count in [0, NOISE_MAX_OCTAVES]
};
#endif

#ifdef NOISE_ORIGIN
uniform ivec4 u_noise_octave_cell[NOISE_MAX_OCTAVES];   // lattice cell of origin * f_i (float64)
uniform vec4 u_noise_octave_frac[NOISE_MAX_OCTAVES];    // origin * f_i - that cell: small
#define NOISE_OCTAVE_BEGIN(i) noise_cell_offset = u_noise_octave_cell[i]
#define NOISE_OCTAVE_OFFSET2(i) u_noise_octave_frac[i].xy
#define NOISE_OCTAVE_OFFSET3(i) u_noise_octave_frac[i].xyz
#define NOISE_OCTAVE_OFFSET4(i) u_noise_octave_frac[i]
#else
#define NOISE_OCTAVE_BEGIN(i)
#define NOISE_OCTAVE_OFFSET2(i) noise_octave_shift(i).xy
#define NOISE_OCTAVE_OFFSET3(i) noise_octave_shift(i).xyz
#define NOISE_OCTAVE_OFFSET4(i) noise_octave_shift(i)
#endif

// Octave i's fixed shift: ((i * (3093, 2335, 2531, 1565)) mod 4096) / 256 per axis, in
// [0, 16), exact in float32 (octave 0: none). Without it every octave would have lattice
// corner 0 at p = 0, one hash and so one gradient: a spike there. With NOISE_ORIGIN the CPU
// adds it to origin * f_i before the split (it is in u_noise_octave_frac / _cell).
// Twin: noisefx.noise.params.octave_shifts (OCTAVE_SHIFT_STEP).
vec4 noise_octave_shift(in int i)
{
    return vec4((ivec4(i) * ivec4(3093, 2335, 2531, 1565)) & 4095) * 0.00390625;
}

// weight of octave i for a fractional octave count, the last, fractional octave faded in
float noise_octave_weight(in int i, in float count)
{
    return u_noise_weights[i >> 2][i & 3] * clamp(count - float(i), 0.0, 1.0);
}

// weight of octave i for the block's count u_noise_octaves
float noise_octave_weight(in int i) { return noise_octave_weight(i, u_noise_octaves); }

// An octave's term: the noise value n, or |n| for turbulence (absolute).
float noise_octave_term(in float n, in bool absolute) { return absolute ? abs(n) : n; }

// An octave's term with its gradient: n = (value, d/dp) of the noise at p * f_i ->
// (value, f_i d/dp) (chain rule); for turbulence |value| and sign(value) d/dp (sign(0) = 0:
// zero value, zero gradient, where |n| has its kink).
vec3 noise_octave_term(in vec3 n, in float freq, in bool absolute)
{
    if (absolute) n *= sign(n.x);
    return vec3(n.x, n.yz * freq);
}

// The octave loop, the one copy every fractal sum uses:
//   SUM += noise_octave_weight(i, COUNT) * (TERM)   for i = 0, 1, ... while i < COUNT
// (at most NOISE_MAX_OCTAVES). In TERM, `q` is octave i's coordinate, of type T: P * f_i plus
// OFFSET(i) (NOISE_OCTAVE_OFFSET2/3/4: the octave's shift, or its far-origin remainder, which
// carries the shift), `precise`: one rounded float32
// product and sum, no fma fusion, so the float64 twin (ref_fractal.octave_sum) rounds it the same
// way; `freq` is f_i = lacunarity^i, accumulated in float32 (f_0 = 1). NOISE_OCTAVE_BEGIN(i)
// puts the octave's far-origin cell into the hash first. COUNT (a variable or uniform) is read
// every octave; SUM must not be named i, q or freq.
#define NOISE_OCTAVE_SUM(SUM, T, P, COUNT, OFFSET, TERM)                                      \
    {                                                                                         \
        float freq = 1.0;                                                                     \
        for (int i = 0; i < NOISE_MAX_OCTAVES; ++i) {                                         \
            if (float(i) >= (COUNT)) break;                                                   \
            NOISE_OCTAVE_BEGIN(i);                                                            \
            precise T q = (P) * freq + OFFSET(i);                                             \
            SUM += noise_octave_weight(i, COUNT) * (TERM);                                    \
            freq *= u_noise_lacunarity;                                                       \
        }                                                                                     \
    }

#endif  // NOISE_OCTAVES_GLSL
