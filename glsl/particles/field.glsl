// particles/field.glsl - the velocity the particles are advected by, at simulation-coordinate p
// (metres from the pass's origin) and dt_offset seconds after the step's start:
//   u = drift + vortex (curl noise, divergence-free, ramped at solids; particles/vortex.glsl)
//       + grid fluid (trilinear, frozen over the step; particles/fluid_sample.glsl, only with
//       PARTICLES_FLUID)
// Both files are included unconditionally (the loader's include-once ignores #if); what a
// scene does not use is switched off by its defines and folded away by the compiler.
#ifndef PARTICLES_FIELD_GLSL
#define PARTICLES_FIELD_GLSL

#include "lib/occluders.glsl"
#include "particles/vortex.glsl"
#include "particles/fluid_sample.glsl"

uniform vec3 u_drift;

vec3 particles_field(in vec3 p, in float dt_offset)
{
    vec3 u = u_drift + vortex_velocity(p, dt_offset);
#ifdef PARTICLES_FLUID
    u += fluid_velocity(p);
#endif
    return u;
}

#endif
