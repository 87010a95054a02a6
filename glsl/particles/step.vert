#version 430 core
// particles/step.vert - the transform-feedback stepper (particles.stepper = "feedback", the
// paper's path): one vertex per particle, its state in as vertex attributes from one buffer,
// the next state out as varyings captured into the other. The step itself is
// particles_step (particles/step.glsl), shared with the compute stepper particles/step.comp.
// Inputs: the state record (in_pos_age, in_vel_life, in_gen at locations 0, 1, 2), the
// particle's index gl_VertexID. Outputs: out_pos_age, out_vel_life, out_gen (interleaved).
// Constants: the attributes and varyings are noisefx.effects.particles.limits' STATE
//   (ATTRIBUTES, VARYINGS), checked against it by tests/test_particles_limits.py; every other
//   value comes in through GLSL_DEFINES (step.glsl checks them).
#include "particles/step.glsl"

layout(location = 0) in vec4 in_pos_age;
layout(location = 1) in vec4 in_vel_life;
layout(location = 2) in uint in_gen;

out vec4 out_pos_age;
out vec4 out_vel_life;
out uint out_gen;

void main()
{
    particles_step(in_pos_age, in_vel_life, in_gen, uint(gl_VertexID),
                   out_pos_age, out_vel_life, out_gen);
}
