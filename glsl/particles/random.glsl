// particles/random.glsl - per-particle random numbers: the PCG hash (O'Neill; the RXS-M-XS
// output of a 32-bit LCG step) chained over (seed, particle index, generation, stream), so a
// respawned particle's numbers depend only on who it is and how often it was born.
// Output: particles_random(...) in [0, 1) (24 bits). Twin: app/effects/particles/twin/random.py.
#ifndef PARTICLES_RANDOM_GLSL
#define PARTICLES_RANDOM_GLSL

uint particles_pcg(in uint v)
{
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

float particles_random(in uint seed, in uint index, in uint generation, in uint stream)
{
    uint h = particles_pcg(seed ^ particles_pcg(index ^ particles_pcg(generation
                                                 ^ particles_pcg(stream))));
    return float(h >> 8u) * (1.0 / 16777216.0);
}

#endif
