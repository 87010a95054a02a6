// simplex2d.glsl - 2D simplex noise (Perlin 2001) on the skewed triangle lattice, and its
// analytic gradient.
// Input: vec2 p (|p| < ~2^24 keeps ~1e-7 local accuracy). Outputs: simplex2 -> float,
// simplex2_grad -> vec3(value, d/dx, d/dy) (value bit-identical to simplex2's). Range: [-1, 1].
// Constants: F2 = (sqrt(3) - 1)/2, G2 = (3 - sqrt(3))/6; radius^2 0.5 (continuous);
// scale 99.2043 = 1 / 0.0100802045, the numerically maximized sum_k t_k^4 max_g (g . x_k) over
// the 16 unit gradients of noise_grad2 (app/noise/bounds.py). Twin: app/noise/ref_simplex.py.
#ifndef NOISE_SIMPLEX2D_GLSL
#define NOISE_SIMPLEX2D_GLSL

#include "lib/noise/hash.glsl"
#include "lib/noise/simplex_common.glsl"

const float NOISE_SIMPLEX2_SCALE = 99.2043;

float simplex2_corner(in ivec2 c, in vec2 x)
{
    float t = max(0.5 - dot(x, x), 0.0);
    t *= t;
    return t * t * dot(noise_grad2(noise_hash2(c)), x);
}

float simplex2(in vec2 p)
{
    // exact skew: p = ip + pf, int part skewed in fixed point
    vec2 pc = clamp(p, -NOISE_MAX_COORD, NOISE_MAX_COORD);
    vec2 ip = floor(pc);
    vec2 pf = pc - ip;
    ivec2 ic = ivec2(ip);
    int whole;
    float frac;
    noise_fixed_mul(ic.x + ic.y, NOISE_F2_FIXED, whole, frac);
    vec2 v = pf + (frac + NOISE_F2 * (pf.x + pf.y));
    vec2 cv = floor(v);
    ivec2 cell = ic + ivec2(whole) + ivec2(cv);
    vec2 u = v - cv;

    // triangle by magnitude sorting (x wins ties)
    vec2 o1 = u.x >= u.y ? vec2(1.0, 0.0) : vec2(0.0, 1.0);

    // unskewed corner offsets
    vec2 x0 = u - NOISE_G2 * (u.x + u.y);
    vec2 x1 = x0 - o1 + NOISE_G2;
    vec2 x2 = x0 - 1.0 + 2.0 * NOISE_G2;

    // gradients, falloff and sum
    float n = simplex2_corner(cell, x0) + simplex2_corner(cell + ivec2(o1), x1)
            + simplex2_corner(cell + 1, x2);
    return NOISE_SIMPLEX2_SCALE * n;
}

// The triangle around p: its 3 lattice corners c[k] and the unskewed offsets x[k] from them to
// p. The same statements as simplex2's, which keeps its own copy: routing simplex2 through this
// helper changed ~7 % of its float32 results by an ulp on llvmpipe (it stays bit-identical).
void simplex2_corners(in vec2 p, out ivec2 c[3], out vec2 x[3])
{
    vec2 pc = clamp(p, -NOISE_MAX_COORD, NOISE_MAX_COORD);
    vec2 ip = floor(pc);
    vec2 pf = pc - ip;
    ivec2 ic = ivec2(ip);
    int whole;
    float frac;
    noise_fixed_mul(ic.x + ic.y, NOISE_F2_FIXED, whole, frac);
    vec2 v = pf + (frac + NOISE_F2 * (pf.x + pf.y));
    vec2 cv = floor(v);
    ivec2 cell = ic + ivec2(whole) + ivec2(cv);
    vec2 u = v - cv;
    vec2 o1 = u.x >= u.y ? vec2(1.0, 0.0) : vec2(0.0, 1.0);
    c[0] = cell;
    c[1] = cell + ivec2(o1);
    c[2] = cell + 1;
    x[0] = u - NOISE_G2 * (u.x + u.y);
    x[1] = x[0] - o1 + NOISE_G2;
    x[2] = x[0] - 1.0 + 2.0 * NOISE_G2;
}

// Value and analytic gradient: d/dp [t^4 (g . x)] = t^4 g - 8 t^3 (g . x) x. The value is
// simplex2(p) itself (bit for bit: tested); the compiler shares the skew, hashes and falloffs.
vec3 simplex2_grad(in vec2 p)
{
    float n = simplex2(p);
    ivec2 c[3];
    vec2 x[3];
    simplex2_corners(p, c, x);
    vec2 grad = vec2(0.0);
    for (int k = 0; k < 3; ++k) {
        vec2 g = noise_grad2(noise_hash2(c[k]));
        float t = max(0.5 - dot(x[k], x[k]), 0.0);
        float t2 = t * t;
        grad += (t2 * t2) * g - (8.0 * t2 * t * dot(g, x[k])) * x[k];
    }
    return vec3(n, NOISE_SIMPLEX2_SCALE * grad);
}

#endif  // NOISE_SIMPLEX2D_GLSL
