// particles/field.glsl - the velocity the particles are advected by, at simulation-coordinate p
// (metres from the pass's origin) and dt_offset seconds after the step's start:
//   u = drift + vortex (curl noise, divergence-free, ramped at solids; particles/vortex.glsl)
//       + grid fluid (trilinear, frozen over the step; particles/fluid_sample.glsl, only with
//       PARTICLES_FLUID)
// VORTEX_BAKED: vortex + fluid from a grid baked once per step
// (app/effects/particles/vortex_bake.py); beyond its box the edge values continue.
// Both files are included unconditionally (the loader's include-once ignores #if); what a
// scene does not use is switched off by its defines and folded away by the compiler.
// Twin: app/effects/particles/twin/field.py.
#ifndef PARTICLES_FIELD_GLSL
#define PARTICLES_FIELD_GLSL

#include "lib/occluders.glsl"
#include "particles/vortex.glsl"
#include "particles/fluid_sample.glsl"

uniform vec3 u_drift;

#ifdef VORTEX_BAKED
uniform sampler3D u_vortex_grid;    // vortex + fluid at the step's start on cell centres
uniform vec3 u_vortex_grid_lo;
uniform vec3 u_vortex_grid_hi;

// outside the box the edge cells' velocity continues (clamp to edge): a plume leaving the top
// keeps rising instead of stopping dead or paying for the exact field
vec3 particles_field(in vec3 p, in float dt_offset)
{
    vec3 uvw = (p - u_vortex_grid_lo) / (u_vortex_grid_hi - u_vortex_grid_lo);
    return u_drift + texture(u_vortex_grid, uvw).xyz;
}
#else
vec3 particles_field(in vec3 p, in float dt_offset)
{
    vec3 u = u_drift + vortex_velocity(p, dt_offset);
#ifdef PARTICLES_FLUID
    u += fluid_velocity(p);
#endif
    return u;
}
#endif

#endif
