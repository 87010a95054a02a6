// ray_shapes.glsl - where a ray enters and leaves an occluder shape, in the shape's local frame.
// Inputs: ray origin o and unit direction d (local frame, metres); the shape parameters as in
// lib/sdf.glsl. Output: vec2(t_near, t_far) along d; a miss returns t_near > t_far
// (RAY_MISS); t_near < 0 < t_far: the origin is inside. Float64 twins:
// app/passes/solids.py (local_ray).
#ifndef LIB_RAY_SHAPES_GLSL
#define LIB_RAY_SHAPES_GLSL

const vec2 RAY_MISS = vec2(1.0, -1.0);

vec2 ray_sphere(in vec3 o, in vec3 d, in float r)
{
    float b = dot(o, d);
    float h = b * b - (dot(o, o) - r * r);
    if (h < 0.0) return RAY_MISS;
    h = sqrt(h);
    return vec2(-b - h, -b + h);
}

// slab test; zero direction components are replaced by 1e-20 (no 0 * inf)
vec2 ray_box(in vec3 o, in vec3 d, in vec3 h)
{
    vec3 safe = mix(d, vec3(1e-20), lessThan(abs(d), vec3(1e-20)));
    vec3 t1 = (-h - o) / safe;
    vec3 t2 = (h - o) / safe;
    vec3 lo = min(t1, t2);
    vec3 hi = max(t1, t2);
    vec2 t = vec2(max(lo.x, max(lo.y, lo.z)), min(hi.x, min(hi.y, hi.z)));
    return t.x > t.y ? RAY_MISS : t;
}

// the capsule (segment x in [-hl, hl], radius r) is convex and the union of two balls and a
// finite cylinder: the ray's interval through it is the hull of the pieces' intervals
vec2 ray_capsule(in vec3 o, in vec3 d, in float hl, in float r)
{
    vec2 a = ray_sphere(o - vec3(hl, 0.0, 0.0), d, r);
    vec2 b = ray_sphere(o + vec3(hl, 0.0, 0.0), d, r);
    vec2 t = vec2(1e30, -1e30);
    if (a.x <= a.y) t = vec2(min(t.x, a.x), max(t.y, a.y));
    if (b.x <= b.y) t = vec2(min(t.x, b.x), max(t.y, b.y));
    // cylinder y^2 + z^2 <= r^2 cut by the slab |x| <= hl
    float qa = dot(d.yz, d.yz);
    float qb = dot(o.yz, d.yz);
    float qh = qb * qb - qa * (dot(o.yz, o.yz) - r * r);
    if (qa > 0.0 && qh >= 0.0) {
        qh = sqrt(qh);
        float dx = abs(d.x) < 1e-20 ? 1e-20 : d.x;
        float x1 = (-hl - o.x) / dx;
        float x2 = (hl - o.x) / dx;
        vec2 c = vec2(max((-qb - qh) / qa, min(x1, x2)), min((-qb + qh) / qa, max(x1, x2)));
        if (c.x <= c.y) t = vec2(min(t.x, c.x), max(t.y, c.y));
    }
    return t.x > t.y ? RAY_MISS : t;
}

#endif
