// fractal.glsl - turbulence (abs-sum) and fBm (signed sum) of simplex octaves, 3D and 4D.
// Inputs: vec3/vec4 p; the NoiseOctaves block (lib/noise/octaves.glsl): weights, lacunarity,
// fractional octave count.
// Output: float; turbulence in [0, sum w_i fade_i], fbm in [-sum, +sum] (|w| for negatives).
// Octave i (0 .. NOISE_MAX_OCTAVES - 1, the limit from Python) has frequency lacunarity^i (accumulated in float32) and weight
// w_i * clamp(octaves - i, 0, 1): octave floor(octaves) fades in with fract(octaves).
// Constants: none beyond the block (paper section 2: Turbulence3D with FrequencyWeights).
// Far origins (#define NOISE_ORIGIN): p is local to a far-away origin o; the CPU splits
// o * f_i in float64 into a lattice cell (u_noise_octave_cell[i], added inside the hash) and a
// small remainder (u_noise_octave_frac[i]) (app/noise/origin.py), so octave i evaluates
// p * f_i + frac_i with hashes offset by cell_i: no octave ever sees a large coordinate.
// Octave i > 0 is shifted by noise_octave_shift(i) (lib/noise/octaves.glsl): no lattice spike at 0.
// Twin: app/noise/ref_fractal.py (rounds p * f_i + shift_i to float32 exactly as done here).
#ifndef NOISE_FRACTAL_GLSL
#define NOISE_FRACTAL_GLSL

#include "lib/noise/simplex3d.glsl"
#include "lib/noise/simplex4d.glsl"
#include "lib/noise/octaves.glsl"

// octave sums (lib/noise/octaves.glsl's loop): simplex3 / simplex4 or their magnitudes
float noise_octaves3(in vec3 p, in bool absolute)
{
    float sum = 0.0;
    NOISE_OCTAVE_SUM(sum, vec3, p, u_noise_octaves, NOISE_OCTAVE_OFFSET3,
                     noise_octave_term(simplex3(q), absolute));
    return sum;
}

float noise_octaves4(in vec4 p, in bool absolute)
{
    float sum = 0.0;
    NOISE_OCTAVE_SUM(sum, vec4, p, u_noise_octaves, NOISE_OCTAVE_OFFSET4,
                     noise_octave_term(simplex4(q), absolute));
    return sum;
}

float turbulence3(in vec3 p) { return noise_octaves3(p, true); }
float turbulence4(in vec4 p) { return noise_octaves4(p, true); }
float fbm3(in vec3 p) { return noise_octaves3(p, false); }
float fbm4(in vec4 p) { return noise_octaves4(p, false); }

#endif  // NOISE_FRACTAL_GLSL
