#version 410 core
// Test probe of particles/random.glsl (tests/test_particles_step.py), captured by transform
// feedback: in_key = (seed, particle index, generation, stream); out_bits = the 32-bit hash
// particles_random draws from, out_value = particles_random(...) in [0, 1).
#include "particles/random.glsl"

in uvec4 in_key;
flat out uint out_bits;
out float out_value;

void main()
{
    out_bits = particles_pcg(in_key.x ^ particles_pcg(in_key.y ^ particles_pcg(in_key.z
                                                     ^ particles_pcg(in_key.w))));
    out_value = particles_random(in_key.x, in_key.y, in_key.z, in_key.w);
}
