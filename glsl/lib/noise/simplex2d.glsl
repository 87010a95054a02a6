// simplex2d.glsl - 2D simplex noise (Perlin 2001) on the skewed triangle lattice.
// Input: vec2 p (|p| < ~2^24 keeps ~1e-7 local accuracy). Output: float. Range: [-1, 1].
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

#endif  // NOISE_SIMPLEX2D_GLSL
