#version 430 core
// Bake the particles' velocity field - the vortex (particles/vortex.glsl) plus, with
// PARTICLES_FLUID, the grid fluid (particles/fluid_sample.glsl: its staggered faces resampled
// at cell centres) - at the centres of a grid of cells over the box [u_bake_lo, u_bake_hi]
// (simulation coordinates) at the step's start time, once per step: the particles then take
// one trilinear fetch per RK stage (VORTEX_BAKED in particles/field.glsl) instead of the curl
// noise and three staggered fluid fetches. Texel centres = cell centres, so
// GL_LINEAR sampling at (p - lo) / (hi - lo) is trilinear interpolation between them.
// Three kernels (app/effects/particles/vortex_bake.py):
// - default: vortex + fluid at the step's start, every step;
// - VORTEX_BAKE_KEY: the vortex alone at a key step (the vortex is baked every
//   [particles.vortex] bake_every steps, or once when its clock stands still);
// - VORTEX_BAKE_COMBINE: per step, the two key bakes around it mixed linearly in time
//   (u_bake_mix: 0 at the first, which is then taken as it is) plus the fluid. At a key step
//   this is bit for bit the default kernel's sum (the vortex stored in float32, then the same
//   addition).
#if !defined(VORTEX_BAKE_GROUP) || !defined(VORTEX_BAKE_IMAGE) || !defined(VORTEX_BAKE_KEY_IMAGE_0)
#error "particles/vortex_bake.comp: its layout comes from noisefx.effects.particles.limits"
#endif
layout(local_size_x = VORTEX_BAKE_GROUP, local_size_y = 1, local_size_z = 1) in;

#ifndef VORTEX_BAKE_COMBINE
#include "particles/vortex.glsl"
#endif
#ifndef VORTEX_BAKE_KEY
#include "particles/fluid_sample.glsl"
#endif

layout(rgba32f, binding = VORTEX_BAKE_IMAGE) uniform writeonly image3D u_bake;
#ifdef VORTEX_BAKE_COMBINE
layout(rgba32f, binding = VORTEX_BAKE_KEY_IMAGE_0) uniform readonly image3D u_bake_key0;
layout(rgba32f, binding = VORTEX_BAKE_KEY_IMAGE_1) uniform readonly image3D u_bake_key1;
uniform float u_bake_mix;           // 0 at the first key bake .. 1 at the next
#endif
uniform vec3 u_bake_lo;
uniform vec3 u_bake_hi;
uniform ivec3 u_bake_cells;

void main()
{
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(c, u_bake_cells))) return;
    vec3 p = u_bake_lo + (vec3(c) + 0.5) / vec3(u_bake_cells) * (u_bake_hi - u_bake_lo);
#if defined(VORTEX_BAKE_COMBINE)
    vec3 u = imageLoad(u_bake_key0, c).xyz;
    if (u_bake_mix != 0.0) u = mix(u, imageLoad(u_bake_key1, c).xyz, u_bake_mix);
#else
    vec3 u = vortex_velocity(p, 0.0);
#endif
#if defined(PARTICLES_FLUID) && !defined(VORTEX_BAKE_KEY)
    u += fluid_velocity(p);
#endif
    imageStore(u_bake, c, vec4(u, 0.0));
}
