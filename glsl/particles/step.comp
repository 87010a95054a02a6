#version 430 core
// particles/step.comp - the compute stepper (particles.stepper = "compute"): one invocation
// per particle reads its record from StepSource and writes the next one to StepTarget (the
// other state buffer); the step itself is particles_step (particles/step.glsl), the code the
// transform-feedback stepper particles/step.vert runs, so both give the same pool bit for bit.
// llvmpipe runs the vertex stage (so transform feedback) on one thread and compute on all.
// Inputs: u_count particles (invocations at or beyond it return), the particle's index
// gl_GlobalInvocationID.x. Outputs: StepTarget's records 0 .. u_count - 1, nothing beyond.
// Constants: the work-group size PARTICLES_STEP_GROUP and the state's layout (a record of
//   PARTICLES_STATE_WORDS 32-bit words, its fields starting at the words PARTICLES_STATE_POS_AGE,
//   _VEL_LIFE and _GEN: the transform-feedback buffers' interleaved records, no std430 struct
//   padding) come from Python (noisefx.effects.particles.limits.GLSL_DEFINES).
#if !defined(PARTICLES_STEP_GROUP) || !defined(PARTICLES_STATE_WORDS)
#error "particles/step.comp: its work group and the state's layout come from noisefx.effects.particles.limits"
#endif
#if !defined(PARTICLES_STATE_POS_AGE) || !defined(PARTICLES_STATE_VEL_LIFE) || !defined(PARTICLES_STATE_GEN)
#error "particles/step.comp: the state's layout comes from noisefx.effects.particles.limits"
#endif

#include "particles/step.glsl"

layout(local_size_x = PARTICLES_STEP_GROUP) in;

layout(std430) readonly buffer StepSource { uint source[]; };    // PARTICLES_STATE_WORDS each
layout(std430) writeonly buffer StepTarget { uint target[]; };   // the same layout

uniform uint u_count;               // particles in the pool

vec4 read_vec4(in uint w)
{
    return uintBitsToFloat(uvec4(source[w], source[w + 1u], source[w + 2u], source[w + 3u]));
}

void write_vec4(in uint w, in vec4 value)
{
    uvec4 bits = floatBitsToUint(value);
    target[w] = bits.x;
    target[w + 1u] = bits.y;
    target[w + 2u] = bits.z;
    target[w + 3u] = bits.w;
}

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= u_count) return;
    uint b = uint(PARTICLES_STATE_WORDS) * i;
    vec4 pos_age, vel_life;
    uint gen;
    particles_step(read_vec4(b + uint(PARTICLES_STATE_POS_AGE)),
                   read_vec4(b + uint(PARTICLES_STATE_VEL_LIFE)),
                   source[b + uint(PARTICLES_STATE_GEN)], i, pos_age, vel_life, gen);
    write_vec4(b + uint(PARTICLES_STATE_POS_AGE), pos_age);
    write_vec4(b + uint(PARTICLES_STATE_VEL_LIFE), vel_life);
    target[b + uint(PARTICLES_STATE_GEN)] = gen;
}
