// sdf.glsl - signed distances of the occluder shapes in their local frame, and their gradients.
// Inputs: p, a local point (metres); sphere radius r; box half extents h; capsule: half length
// hl of its segment along local x, radius r. Output: distance (< 0 inside; exact outside and
// inside) or its unit gradient (the outward normal on the surface; at the centre or on the
// capsule's segment, where it is undefined, +y). Float64 twins: app/passes/solids.py.
// Box and capsule distances after Inigo Quilez ("distance functions").
#ifndef LIB_SDF_GLSL
#define LIB_SDF_GLSL

float sdf_sphere(in vec3 p, in float r)
{
    return length(p) - r;
}

float sdf_box(in vec3 p, in vec3 h)
{
    vec3 q = abs(p) - h;
    return length(max(q, 0.0)) + min(max(q.x, max(q.y, q.z)), 0.0);
}

// p minus its closest point on the segment x in [-hl, hl], y = z = 0
vec3 sdf_segment_offset(in vec3 p, in float hl)
{
    return vec3(p.x - clamp(p.x, -hl, hl), p.y, p.z);
}

float sdf_capsule(in vec3 p, in float hl, in float r)
{
    return length(sdf_segment_offset(p, hl)) - r;
}

vec3 sdf_unit_or_up(in vec3 v)
{
    float n = length(v);
    return n > 0.0 ? v / n : vec3(0.0, 1.0, 0.0);
}

// sign with sign(0) = +1
vec3 sdf_sign(in vec3 p)
{
    return mix(vec3(1.0), vec3(-1.0), lessThan(p, vec3(0.0)));
}

vec3 sdf_sphere_grad(in vec3 p)
{
    return sdf_unit_or_up(p);
}

// outside: towards the nearest point of the box; inside: the nearest face (first axis on ties)
vec3 sdf_box_grad(in vec3 p, in vec3 h)
{
    vec3 q = abs(p) - h;
    float m = max(q.x, max(q.y, q.z));
    if (m > 0.0) {
        return sdf_unit_or_up(max(q, 0.0)) * sdf_sign(p);
    }
    vec3 s = sdf_sign(p);
    if (q.x >= q.y && q.x >= q.z) return vec3(s.x, 0.0, 0.0);
    if (q.y >= q.z) return vec3(0.0, s.y, 0.0);
    return vec3(0.0, 0.0, s.z);
}

vec3 sdf_capsule_grad(in vec3 p, in float hl)
{
    return sdf_unit_or_up(sdf_segment_offset(p, hl));
}

#endif
