// occluders.glsl - the scene's solids (up to MAX_OCCLUDERS spheres, boxes and capsules) as one
// signed distance field, for effects that keep out of them (particles, the fire).
// Uniforms (noisefx.passes.solids.occluder_uniforms): u_occluder_count solids; shape
// ids (OCCLUDER_SPHERE/BOX/CAPSULE); centres camera-relative (metres); axes R, world from
// local (columns = local axes, R = Rz Ry Rx of the scene's rotation); params: sphere (r),
// box (half extents), capsule (half length, r).
// Output: occluders_sdf(p) = min over the solids of the signed distance at camera-relative p
// (OCCLUDERS_FAR with none); occluders_normal(p) = its unit gradient (the nearest solid's).
#ifndef LIB_OCCLUDERS_GLSL
#define LIB_OCCLUDERS_GLSL

#include "lib/sdf.glsl"

// The limit and the shape ids come from Python (noisefx.passes.solids.GLSL_DEFINES, given to
// every pass program as defines): nothing here may repeat them.
#if !defined(MAX_OCCLUDERS) || !defined(OCCLUDER_SPHERE) || !defined(OCCLUDER_BOX) || !defined(OCCLUDER_CAPSULE)
#error "lib/occluders.glsl: MAX_OCCLUDERS and OCCLUDER_* come from noisefx.passes.solids"
#endif
const float OCCLUDERS_FAR = 1e30;

uniform int u_occluder_count;
uniform int u_occluder_shape[MAX_OCCLUDERS];
uniform vec3 u_occluder_center[MAX_OCCLUDERS];
uniform mat3 u_occluder_axes[MAX_OCCLUDERS];
uniform vec4 u_occluder_params[MAX_OCCLUDERS];

// camera-relative point -> solid i's local frame: R^T (p - c)
vec3 occluder_local(in int i, in vec3 p)
{
    return (p - u_occluder_center[i]) * u_occluder_axes[i];
}

float occluder_local_sdf(in int i, in vec3 q)
{
    vec4 k = u_occluder_params[i];
    int shape = u_occluder_shape[i];
    if (shape == OCCLUDER_SPHERE) return sdf_sphere(q, k.x);
    if (shape == OCCLUDER_BOX) return sdf_box(q, k.xyz);
    return sdf_capsule(q, k.x, k.y);
}

// unit gradient in the local frame (the outward normal on the surface)
vec3 occluder_local_grad(in int i, in vec3 q)
{
    vec4 k = u_occluder_params[i];
    int shape = u_occluder_shape[i];
    if (shape == OCCLUDER_SPHERE) return sdf_sphere_grad(q);
    if (shape == OCCLUDER_BOX) return sdf_box_grad(q, k.xyz);
    return sdf_capsule_grad(q, k.x);
}

// half extents of solid i's bounding box in its local frame
vec3 occluder_bounds(in int i)
{
    vec4 k = u_occluder_params[i];
    int shape = u_occluder_shape[i];
    if (shape == OCCLUDER_SPHERE) return vec3(k.x);
    if (shape == OCCLUDER_BOX) return k.xyz;
    return vec3(k.x + k.y, k.y, k.y);
}

float occluders_sdf(in vec3 p)
{
    float d = OCCLUDERS_FAR;
    for (int i = 0; i < MAX_OCCLUDERS; ++i) {
        if (i >= u_occluder_count) break;
        d = min(d, occluder_local_sdf(i, occluder_local(i, p)));
    }
    return d;
}

vec3 occluders_normal(in vec3 p)
{
    float d = OCCLUDERS_FAR;
    int nearest = -1;
    for (int i = 0; i < MAX_OCCLUDERS; ++i) {
        if (i >= u_occluder_count) break;
        float di = occluder_local_sdf(i, occluder_local(i, p));
        if (di < d) {
            d = di;
            nearest = i;
        }
    }
    if (nearest < 0) return vec3(0.0, 1.0, 0.0);
    return u_occluder_axes[nearest] * occluder_local_grad(nearest, occluder_local(nearest, p));
}

#endif
