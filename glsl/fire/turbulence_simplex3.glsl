// fire/turbulence_simplex3.glsl - the fire's turbulence, variant "simplex3": turbulence3 of 3D simplex noise (the pass scrolls it along the unit's axis).
// Input: p = camera-relative point / noise scale; with NOISE_ORIGIN the per-octave far-origin
// split of (camera - rise t axis) / scale (and t speed as w) comes from the CPU, so no octave
// sees a large coordinate or time. Output: >= 0, at most the sum of the octave weights.
#ifndef FIRE_TURBULENCE_GLSL
#define FIRE_TURBULENCE_GLSL
#include "lib/noise/fractal.glsl"
float fire_turbulence(in vec3 p) { return turbulence3(p); }
#endif
