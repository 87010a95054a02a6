// flow_turbulence.glsl - turbulence (abs-sum) of 3D flow noise octaves: flow_turbulence3(p).
// Inputs: vec3 p; u_noise_time (flow noise's clock, lib/noise/flow.glsl: seconds wrapped on the
// CPU into [0, 256)); the NoiseOctaves block (lib/noise/octaves.glsl): weights, lacunarity,
// fractional octave count.
// Output: float in [0, sum_i |w_i| fade_i] (|flow3| <= 1).
// Octave i (0 .. NOISE_MAX_OCTAVES - 1, the limit from Python) is |flow3(p * f_i)| at the one
// time u_noise_time (its gradients turn at their lattice points' rates, not f_i times faster),
// f_i = lacunarity^i accumulated in float32, weight w_i * clamp(octaves - i, 0, 1): the loop is
// lib/noise/octaves.glsl's NOISE_OCTAVE_SUM, as for fractal.glsl's sums.
// Constants: none beyond flow.glsl's and the block. Far origins (#define NOISE_ORIGIN): per
// octave, as fractal.glsl (the CPU splits origin * f_i on the cube lattice).
// Octave i > 0 is shifted by noise_octave_shift(i) (lib/noise/octaves.glsl).
// Twin: app/noise/ref_flow.py flow_turbulence3 (rounds p * f_i + shift_i to float32 as here).
#ifndef NOISE_FLOW_TURBULENCE_GLSL
#define NOISE_FLOW_TURBULENCE_GLSL

#include "lib/noise/flow.glsl"
#include "lib/noise/octaves.glsl"

float flow_turbulence3(in vec3 p)
{
    float sum = 0.0;
    NOISE_OCTAVE_SUM(sum, vec3, p, u_noise_octaves, NOISE_OCTAVE_OFFSET3, abs(flow3(q)));
    return sum;
}

#endif  // NOISE_FLOW_TURBULENCE_GLSL
