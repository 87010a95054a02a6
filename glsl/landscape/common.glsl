// common.glsl - what the landscape's stages share: the height field and the two LOD rules.
// Inputs: grid-local xz (metres; the noise origin is the grid centre, split per octave on the
// CPU: lib/noise/origin via the NoiseOctaves far-origin uniforms). Outputs: heights (metres),
// octave counts and tessellation levels. Formulas and their float64 mirror:
// app/effects/landscape/twin/common.py. Defines: LANDSCAPE_ABS (turbulence2 instead of fbm2),
// LANDSCAPE_DAMPED (fbm2_damped, the derivative-damped fBm),
// LANDSCAPE_OCTAVE_LOD (octave count from distance), LANDSCAPE_UNIFORM (every edge at
// u_uniform_level), LANDSCAPE_RINGS (the rings' patches of several sizes: landscape/rings.glsl),
// LANDSCAPE_NORMAL_SPLIT (the normal's low octaves per vertex: landscape_split, below).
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

#ifdef LANDSCAPE_NORMAL_SPLIT
// The normal split (LANDSCAPE_NORMAL_SPLIT 1 = auto, 2 = fixed): octaves below the split count
// s (fractional) per vertex, the rest per pixel; octave i weighs w_i clamp(s - i, 0, 1) per
// vertex and w_i (clamp(c - i, 0, 1) - clamp(s - i, 0, 1)) per pixel (c: the pixel's normal
// count), so the two parts sum to the every-octave-per-pixel normal up to the interpolation.
// Twin: app/effects/landscape/twin/common.py (split_count) and twin/normal.py.
uniform float u_split_fixed;      // fixed: octaves per vertex
uniform float u_split_k;          // auto: scale / split_triangles, metres
uniform float u_split_edge_k;     // auto: target_px / focal_px (edge metres per metre)
uniform vec2 u_split_edge;        // auto: smallest and largest triangle edge, metres

// octaves of the normal per vertex at distance d (<= the normal's count there)
float landscape_split(in float d)
{
    float c = landscape_octaves(u_normal_k, d);
#if LANDSCAPE_NORMAL_SPLIT == 1
    float edge = clamp(d * u_split_edge_k, u_split_edge.x, u_split_edge.y);
    float s = log2(u_split_k / edge) * u_inv_log2_lac + 1.0;
    return clamp(s, 0.0, c);
#else
    return min(u_split_fixed, c);
#endif
}

// (height, dh/dx, dh/dz): the height over `count` octaves, the gradient over the first `split`
// only (the per-vertex part), in one loop of lib/noise/octaves.glsl's form (NOISE_OCTAVE_SUM)
vec3 landscape_height_low_grad(in vec2 local, in float count, in float split)
{
    vec2 p = local * u_inv_noise_scale;
    float c = min(count, u_noise_octaves);
    float s = min(split, u_noise_octaves);
    float top = max(c, s);
    vec3 sum = vec3(0.0);
    float freq = 1.0;
    for (int i = 0; i < NOISE_MAX_OCTAVES; ++i) {
        if (float(i) >= top) break;
        NOISE_OCTAVE_BEGIN(i);
        precise vec2 q = p * freq + NOISE_OCTAVE_OFFSET2(i);
        vec3 t = noise_octave_term(simplex2_grad(q), freq, LANDSCAPE_ABS != 0);
        float fi = float(i);       // w_i (one look-up) times each sum's fade
        vec2 fade = clamp(vec2(c, s) - fi, 0.0, 1.0);
        sum += noise_octave_weight(i, fi + 1.0) * vec3(fade.x, fade.yy) * t;
        freq *= u_noise_lacunarity;
    }
    return vec3(u_height_scale * sum.x, sum.yz * (u_height_scale * u_inv_noise_scale));
}

// (dh/dx, dh/dz) of the octaves from split s to count c (the per-pixel part; see above):
// lib/noise/octaves.glsl's loop (NOISE_OCTAVE_SUM), started at octave floor(s)
vec2 landscape_grad_above(in vec2 local, in float s, in float count)
{
    vec2 p = local * u_inv_noise_scale;
    float c = min(count, u_noise_octaves);
    int first = int(max(s, 0.0));
    float freq = 1.0;
    for (int i = 0; i < first; ++i) freq *= u_noise_lacunarity;
    vec2 sum = vec2(0.0);
    for (int i = first; i < NOISE_MAX_OCTAVES; ++i) {
        if (float(i) >= c) break;
        NOISE_OCTAVE_BEGIN(i);
        precise vec2 q = p * freq + NOISE_OCTAVE_OFFSET2(i);
        float fi = float(i);       // w_i (one look-up) times the pixel's share of the fade
        float w = noise_octave_weight(i, fi + 1.0)
                * (clamp(c - fi, 0.0, 1.0) - clamp(s - fi, 0.0, 1.0));
        sum += w * noise_octave_term(simplex2_grad(q), freq, LANDSCAPE_ABS != 0).yz;
        freq *= u_noise_lacunarity;
    }
    return sum * (u_height_scale * u_inv_noise_scale);
}
#endif

#endif  // LANDSCAPE_COMMON_GLSL
