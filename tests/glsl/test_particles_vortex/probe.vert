#version 410 core
// Test probe of particles/vortex.glsl (tests/test_particles_vortex.py), captured by transform
// feedback: in_point.xyz = a simulation-coordinate point (metres), in_point.w = dt_offset
// (seconds after the step's start); out_velocity = vortex_velocity(p, dt_offset), float32.
// Included after lib/occluders.glsl, as the particles' step does (particles/field.glsl).
#include "lib/occluders.glsl"
#include "particles/vortex.glsl"

in vec4 in_point;
out vec3 out_velocity;

void main()
{
    out_velocity = vortex_velocity(in_point.xyz, in_point.w);
}
