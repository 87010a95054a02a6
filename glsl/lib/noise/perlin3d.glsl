// perlin3d.glsl - Perlin gradient noise on the cube lattice: classic (1985) and improved (2002).
// Inputs: vec3 p, any finite value (cells exact for |p| < 2^31; beyond, the cell index wraps mod
//   2^32, and float32 has no fraction left there, so the value is 0 on fully huge points).
// Outputs: float. Range: |perlin3_improved| <= 1.0363538 and |perlin3_classic| <= 1.0449052
//   (the sup over positions of the best-aligned choice from the 12 edge gradients; Perlin's
//   reference scale, not normalised, so with hash back-end 1 and seed 0 - his permutation -
//   perlin3_improved equals his reference value for value; the default pcg hash gives
//   another noise of the same kind).
// Constants: fade 6t^5 - 15t^4 + 10t^3 (Perlin 2002) and 3t^2 - 2t^3 (Perlin 1985); gradients =
//   noise_grad3_dot (Perlin 2002 grad(h & 15)), hashes: hash.glsl. Twin: app/noise/ref_perlin.py.
// Also holds the lattice helpers shared by perlin_periodic.glsl and flow.glsl.
#ifndef NOISE_PERLIN3D_GLSL
#define NOISE_PERLIN3D_GLSL

#include "lib/noise/hash.glsl"

// Signed lattice index of an already floored coordinate, defined for every finite float.
// |pf| < 2^31: int() is exact. Beyond, float32 values are multiples of 256, mod(pf, 2^32) is
// exact and lies in [0, 2^32), where uint() is defined; int(uint) keeps the bits, i.e. the
// two's-complement wrap mod 2^32 (what plain int() of a huge float would leave undefined).
int perlin_cell(in float pf)
{
    return abs(pf) < 2147483648.0 ? int(pf) : int(uint(mod(pf, 4294967296.0)));
}

ivec2 perlin_cell2(in vec2 pf) { return ivec2(perlin_cell(pf.x), perlin_cell(pf.y)); }

ivec3 perlin_cell3(in vec3 pf)
{
    return ivec3(perlin_cell(pf.x), perlin_cell(pf.y), perlin_cell(pf.z));
}

// Fade curves: quintic 6t^5 - 15t^4 + 10t^3 (C2, improved) and cubic 3t^2 - 2t^3 (C1, classic).
vec2 perlin_fade5(in vec2 t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }
vec3 perlin_fade5(in vec3 t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }
vec3 perlin_fade3(in vec3 t) { return t * t * (3.0 - 2.0 * t); }

// Perlin's lerp a + t (b - a) (his reference code's form; exact a at t = 0).
float perlin_lerp(in float t, in float a, in float b) { return a + t * (b - a); }

// Gradient noise in one cube: corner indices i0 (near) and i1 (far, i0 + 1 or a wrapped index),
// f = p - floor(p) in [0, 1)^3, u = fade(f). Blended in Perlin's order: x, then y, then z.
float perlin3_cube(in ivec3 i0, in ivec3 i1, in vec3 f, in vec3 u)
{
    // gradients . offsets at the 8 corners
    vec3 g = f - 1.0;
    uvec4 lo, hi;
    noise_hash3_cube(i0, i1, lo, hi);
    float n000 = noise_grad3_dot(lo.x, vec3(f.x, f.y, f.z));
    float n100 = noise_grad3_dot(lo.y, vec3(g.x, f.y, f.z));
    float n010 = noise_grad3_dot(lo.z, vec3(f.x, g.y, f.z));
    float n110 = noise_grad3_dot(lo.w, vec3(g.x, g.y, f.z));
    float n001 = noise_grad3_dot(hi.x, vec3(f.x, f.y, g.z));
    float n101 = noise_grad3_dot(hi.y, vec3(g.x, f.y, g.z));
    float n011 = noise_grad3_dot(hi.z, vec3(f.x, g.y, g.z));
    float n111 = noise_grad3_dot(hi.w, vec3(g.x, g.y, g.z));
    // trilinear blend with the fade weights
    float y0 = perlin_lerp(u.y, perlin_lerp(u.x, n000, n100), perlin_lerp(u.x, n010, n110));
    float y1 = perlin_lerp(u.y, perlin_lerp(u.x, n001, n101), perlin_lerp(u.x, n011, n111));
    return perlin_lerp(u.z, y0, y1);
}

// Improved Perlin noise (2002): quintic fade. Back-end 1 + seed 0 = Perlin's reference noise().
float perlin3_improved(in vec3 p)
{
    // lattice cell (floor before int: int() truncates toward zero) and position in it
    vec3 pf = floor(p);
    ivec3 i0 = perlin_cell3(pf);
    vec3 f = p - pf;  // exact in float32
    return perlin3_cube(i0, i0 + 1, f, perlin_fade5(f));
}

// Classic Perlin noise (1985 fade 3t^2 - 2t^3) with the same lattice, hashes and gradients.
float perlin3_classic(in vec3 p)
{
    vec3 pf = floor(p);
    ivec3 i0 = perlin_cell3(pf);
    vec3 f = p - pf;
    return perlin3_cube(i0, i0 + 1, f, perlin_fade3(f));
}

#endif  // NOISE_PERLIN3D_GLSL
