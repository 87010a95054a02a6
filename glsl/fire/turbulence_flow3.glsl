// fire/turbulence_flow3.glsl - the fire's turbulence, variant "flow3": abs-sum of 3D flow noise octaves (lib/noise/flow.glsl, its clock u_noise_time).
// Input: p = camera-relative point / noise scale; with NOISE_ORIGIN the per-octave far-origin
// split of (camera - rise t axis) / scale (and t speed as w) comes from the CPU, so no octave
// sees a large coordinate or time. Output: >= 0, at most the sum of the octave weights.
#ifndef FIRE_TURBULENCE_GLSL
#define FIRE_TURBULENCE_GLSL
#include "lib/noise/flow.glsl"
#include "lib/noise/octaves.glsl"
float fire_turbulence(in vec3 p)
{
    float sum = 0.0;
    NOISE_OCTAVE_SUM(sum, vec3, p, u_noise_octaves, NOISE_OCTAVE_OFFSET3, abs(flow3(q)));
    return sum;
}
#endif
