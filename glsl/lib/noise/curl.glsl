// curl.glsl - curl noise: the curl of a vector potential of three simplex3 fields (Bridson,
// Hourihan & Nordenstam 2007), divergence-free by construction; 3 noise evaluations.
// Input: vec3 p. Output: vec3 velocity; each component in [-2G, 2G], G = max |d simplex3 / dx_i|.
// Constants: lattice shifts NOISE_CURL_SHIFT_A/B, arbitrary integers, not multiples of the hash
// periods 256 / 289 (shifting the lattice = offsetting p exactly). Twin: app/noise/ref_curl.py.
#ifndef NOISE_CURL_GLSL
#define NOISE_CURL_GLSL

#include "lib/noise/simplex3d.glsl"

const ivec3 NOISE_CURL_SHIFT_A = ivec3(137, 59, -211);
const ivec3 NOISE_CURL_SHIFT_B = ivec3(-83, 191, 47);

vec3 curl3(in vec3 p)
{
    // potential psi = (N0, NA, NB) and its analytic gradients
    vec3 g0, ga, gb;
    simplex3_shifted_grad(p, ivec3(0), g0);
    simplex3_shifted_grad(p, NOISE_CURL_SHIFT_A, ga);
    simplex3_shifted_grad(p, NOISE_CURL_SHIFT_B, gb);
    // curl psi = (dNB/dy - dNA/dz, dN0/dz - dNB/dx, dNA/dx - dN0/dy)
    return vec3(gb.y - ga.z, g0.z - gb.x, ga.x - g0.y);
}

#endif  // NOISE_CURL_GLSL
