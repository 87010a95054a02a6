// simplex3d.glsl - 3D simplex noise and its analytic gradient (Perlin 2001, paper section 2).
// Inputs: vec3 p (any |p| < ~2^24 keeps ~1e-7 local accuracy). Outputs: simplex3 -> float,
// simplex3_grad -> vec4(value, d/dx, d/dy, d/dz). Range: [-1, 1] (bound computed, see SCALE).
// Constants: F3 = 1/3, G3 = 1/6; radius^2 0.5 (nearest simplex boundary: continuous);
// scale 76.8807 = 1 / 0.0130071572, the numerically maximized sum_k t_k^4 max_g (g . x_k) over
// the 12 cube-edge gradients (app/noise/bounds.py). Twin: app/noise/ref_simplex.py.
#ifndef NOISE_SIMPLEX3D_GLSL
#define NOISE_SIMPLEX3D_GLSL

#include "lib/noise/hash.glsl"
#include "lib/noise/simplex_common.glsl"

const float NOISE_SIMPLEX3_SCALE = 76.8807;

// Exact skew: lattice cell and cell-local skewed coordinate u in [0, 1)^3.
void simplex3_skew(in vec3 p, out ivec3 cell, out vec3 u)
{
    // split p = ip + pf exactly; skew the int part in fixed point, the fraction in float
    vec3 pc = clamp(p, -NOISE_MAX_COORD, NOISE_MAX_COORD);
    vec3 ip = floor(pc);
    vec3 pf = pc - ip;
    ivec3 ic = ivec3(ip);
    int whole;
    float frac;
    noise_fixed_mul(ic.x + ic.y + ic.z, NOISE_F3_FIXED, whole, frac);
    vec3 v = pf + (frac + NOISE_F3 * (pf.x + pf.y + pf.z));
    vec3 cv = floor(v);
    cell = ic + ivec3(whole) + ivec3(cv);
    u = v - cv;
}

// The simplex around p: the hashes h[k] of its 4 lattice corners (plus `shift`, see below)
// and the unskewed offsets x[k] from each corner to p.
void simplex3_corners(in vec3 p, in ivec3 shift, out uvec4 h, out vec3 x[4])
{
    // skewed lattice cell and local coordinates
    ivec3 cell;
    vec3 u;
    simplex3_skew(p, cell, u);

    // simplex by magnitude sorting (the paper's Simplex3D). Its printed T = P.xyz >= P.yxz
    // compares z with itself; the comparisons its next two lines need are (x>=y, z>x, y>=z)
    // (P.xzy >= P.yxz, z>x strict so ties follow one total order: x before y before z).
    vec3 T = step(u.yxz, u.xzy);
    T.y = 1.0 - step(u.z, u.x);
    bvec3 o1 = greaterThan(T.xzy, T.yxz);      // the largest axis
    bvec3 o2 = lessThanEqual(T.yxz, T.xzy);    // all but the smallest axis

    // corners cell, cell + o1, cell + o2, cell + 1: hashed together (hash.glsl shares work)
    h = noise_hash3_corners(cell + shift, o1, o2);
    x[0] = u - NOISE_G3 * (u.x + u.y + u.z);
    x[1] = x[0] - vec3(o1) + NOISE_G3;
    x[2] = x[0] - vec3(o2) + 2.0 * NOISE_G3;
    x[3] = x[0] - 1.0 + 3.0 * NOISE_G3;
}

// Value of the field whose lattice is shifted by `shift` cells before hashing (= the noise at
// p + unskew(shift), without rounding a shifted p; curl3 uses three shifts).
float simplex3_shifted(in vec3 p, in ivec3 shift)
{
    uvec4 h;
    vec3 x[4];
    simplex3_corners(p, shift, h, x);
    // falloff t = max(0.5 - |x|^2, 0), sum of t^4 (g . x)
    float n = 0.0;
    for (int k = 0; k < 4; ++k) {
        float t = max(0.5 - dot(x[k], x[k]), 0.0);
        t *= t;
        n += t * t * noise_grad3_dot(h[k], x[k]);
    }
    return NOISE_SIMPLEX3_SCALE * n;
}

// Value and analytic gradient: d/dp [t^4 (g . x)] = t^4 g - 8 t^3 (g . x) x.
float simplex3_shifted_grad(in vec3 p, in ivec3 shift, out vec3 grad)
{
    uvec4 h;
    vec3 x[4];
    simplex3_corners(p, shift, h, x);
    float n = 0.0;
    grad = vec3(0.0);
    for (int k = 0; k < 4; ++k) {
        vec3 g = noise_grad3(h[k]);
        float t = max(0.5 - dot(x[k], x[k]), 0.0);
        float t2 = t * t;
        float gx = dot(g, x[k]);
        n += t2 * t2 * gx;
        grad += (t2 * t2) * g - (8.0 * t2 * t * gx) * x[k];
    }
    grad *= NOISE_SIMPLEX3_SCALE;
    return NOISE_SIMPLEX3_SCALE * n;
}

float simplex3(in vec3 p) { return simplex3_shifted(p, ivec3(0)); }

vec4 simplex3_grad(in vec3 p)
{
    vec3 g;
    float n = simplex3_shifted_grad(p, ivec3(0), g);
    return vec4(n, g);
}

#endif  // NOISE_SIMPLEX3D_GLSL
