#version 430 core
// particles/voxel_march.frag - the voxelized particles' ray march (paper section 5), after
// glsl/fire/march.glsl: the view ray between its entry into the marched box (or the camera)
// and its exit (or the opaque surface from the depth copy, the last step shortened onto it),
// in segments of u_step metres, each sampled once (jittered by interleaved gradient noise of
// the pixel) in the trilinearly filtered volume (sigma * colour, sigma) and integrated exactly
// for piecewise-constant density (Hillaire 2015, as the fire):
//   L += T * c * (1 - exp(-tau)),  T *= exp(-tau),  tau = sigma * len,  c = u_emission rgb / sigma
// Samples in bricks the resolve left unmarked (no density within their lookups' reach) are
// skipped: the march jumps to the first step whose sample lies beyond the brick, so the
// samples it takes, and the image, are those of the full march.
// Out: premultiplied (L, 1 - T) in linear HDR.
#include "lib/depth.glsl"

flat in vec3 v_box_lo;
flat in vec3 v_box_hi;
in vec3 v_rel;
out vec4 f_color;

uniform sampler3D u_volume;         // RGBA32F (sigma * colour, sigma), linear, clamped
uniform usampler3D u_bricks;        // R8UI, 1 where a brick's samples can see density
uniform sampler2D u_depth_copy;
uniform vec3 u_forward;             // camera forward (camera-relative, unit)
uniform vec3 u_camera_grid;         // (camera - grid corner) / h: grid coordinates (float64)
uniform vec3 u_inv_h;               // 1 / voxel size, 1/m
uniform vec3 u_inv_cells;
uniform float u_step;               // metres
uniform float u_emission;

#ifndef VOXEL_BRICK                 // voxels per brick edge: noisefx.effects.particles.limits
#error "particles/voxel_march.frag: VOXEL_BRICK comes from noisefx.effects.particles.limits"
#endif

#ifndef VOXEL_MAX_SAMPLES
#error "particles/voxel_march.frag: VOXEL_MAX_SAMPLES comes from noisefx.effects.particles.limits"
#endif

// the box [lo, hi] (grid coordinates) along o + s dg: (entry, exit), entry clamped to 0 (the
// camera inside); as fire_box in glsl/fire/march.glsl
vec2 voxel_box(in vec3 o, in vec3 dg)
{
    vec3 safe = mix(dg, vec3(1e-30), lessThan(abs(dg), vec3(1e-30)));
    vec3 inv = 1.0 / safe;
    vec3 t0 = (v_box_lo - o) * inv;
    vec3 t1 = (v_box_hi - o) * inv;
    vec3 lo = min(t0, t1);
    vec3 hi = max(t0, t1);
    return vec2(max(max(lo.x, lo.y), max(lo.z, 0.0)), min(min(hi.x, hi.y), hi.z));
}

void main()
{
    vec3 d = normalize(v_rel);
    vec3 o = u_camera_grid;
    vec3 dg = d * u_inv_h;                                  // grid units per metre
    vec2 span = voxel_box(o, dg);
    float depth = texelFetch(u_depth_copy, ivec2(gl_FragCoord.xy), 0).r;
    float s_end = min(span.y, depth_distance(depth) / max(dot(d, u_forward), 1e-6));
    if (!(s_end > span.x)) discard;
    float step_len = u_step;
    float n = ceil((s_end - span.x) / step_len);
    if (n > float(VOXEL_MAX_SAMPLES)) {         // bounded work: longer steps, same integral
        n = float(VOXEL_MAX_SAMPLES);
        step_len = (s_end - span.x) / n;
    }
    vec2 px = floor(gl_FragCoord.xy);
    float j = fract(52.9829189 * fract(dot(px, vec2(0.06711056, 0.00583715))));
    vec3 light = vec3(0.0);
    float trans = 1.0;
    int count = int(n);
    vec3 inv_dg = 1.0 / mix(dg, vec3(1e-30), lessThan(abs(dg), vec3(1e-30)));
    vec3 brick_max = vec3(textureSize(u_bricks, 0) - 1);
    for (int k = 0; k < count; ++k) {
        float a = span.x + float(k) * step_len;
        float len = min(step_len, s_end - a);
        vec3 g = o + (a + j * len) * dg;
        vec3 brick = clamp(floor(g * (1.0 / float(VOXEL_BRICK))), vec3(0.0), brick_max);
        if (texelFetch(u_bricks, ivec3(brick), 0).r == 0u) {
            // leave the brick: its far faces along the ray, the first step sampled beyond
            vec3 far = (brick + step(0.0, dg)) * float(VOXEL_BRICK);
            vec3 t = (far - o) * inv_dg;
            float s_exit = min(min(t.x, t.y), t.z);
            // (less 1e-3: rounding may revisit a sample in this brick, never skip one beyond)
            k = max(k, int(ceil((s_exit - span.x) / step_len - j - 1e-3)) - 1);
            continue;
        }
        vec4 texel = texture(u_volume, g * u_inv_cells);
        if (texel.a <= 0.0) continue;
        float e = exp(-texel.a * len);
        light += trans * (u_emission / texel.a) * texel.rgb * (1.0 - e);
        trans *= e;
        if (trans < 1e-4) break;
    }
    f_color = vec4(light, 1.0 - trans);
}
