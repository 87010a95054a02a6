// fractal2d.glsl - turbulence (abs-sum) and fBm (signed sum) of 2D simplex octaves, with
// analytic gradients and a caller-given (level-of-detail) octave count: heightfields h(x, z).
// Inputs: vec2 p; count (fractional, e.g. per vertex/pixel from the distance; the sum uses
// c = min(count, u_noise_octaves)); absolute (turbulence); the NoiseOctaves block
// (lib/noise/octaves.glsl): weights, lacunarity, fractional octave count.
// Outputs: noise_octaves2 / fbm2 / turbulence2 -> float; noise_octaves2_grad / fbm2_grad /
// turbulence2_grad -> vec3(sum, d sum/d p.x, d sum/d p.y) (the .x is the float variant's
// value). Range: turbulence in [0, sum w_i fade_i], fbm in [-sum, +sum] (|w| for negatives).
// Octave i (0 .. NOISE_MAX_OCTAVES - 1, the limit from Python) has frequency f_i = lacunarity^i (accumulated in float32) and weight
// w_i * clamp(c - i, 0, 1): octave floor(c) fades in with fract(c), octaves i >= c are skipped
// (the loop stops). Gradient: sum_i weight_i * f_i * grad simplex2(p * f_i); for turbulence
// sign(n_i) * grad n_i (0 where n_i == 0; |n| has a kink there).
// fbm2, turbulence2 and their _grad variants use count = u_noise_octaves (they pass the limit).
// Constants: none beyond the block. Far origins (#define NOISE_ORIGIN): as fractal.glsl, per
// octave (NOISE_OCTAVE_BEGIN / NOISE_OCTAVE_OFFSET2, lib/noise/octaves.glsl).
// Twin: app/noise/ref_fractal.py (rounds p * f_i to float32 exactly as done here).
#ifndef NOISE_FRACTAL2D_GLSL
#define NOISE_FRACTAL2D_GLSL

#include "lib/noise/simplex2d.glsl"
#include "lib/noise/octaves.glsl"

// octave sums over c = min(count, u_noise_octaves) octaves (lib/noise/octaves.glsl's loop)
float noise_octaves2(in vec2 p, in float count, in bool absolute)
{
    float c = min(count, u_noise_octaves);
    float sum = 0.0;
    NOISE_OCTAVE_SUM(sum, vec2, p, c, NOISE_OCTAVE_OFFSET2,
                     noise_octave_term(simplex2(q), absolute));
    return sum;
}

// ... and with the gradient: d/dp n(p * f_i) = f_i * grad n (noise_octave_term's vec3 form)
vec3 noise_octaves2_grad(in vec2 p, in float count, in bool absolute)
{
    float c = min(count, u_noise_octaves);
    vec3 sum = vec3(0.0);
    NOISE_OCTAVE_SUM(sum, vec2, p, c, NOISE_OCTAVE_OFFSET2,
                     noise_octave_term(simplex2_grad(q), freq, absolute));
    return sum;
}

float turbulence2(in vec2 p) { return noise_octaves2(p, float(NOISE_MAX_OCTAVES), true); }
float fbm2(in vec2 p) { return noise_octaves2(p, float(NOISE_MAX_OCTAVES), false); }
vec3 turbulence2_grad(in vec2 p) { return noise_octaves2_grad(p, float(NOISE_MAX_OCTAVES), true); }
vec3 fbm2_grad(in vec2 p) { return noise_octaves2_grad(p, float(NOISE_MAX_OCTAVES), false); }

#endif  // NOISE_FRACTAL2D_GLSL
