// fractal2d.glsl - turbulence (abs-sum) and fBm (signed sum) of 2D simplex octaves, with
// analytic gradients and a caller-given (level-of-detail) octave count: heightfields h(x, z).
// Inputs: vec2 p; count (fractional, e.g. per vertex/pixel from the distance; the sum uses
// c = min(count, u_noise_octaves)); absolute (turbulence); the NoiseOctaves block
// (lib/noise/octaves.glsl): weights, lacunarity, fractional octave count.
// Outputs: noise_octaves2 / fbm2 / turbulence2 -> float; noise_octaves2_grad / fbm2_grad /
// turbulence2_grad -> vec3(sum, d sum/d p.x, d sum/d p.y) (the .x is the float variant's
// value). Range: turbulence in [0, sum w_i fade_i], fbm in [-sum, +sum] (|w| for negatives).
// Octave i (0 .. NOISE_MAX_OCTAVES - 1, the limit from Python) has frequency f_i = lacunarity^i (accumulated in float32) and weight
// w_i * clamp(c - i, 0, 1): octave floor(c) fades in with fract(c), octaves i >= c are skipped
// (the loop stops). Gradient: sum_i weight_i * f_i * grad simplex2(p * f_i); for turbulence
// sign(n_i) * grad n_i (0 where n_i == 0; |n| has a kink there).
// fbm2, turbulence2 and their _grad variants use count = u_noise_octaves (they pass the limit).
// Constants: none beyond the block. Far origins (#define NOISE_ORIGIN): as fractal.glsl, per
// octave (NOISE_OCTAVE_BEGIN / NOISE_OCTAVE_OFFSET2, lib/noise/octaves.glsl).
// Derivative-damped fBm (Quilez, "noise derivatives"): noise_octaves2_damped[_grad](p, count),
// fbm2_damped[_grad](p): sum_i w_i n_i / (1 + k |d_i|^2), d_i = sum_{j <= i} w_j f_j grad n_j
// (weights with the fade), k = NOISE_DAMPING = 1/8; the _grad variant with the exact gradient
// (the octaves' Hessians,
// noise_simplex2_hessian). Every octave i has its fixed shift (lib/noise/octaves.glsl).
// Twin: app/noise/ref_fractal.py (rounds p * f_i + shift_i to float32 exactly as done here;
// damped_sum, simplex2_hessian).
#ifndef NOISE_FRACTAL2D_GLSL
#define NOISE_FRACTAL2D_GLSL

#include "lib/noise/simplex2d.glsl"
#include "lib/noise/octaves.glsl"

// octave sums over c = min(count, u_noise_octaves) octaves (lib/noise/octaves.glsl's loop)
float noise_octaves2(in vec2 p, in float count, in bool absolute)
{
    float c = min(count, u_noise_octaves);
    float sum = 0.0;
    NOISE_OCTAVE_SUM(sum, vec2, p, c, NOISE_OCTAVE_OFFSET2,
                     noise_octave_term(simplex2(q), absolute));
    return sum;
}

// ... and with the gradient: d/dp n(p * f_i) = f_i * grad n (noise_octave_term's vec3 form)
vec3 noise_octaves2_grad(in vec2 p, in float count, in bool absolute)
{
    float c = min(count, u_noise_octaves);
    vec3 sum = vec3(0.0);
    NOISE_OCTAVE_SUM(sum, vec2, p, c, NOISE_OCTAVE_OFFSET2,
                     noise_octave_term(simplex2_grad(q), freq, absolute));
    return sum;
}

// 2D simplex noise with its gradient and Hessian: returns vec3(value, d/dx, d/dy), `hess` =
// (d2/dx2, d2/dxdy, d2/dy2). Per corner, t = 0.5 - |x|^2 > 0: d2/dx_k dx_l [t^4 (g . x)] =
// -8 t^3 (x_k g_l + g_k x_l) + 48 t^2 (g . x) x_k x_l - 8 t^3 (g . x) delta_kl.
vec3 noise_simplex2_hessian(in vec2 p, out vec3 hess)
{
    ivec2 c[3];
    vec2 x[3];
    simplex2_corners(p, c, x);
    vec3 n = vec3(0.0);
    hess = vec3(0.0);
    for (int k = 0; k < 3; ++k) {
        vec2 g = noise_grad2(noise_hash2(c[k]));
        vec2 xk = x[k];
        float t = max(0.5 - dot(xk, xk), 0.0);
        float t2 = t * t;
        float t3 = t2 * t;
        float gx = dot(g, xk);
        n += vec3(t3 * t * gx, t3 * t * g - (8.0 * t3 * gx) * xk);
        hess += -8.0 * t3 * vec3(2.0 * xk.x * g.x, xk.x * g.y + g.x * xk.y, 2.0 * xk.y * g.y)
              + (48.0 * t2 * gx) * vec3(xk.x * xk.x, xk.x * xk.y, xk.y * xk.y)
              - vec3(8.0 * t3 * gx, 0.0, 8.0 * t3 * gx);
    }
    hess *= NOISE_SIMPLEX2_SCALE;
    return NOISE_SIMPLEX2_SCALE * n;
}

