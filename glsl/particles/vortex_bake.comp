#version 430 core
// Bake the particles' velocity field - the vortex (particles/vortex.glsl) plus, with
// PARTICLES_FLUID, the grid fluid (particles/fluid_sample.glsl: its staggered faces resampled
// at cell centres) - at the centres of a grid of cells over the box [u_bake_lo, u_bake_hi]
// (simulation coordinates) at the step's start time, once per step: the particles then take
// one trilinear fetch per RK stage (VORTEX_BAKED in particles/field.glsl) instead of the curl
// noise and three staggered fluid fetches. Texel centres = cell centres, so
// GL_LINEAR sampling at (p - lo) / (hi - lo) is trilinear interpolation between them.
#if !defined(VORTEX_BAKE_GROUP) || !defined(VORTEX_BAKE_IMAGE)
#error "particles/vortex_bake.comp: its layout comes from noisefx.effects.particles.limits"
#endif
layout(local_size_x = VORTEX_BAKE_GROUP, local_size_y = 1, local_size_z = 1) in;

#include "particles/vortex.glsl"
#include "particles/fluid_sample.glsl"

layout(rgba32f, binding = VORTEX_BAKE_IMAGE) uniform writeonly image3D u_bake;
uniform vec3 u_bake_lo;
uniform vec3 u_bake_hi;
uniform ivec3 u_bake_cells;

void main()
{
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(c, u_bake_cells))) return;
    vec3 p = u_bake_lo + (vec3(c) + 0.5) / vec3(u_bake_cells) * (u_bake_hi - u_bake_lo);
    vec3 u = vortex_velocity(p, 0.0);
#ifdef PARTICLES_FLUID
    u += fluid_velocity(p);
#endif
    imageStore(u_bake, c, vec4(u, 0.0));
}
