#version 410 core
// Occluders: the exact surface of solid v_index where this pixel's view ray meets it (ray cast
// in the solid's local frame: lib/ray_shapes.glsl), its depth written as the host's convention
// wants (DEPTH_REVERSED 1: reversed-Z with clip control zero-to-one, window depth = NDC z; 0:
// GL's standard 0.5 NDC z + 0.5), shaded Lambert with the sun, a hemispheric sky light and the
// scene's point lights (POINT_LIGHTS > 0 only). From inside a solid the ray shows its inner
// wall (normal facing the camera). A miss, or a hit outside the near..far range, discards.
// Out: linear HDR radiance (the host's output step tone-maps).
#include "lib/occluders.glsl"
#include "lib/ray_shapes.glsl"
#include "lib/point_lights.glsl"

#ifndef DEPTH_REVERSED
#error "occluders/occluders.frag: DEPTH_REVERSED comes from noisefx.gl.depth.DepthConvention.define"
#endif

in vec3 v_rel;
flat in int v_index;
out vec4 f_color;

uniform mat4 u_view_projection;                  // camera-relative
uniform vec3 u_sun_direction;                    // unit, towards the sun
uniform vec3 u_sun_color;                        // linear, x intensity
uniform float u_ambient;
uniform vec3 u_occluder_color[MAX_OCCLUDERS];    // linear albedo

void main()
{
    int i = v_index;
    vec3 dir = normalize(v_rel);                   // the camera sits at the origin
    vec3 o = occluder_local(i, vec3(0.0));
    vec3 d = dir * u_occluder_axes[i];             // R^T dir
    vec4 k = u_occluder_params[i];
    int shape = u_occluder_shape[i];
    vec2 t = shape == OCCLUDER_SPHERE ? ray_sphere(o, d, k.x)
           : shape == OCCLUDER_BOX ? ray_box(o, d, k.xyz)
           : ray_capsule(o, d, k.x, k.y);
    if (t.x > t.y || t.y <= 0.0) discard;         // missed, or the solid is behind
    bool inside = t.x <= 0.0;
    float th = inside ? t.y : t.x;

    // depth of the hit, clipped to near..far like rasterized geometry
    vec3 hit = th * dir;
    vec4 clip = u_view_projection * vec4(hit, 1.0);
    float ndc = clip.z / clip.w;
#if DEPTH_REVERSED
    float depth = ndc;
#else
    float depth = 0.5 * ndc + 0.5;
#endif
    if (clip.w <= 0.0 || depth < 0.0 || depth > 1.0) discard;
    gl_FragDepth = depth;

    vec3 n = u_occluder_axes[i] * occluder_local_grad(i, o + th * d);
    if (inside) n = -n;

    vec3 albedo = u_occluder_color[i];
    vec3 light = u_sun_color * max(dot(n, u_sun_direction), 0.0)
               + vec3(u_ambient * (0.7 + 0.3 * n.y))
               + point_lights_diffuse(hit, n);
    f_color = vec4(albedo * light, 1.0);
}
