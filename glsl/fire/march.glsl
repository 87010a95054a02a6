// fire/march.glsl - the fire unit's ray march (fragment stage).
// March the view ray between its entry into and exit from the unit's box (and the
// opaque surface behind, from the depth copy), offset each sample's profile lookup by
// turbulence, and integrate emission-absorption exactly per step (Hillaire 2015):
//   L += T * rgb * (1 - exp(-tau)),  T *= exp(-tau),  tau = density * alpha * len / H
// (emission S = sigma * rgb, so S (1 - e^-tau) / sigma), or (FIRE_ADDITIVE) emission only,
// L += rgb * tau, like the NVIDIA sample. Segment k = [s_in + k step, min(s_in + (k+1) step,
// s_end)], its sample at a_k + j len_k (j: the ray's jitter, 0.5 without). FIRE_ADAPTIVE: s_end
// stops at the occluder, so the last segment ends on its surface, shortened; otherwise the
// march stops at the first sample behind it (the sample's banding). Out: premultiplied
// (L, 1 - T) in linear HDR. Twin: app/effects/fire/twin/march.py.
// Included by fire/fire.frag after the fire_turbulence(p) it picks, so only the chosen noise is
// compiled.
#include "lib/depth.glsl"

in vec3 v_rel;
out vec4 f_color;

uniform sampler2D u_depth_copy;
uniform sampler2D u_profile;        // RGBA32F, linear colour + density, row 0 = the base
uniform sampler2D u_occupancy;      // R32F, nearest: 0 where no lookup can be dense
                                    // (app/effects/fire/occupancy.py)
uniform vec3 u_forward;             // camera forward (camera-relative, unit)
uniform mat3 u_rotation;            // local -> world
uniform vec3 u_origin_local;        // R^T (camera - base) / H (float64 on the CPU)
uniform float u_height;             // H, metres
uniform float u_width;              // radius / H
uniform float u_box_width;          // half side of the marched box / H (<= u_width: the
                                    // profile's non-empty radius)
uniform float u_step;               // metres
uniform float u_density;
uniform float u_roughness;
uniform float u_intensity;
uniform float u_inv_scale;          // 1 / noise scale (metres)
uniform float u_jitter_shift;       // per-frame pixel shift of the jitter pattern (0: fixed)

#ifndef FIRE_MAX_SAMPLES
#error "fire/march.glsl: FIRE_MAX_SAMPLES comes from noisefx.effects.fire.settings.MAX_SAMPLES"
#endif

// interleaved gradient noise (Jimenez 2014): [0, 1), stratified over neighbouring pixels
float fire_jitter()
{
#ifdef FIRE_JITTER
    vec2 px = floor(gl_FragCoord.xy) + u_jitter_shift;
    return fract(52.9829189 * fract(dot(px, vec2(0.06711056, 0.00583715))));
#else
    return 0.5;
#endif
}

// the box [-b, b] x [0, 1] x [-b, b] (b = u_box_width) along o + s dl: (entry, exit), entry
// clamped to 0 (the camera inside)
vec2 fire_box(in vec3 o, in vec3 dl)
{
    vec3 safe = mix(dl, vec3(1e-30), lessThan(abs(dl), vec3(1e-30)));
    vec3 inv = 1.0 / safe;
    vec3 t0 = (vec3(-u_box_width, 0.0, -u_box_width) - o) * inv;
    vec3 t1 = (vec3(u_box_width, 1.0, u_box_width) - o) * inv;
    vec3 lo = min(t0, t1);
    vec3 hi = max(t0, t1);
    return vec2(max(max(lo.x, lo.y), max(lo.z, 0.0)), min(min(hi.x, hi.y), hi.z));
}

void main()
{
    vec3 d = normalize(v_rel);
    vec3 o = u_origin_local;
    vec3 dl = (transpose(u_rotation) * d) / u_height;      // local units per metre
    vec2 span = fire_box(o, dl);
    float depth = texelFetch(u_depth_copy, ivec2(gl_FragCoord.xy), 0).r;
    float s_occ = depth_distance(depth) / max(dot(d, u_forward), 1e-6);
#ifdef FIRE_ADAPTIVE
    float s_end = min(span.y, s_occ);
#else
    float s_end = span.y;
#endif
    if (!(s_end > span.x)) discard;
    float step_len = u_step;
    float n = ceil((s_end - span.x) / step_len);
    if (n > float(FIRE_MAX_SAMPLES)) {          // bounded work: longer steps, same integral
        n = float(FIRE_MAX_SAMPLES);
        step_len = (s_end - span.x) / n;
    }
    float j = fire_jitter();
    vec3 light = vec3(0.0);
    float trans = 1.0;
    int count = int(n);
    for (int k = 0; k < count; ++k) {
        float a = span.x + float(k) * step_len;
        float len = min(step_len, s_end - a);
        float s = a + j * len;
#ifndef FIRE_ADAPTIVE
        if (s >= s_occ) break;
#endif
        vec3 q = o + s * dl;
        float rho = length(q.xz) / u_width;
        if (rho > 1.0) continue;                // outside the revolved profile: empty
        if (texture(u_occupancy, vec2(rho, q.y)).r == 0.0) continue;   // empty for any noise
        float turb = fire_turbulence((s * d) * u_inv_scale);
        float v = q.y - u_roughness * turb * sqrt(max(q.y, 0.0));
        if (v > 1.0) continue;
        vec4 texel = texture(u_profile, vec2(rho, max(v, 0.0)));
        float tau = u_density * texel.a * len / u_height;
        vec3 rgb = u_intensity * texel.rgb;
#ifdef FIRE_ADDITIVE
        light += rgb * tau;
#else
        float e = exp(-tau);
        light += trans * rgb * (1.0 - e);
        trans *= e;
        if (trans < 1e-4) break;
#endif
    }
    f_color = vec4(light, 1.0 - trans);
}
