// simplex4d.glsl - 4D simplex noise and its analytic gradient (Perlin 2001, Gustavson's ranks).
// Input: vec4 p (|p| < ~2^24 keeps ~1e-7 local accuracy; time as w is wrapped on the CPU).
// Outputs: simplex4 -> float; simplex4_grad(p, out grad) -> value, grad = the 4 derivatives.
// Range: [-1, 1]. Constants: F4 = (sqrt(5) - 1)/4, G4 = (5 - sqrt(5))/20; radius^2 0.5
// (continuous); scale 62.7777 = 1 / 0.0159292215, the numerically maximized
// sum_k t_k^4 max_g (g . x_k) over the 32 4-cube edges (app/noise/bounds.py).
// Twin: app/noise/ref_simplex.py.
#ifndef NOISE_SIMPLEX4D_GLSL
#define NOISE_SIMPLEX4D_GLSL

#include "lib/noise/hash.glsl"
#include "lib/noise/simplex_common.glsl"

const float NOISE_SIMPLEX4_SCALE = 62.7777;

// The simplex around p: its 5 lattice corners c[k] and the unskewed offsets x[k] to p.
void simplex4_corners(in vec4 p, out ivec4 c[5], out vec4 x[5])
{
    // exact skew: p = ip + pf, int part skewed in fixed point
    vec4 pc = clamp(p, -NOISE_MAX_COORD, NOISE_MAX_COORD);
    vec4 ip = floor(pc);
    vec4 pf = pc - ip;
    ivec4 ic = ivec4(ip);
    int whole;
    float frac;
    noise_fixed_mul(ic.x + ic.y + ic.z + ic.w, NOISE_F4_FIXED, whole, frac);
    vec4 v = pf + (frac + NOISE_F4 * (pf.x + pf.y + pf.z + pf.w));
    vec4 cv = floor(v);
    ivec4 cell = ic + ivec4(whole) + ivec4(cv);
    vec4 u = v - cv;

    // simplex by magnitude ranks: rank = how many axes each axis beats (lower axis wins ties)
    vec3 xw = step(u.yzw, u.xxx);                  // x >= y, x >= z, x >= w
    vec2 yw = step(u.zw, u.yy);                    // y >= z, y >= w
    float zw = step(u.w, u.z);                     // z >= w
    vec4 rank = vec4(xw.x + xw.y + xw.z, 1.0 - xw.x, 1.0 - xw.y, 1.0 - xw.z);
    rank.y += yw.x + yw.y;
    rank.zw += 1.0 - yw;
    rank.z += zw;
    rank.w += 1.0 - zw;
    vec4 o1 = step(2.5, rank);                     // corner k has 1 on the k largest axes
    vec4 o2 = step(1.5, rank);
    vec4 o3 = step(0.5, rank);

    // lattice corners and unskewed offsets to them
    c[0] = cell;
    c[1] = cell + ivec4(o1);
    c[2] = cell + ivec4(o2);
    c[3] = cell + ivec4(o3);
    c[4] = cell + 1;
    x[0] = u - NOISE_G4 * (u.x + u.y + u.z + u.w);
    x[1] = x[0] - o1 + NOISE_G4;
    x[2] = x[0] - o2 + 2.0 * NOISE_G4;
    x[3] = x[0] - o3 + 3.0 * NOISE_G4;
    x[4] = x[0] - 1.0 + 4.0 * NOISE_G4;
}

float simplex4(in vec4 p)
{
    ivec4 c[5];
    vec4 x[5];
    simplex4_corners(p, c, x);
    // gradients, falloff t = max(0.5 - |x|^2, 0), sum of t^4 (g . x)
    float n = 0.0;
    for (int k = 0; k < 5; ++k) {
        float t = max(0.5 - dot(x[k], x[k]), 0.0);
        t *= t;
        n += t * t * dot(noise_grad4(noise_hash4(c[k])), x[k]);
    }
    return NOISE_SIMPLEX4_SCALE * n;
}

// Value and analytic gradient: d/dp [t^4 (g . x)] = t^4 g - 8 t^3 (g . x) x.
float simplex4_grad(in vec4 p, out vec4 grad)
{
    ivec4 c[5];
    vec4 x[5];
    simplex4_corners(p, c, x);
    float n = 0.0;
    grad = vec4(0.0);
    for (int k = 0; k < 5; ++k) {
        vec4 g = noise_grad4(noise_hash4(c[k]));
        float t = max(0.5 - dot(x[k], x[k]), 0.0);
        float t2 = t * t;
        float gx = dot(g, x[k]);
        n += t2 * t2 * gx;
        grad += (t2 * t2) * g - (8.0 * t2 * t * gx) * x[k];
    }
    grad *= NOISE_SIMPLEX4_SCALE;
    return NOISE_SIMPLEX4_SCALE * n;
}

#endif  // NOISE_SIMPLEX4D_GLSL
