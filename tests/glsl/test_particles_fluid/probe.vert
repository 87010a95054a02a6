#version 410 core
// Test probe of particles/fluid_sample.glsl (tests/test_particles_fluid.py), captured by
// transform feedback: in_point = a simulation-coordinate point (metres); out_value =
// (fluid_velocity(p), fluid_temperature(p)), float32.
#include "particles/fluid_sample.glsl"

in vec3 in_point;
out vec4 out_value;

void main()
{
    out_value = vec4(fluid_velocity(in_point), fluid_temperature(in_point));
}
