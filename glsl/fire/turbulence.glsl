// fire/turbulence.glsl - the fire's turbulence, one variant compiled (FIRE_VARIANT):
//   0: turbulence4 of 4D simplex, time as w (the paper's; lib/noise/fractal.glsl),
//   1: abs-sum of 3D flow noise octaves (lib/noise/flow.glsl, its clock u_noise_time),
//   2: turbulence3 of 3D simplex (the pass scrolls it along the unit's axis).
// Input: p = camera-relative point / noise scale; with NOISE_ORIGIN the per-octave far-origin
// split of (camera - rise t axis) / scale (and t speed as w) comes from the CPU, so no octave
// sees a large coordinate or time. Output: >= 0, at most the sum of the octave weights.
#ifndef FIRE_TURBULENCE_GLSL
#define FIRE_TURBULENCE_GLSL

#if FIRE_VARIANT == 0
#include "lib/noise/fractal.glsl"
float fire_turbulence(in vec3 p) { return turbulence4(vec4(p, 0.0)); }
#elif FIRE_VARIANT == 1
#include "lib/noise/flow.glsl"
#include "lib/noise/octaves.glsl"
float fire_turbulence(in vec3 p)
{
    float sum = 0.0;
    float freq = 1.0;
    for (int i = 0; i < 16; ++i) {
        if (float(i) >= u_noise_octaves) break;
        NOISE_OCTAVE_BEGIN(i);
        precise vec3 q = p * freq + NOISE_OCTAVE_OFFSET3(i);
        sum += noise_octave_weight(i) * abs(flow3(q));
        freq *= u_noise_lacunarity;
    }
    return sum;
}
#else
#include "lib/noise/fractal.glsl"
float fire_turbulence(in vec3 p) { return turbulence3(p); }
#endif

#endif
