// fire/turbulence_simplex4.glsl - the fire's turbulence, variant "simplex4": turbulence4 of 4D simplex noise, time as w (the paper's; lib/noise/fractal.glsl).
// Input: p = camera-relative point / noise scale; with NOISE_ORIGIN the per-octave far-origin
// split of (camera - rise t axis) / scale (and t speed as w) comes from the CPU, so no octave
// sees a large coordinate or time. Output: >= 0, at most the sum of the octave weights.
#ifndef FIRE_TURBULENCE_GLSL
#define FIRE_TURBULENCE_GLSL
#include "lib/noise/fractal.glsl"
float fire_turbulence(in vec3 p) { return turbulence4(vec4(p, 0.0)); }
#endif