// The damping's strength k in 1 / (1 + k |d|^2): 1/8, so that one octave alone is damped by its
// own slope to ~0.4 on average (E |grad simplex2|^2 = 13.3). Twin: ref_fractal.DAMPING.
const float NOISE_DAMPING = 0.125;

// One octave of the derivative-damped sum (Quilez): d += w f grad n (the plain fBm's gradient so
// far, this octave included), the term n / (1 + k |d|^2) (times w by the loop).
float noise_damped_term(in vec2 q, in float freq, in float w, inout vec2 d)
{
    vec3 n = simplex2_grad(q);
    d += (w * freq) * n.yz;
    return n.x / (1.0 + NOISE_DAMPING * dot(d, d));
}

// ... with its gradient: J += w f^2 H n (the plain sum's Hessian, xx/xy/yy), and
// d/dp [n s] = f s grad n - 2 k n s^2 J d with s = 1 / (1 + k |d|^2).
vec3 noise_damped_term(in vec2 q, in float freq, in float w, inout vec2 d, inout vec3 J)
{
    vec3 h;
    vec3 n = noise_simplex2_hessian(q, h);
    d += (w * freq) * n.yz;
    J += (w * freq * freq) * h;
    float s = 1.0 / (1.0 + NOISE_DAMPING * dot(d, d));
    vec2 jd = vec2(J.x * d.x + J.y * d.y, J.y * d.x + J.z * d.y);
    return vec3(n.x * s, (freq * s) * n.yz - (2.0 * NOISE_DAMPING * n.x * s * s) * jd);
}

// derivative-damped fBm over c = min(count, u_noise_octaves) octaves: steep slopes summed so far
// damp the later octaves (sharp ridges, smooth valleys); |sum| <= sum |w_i| fade_i
float noise_octaves2_damped(in vec2 p, in float count)
{
    float c = min(count, u_noise_octaves);
    float sum = 0.0;
    vec2 d = vec2(0.0);
    NOISE_OCTAVE_SUM(sum, vec2, p, c, NOISE_OCTAVE_OFFSET2,
                     noise_damped_term(q, freq, noise_octave_weight(i, c), d));
    return sum;
}

// ... and its exact gradient: vec3(sum, d/dp.x, d/dp.y)
vec3 noise_octaves2_damped_grad(in vec2 p, in float count)
{
    float c = min(count, u_noise_octaves);
    vec3 sum = vec3(0.0);
    vec2 d = vec2(0.0);
    vec3 J = vec3(0.0);
    NOISE_OCTAVE_SUM(sum, vec2, p, c, NOISE_OCTAVE_OFFSET2,
                     noise_damped_term(q, freq, noise_octave_weight(i, c), d, J));
    return sum;
}

float fbm2_damped(in vec2 p) { return noise_octaves2_damped(p, float(NOISE_MAX_OCTAVES)); }
vec3 fbm2_damped_grad(in vec2 p)
{
    return noise_octaves2_damped_grad(p, float(NOISE_MAX_OCTAVES));
}
float turbulence2(in vec2 p) { return noise_octaves2(p, float(NOISE_MAX_OCTAVES), true); }
float fbm2(in vec2 p) { return noise_octaves2(p, float(NOISE_MAX_OCTAVES), false); }
vec3 turbulence2_grad(in vec2 p) { return noise_octaves2_grad(p, float(NOISE_MAX_OCTAVES), true); }
vec3 fbm2_grad(in vec2 p) { return noise_octaves2_grad(p, float(NOISE_MAX_OCTAVES), false); }

#endif  // NOISE_FRACTAL2D_GLSL
