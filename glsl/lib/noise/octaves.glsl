// octaves.glsl - what every fractal sum shares: the NoiseOctaves block, the per-octave far-origin
// uniforms and the octave weights (lib/noise/fractal.glsl: 3D/4D, lib/noise/fractal2d.glsl: 2D).
// Inputs: the NoiseOctaves block (NOISE_MAX_OCTAVES weights, lacunarity, fractional octave
// count; bound by app/noise/bindings.py) and, with NOISE_ORIGIN, u_noise_octave_cell /
// u_noise_octave_frac.
// Limit: NOISE_MAX_OCTAVES comes from Python (noisefx.noise.params.MAX_OCTAVES, a multiple of
// 4, given as a define by NoiseBindings.defines and to every pass program by
// noisefx.passes.api.LIBRARY_DEFINES); nothing here may repeat it.
// Output: noise_octave_weight(i[, count]) = w_i * clamp(count - i, 0, 1) (count defaults to
// u_noise_octaves): octave floor(count) fades in with fract(count).
// Far origins (#define NOISE_ORIGIN): the CPU splits origin * f_i in float64 into a lattice cell
// (u_noise_octave_cell[i]) and a small remainder (u_noise_octave_frac[i]) (app/noise/origin.py);
// NOISE_OCTAVE_BEGIN(i) puts the cell into the hash offset (noise_cell_offset: expand it only
// after lib/noise/hash.glsl is included), NOISE_OCTAVE_OFFSET2/3/4(i) is the remainder to add
// to the octave's coordinate p * f_i. Without NOISE_ORIGIN: nothing and zero vectors.
// Constants: none. Twin: app/noise/ref_fractal.py (octave_sum).
#ifndef NOISE_OCTAVES_GLSL
#define NOISE_OCTAVES_GLSL

#ifndef NOISE_MAX_OCTAVES
#error "lib/noise/octaves.glsl: NOISE_MAX_OCTAVES comes from noisefx.noise.params.MAX_OCTAVES"
#endif

layout(std140) uniform NoiseOctaves {
    vec4 u_noise_weights[NOISE_MAX_OCTAVES / 4];   // octave i's = u_noise_weights[i / 4][i % 4]
    float u_noise_lacunarity;  // frequency ratio between octaves
    float u_noise_octaves;     // fractional count in [0, NOISE_MAX_OCTAVES]
};

#ifdef NOISE_ORIGIN
uniform ivec4 u_noise_octave_cell[NOISE_MAX_OCTAVES];   // lattice cell of origin * f_i (float64)
uniform vec4 u_noise_octave_frac[NOISE_MAX_OCTAVES];    // origin * f_i - that cell: small
#define NOISE_OCTAVE_BEGIN(i) noise_cell_offset = u_noise_octave_cell[i]
#define NOISE_OCTAVE_OFFSET2(i) u_noise_octave_frac[i].xy
#define NOISE_OCTAVE_OFFSET3(i) u_noise_octave_frac[i].xyz
#define NOISE_OCTAVE_OFFSET4(i) u_noise_octave_frac[i]
#else
#define NOISE_OCTAVE_BEGIN(i)
#define NOISE_OCTAVE_OFFSET2(i) vec2(0.0)
#define NOISE_OCTAVE_OFFSET3(i) vec3(0.0)
#define NOISE_OCTAVE_OFFSET4(i) vec4(0.0)
#endif

// weight of octave i for a fractional octave count, the last, fractional octave faded in
float noise_octave_weight(in int i, in float count)
{
    return u_noise_weights[i >> 2][i & 3] * clamp(count - float(i), 0.0, 1.0);
}

// weight of octave i for the block's count u_noise_octaves
float noise_octave_weight(in int i) { return noise_octave_weight(i, u_noise_octaves); }

#endif  // NOISE_OCTAVES_GLSL
