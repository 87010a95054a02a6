// common.glsl - what the landscape's stages share: the height field and the two LOD rules.
// Inputs: grid-local xz (metres; the noise origin is the grid centre, split per octave on the
// CPU: lib/noise/origin via the NoiseOctaves far-origin uniforms). Outputs: heights (metres),
// octave counts and tessellation levels. Formulas and their float64 mirror:
// app/effects/landscape/twin/common.py. Defines: LANDSCAPE_ABS (turbulence2 instead of fbm2),
// LANDSCAPE_DAMPED (fbm2_damped, the derivative-damped fBm),
// LANDSCAPE_OCTAVE_LOD (octave count from distance), LANDSCAPE_UNIFORM (every edge at
// u_uniform_level), LANDSCAPE_RINGS (the rings' patches of several sizes: landscape/rings.glsl).
#ifndef LANDSCAPE_COMMON_GLSL
#define LANDSCAPE_COMMON_GLSL

#include "lib/noise/fractal2d.glsl"

#ifndef LANDSCAPE_ABS
#error "landscape/common.glsl: LANDSCAPE_ABS comes from the landscape pass (settings.absolute)"
#endif
#ifndef LANDSCAPE_DAMPED
#error "landscape/common.glsl: LANDSCAPE_DAMPED comes from the landscape pass (settings.damped)"
#endif

uniform vec2 u_grid_offset;       // grid centre - camera, xz metres (|.| <= patch / 2)
uniform float u_camera_height;    // camera y, metres
uniform float u_height_mid;       // middle of the height bound, metres
uniform float u_height_scale;     // metres per unit of noise
uniform float u_inv_noise_scale;  // lattice units per metre (octave 0)
uniform float u_octaves;          // near-camera octave count
uniform float u_min_octaves;      // count kept at any distance
uniform float u_inv_log2_lac;     // 1 / log2(lacunarity)
uniform float u_octave_k;         // focal_px * scale / octave_px (geometry)
uniform float u_normal_k;         // focal_px * scale / normal_px (shading)
uniform float u_patch_size;       // metres: the grid's patch, or the rings' finest patch

// camera-relative xz of a grid-local point
vec2 landscape_rel(in vec2 local) { return local + u_grid_offset; }

// distance used by the geometry's octave LOD: to the point at the height bound's middle,
// a function of the world position alone (neighbouring patches agree; no per-patch input)
float landscape_lod_distance(in vec2 local)
{
    vec2 rel = landscape_rel(local);
    return length(vec3(rel.x, u_camera_height - u_height_mid, rel.y));
}

// fractional octave count for an octave constant k (u_octave_k or u_normal_k) at distance d
float landscape_octaves(in float k, in float d)
{
#ifdef LANDSCAPE_OCTAVE_LOD
    float n = log2(k / max(d, 1e-3)) * u_inv_log2_lac + 1.0;
    return clamp(n, u_min_octaves, u_octaves);
#else
    return u_octaves;
#endif
}

// height in metres of grid-local point `local` with `count` octaves
float landscape_height(in vec2 local, in float count)
{
#if LANDSCAPE_DAMPED
    return u_height_scale * noise_octaves2_damped(local * u_inv_noise_scale, count);
#else
    return u_height_scale * noise_octaves2(local * u_inv_noise_scale, count, LANDSCAPE_ABS != 0);
#endif
}

// (height, dh/dx, dh/dz) in metres and metres per metre
vec3 landscape_height_grad(in vec2 local, in float count)
{
#if LANDSCAPE_DAMPED
    vec3 g = noise_octaves2_damped_grad(local * u_inv_noise_scale, count);
#else
    vec3 g = noise_octaves2_grad(local * u_inv_noise_scale, count, LANDSCAPE_ABS != 0);
#endif
    return u_height_scale * vec3(g.x, g.yz * u_inv_noise_scale);
}

#endif  // LANDSCAPE_COMMON_GLSL
