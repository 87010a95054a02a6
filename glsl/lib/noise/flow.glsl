// flow.glsl - flow noise (Perlin & Neyret 2001): improved Perlin noise whose lattice gradients
//   rotate with time, each at its own rate, so the pattern swirls instead of sliding.
// Inputs: vec2/vec3 p; uniform float u_noise_time = seconds wrapped on the CPU into
//   [0, FLOW_PERIOD) (noisefx.noise.ref_flow.wrap_time, in double): every rate is a whole number of
//   turns per FLOW_PERIOD = 256 s, so the wrap is exact, and float32 keeps 1.5e-5 s resolution.
// Outputs: float, normalised: |flow2| <= 1, |flow3| <= 1 (1/scale = sup over the cell of
//   sum_i w_i |g| |d_i|, reached at the cell centre: |g| sqrt(1/2) in 2D, sqrt(2) sqrt(3/4) in 3D);
//   flow3_grad / flow3_grad_at -> vec4(flow3, its analytic gradient), |d/dx_i| <= 3.2243.
// Constants: rates m/256 turns/s, m = +-(16 + 5k), k = 0..7 (0.39 .. 1.25 rad/s); quintic fade
//   (Perlin 2002); gradients noise_grad2 / noise_grad3 from hash.glsl. Twin: app/noise/ref_flow.py.
// Standalone (#define NOISE_STANDALONE, what noisefx.noise.glsl exports): the time is the macro
//   NOISE_TIME (a float literal, or the caller's own expression, e.g. (u_time)) instead of the
//   uniform.
//
// Per lattice point with hash h: rate index (h >> 4) & 15 (bit 3: sign, bits 0-2: k); 2D: the
// gradient noise_grad2(h) rotates in the plane by the angle a(t); 3D: the edge gradient
// g0 = noise_grad3(h) (|g0| = sqrt 2) rotates within the plane spanned by g0 and
// v = cos(phi) cross(n, g0) + sin(phi) sqrt(2) n, n = the unit axis on which g0 is 0,
// phi = k pi/4 with k = top 2 bits of h * 0x9E3779B1 (so v is perpendicular to g0, |v| = sqrt 2,
// and g(t) = cos(a) g0 + sin(a) v keeps |g| = sqrt 2). At t = 0, flow3 = sqrt(2/3) perlin3_improved.
#ifndef NOISE_FLOW_GLSL
#define NOISE_FLOW_GLSL

#include "lib/noise/hash.glsl"
#include "lib/noise/perlin3d.glsl"

#ifdef NOISE_STANDALONE
#ifndef NOISE_TIME
#error "lib/noise/flow.glsl: NOISE_STANDALONE needs NOISE_TIME (seconds, wrapped to [0, 256))"
#endif
#define u_noise_time NOISE_TIME
#elif !defined(NOISE_UNIFORM_TIME)
#define NOISE_UNIFORM_TIME
uniform float u_noise_time;  // seconds, wrapped to [0, 256) on the CPU
#endif

const float FLOW_TAU = 6.28318530717958647692;      // 2 pi
const float FLOW2_SCALE = 1.41421356237309504880;   // 1 / sqrt(1/2), unit gradients
const float FLOW3_SCALE = 0.81649658092772603273;   // 1 / (sqrt 2 sqrt(3/4)) = sqrt(2/3)
const float FLOW_SQRT2 = 1.41421356237309504880;
const float FLOW_SQRT_HALF = 0.70710678118654752440;

// (cos phi, sin phi) of the 4 rotation planes about g0, phi = k pi / 4
const vec2 FLOW_PLANES[4] = vec2[4](vec2(1.0, 0.0), vec2(FLOW_SQRT_HALF, FLOW_SQRT_HALF),
                                    vec2(0.0, 1.0), vec2(-FLOW_SQRT_HALF, FLOW_SQRT_HALF));

// Signed rotation rate of a lattice point in whole turns per 256 s.
int flow_rate(in uint h)
{
    uint r = (h >> 4u) & 15u;
    int m = 16 + 5 * int(r & 7u);
    return (r & 8u) != 0u ? -m : m;
}

// Rotation angle of a lattice point at `time` seconds, in turns, wrapped to [0, 1):
// the whole seconds contribute (ti m mod 256) / 256 exactly, the fraction tf m / 256 (< 0.2).
// Exact for any time whose whole part fits an int (so time + 256 k gives the same turns).
float flow_turns_at(in uint h, in float time)
{
    int m = flow_rate(h);
    float ti = floor(time);
    float tf = time - ti;
    float whole = float((int(ti) * m) & 255) * (1.0 / 256.0);
    return fract(whole + tf * float(m) * (1.0 / 256.0));
}

float flow_turns(in uint h) { return flow_turns_at(h, u_noise_time); }

vec2 flow_grad2(in uint h)
{
    // rotate the base gradient by a = 2 pi turns, a in [0, 2 pi)
    float a = FLOW_TAU * flow_turns(h);
    float c = cos(a);
    float s = sin(a);
    vec2 g = noise_grad2(h);
    return vec2(c * g.x - s * g.y, s * g.x + c * g.y);
}

vec3 flow_grad3_at(in uint h, in float time)
{
    // base edge gradient and the perpendicular partner spanning its rotation plane
    vec3 g0 = noise_grad3(h);
    vec3 n = vec3(equal(g0, vec3(0.0)));
    vec2 cs = FLOW_PLANES[(h * 0x9E3779B1u) >> 30u];
    vec3 v = cs.x * cross(n, g0) + (cs.y * FLOW_SQRT2) * n;
    // rotate within that plane by a = 2 pi turns, a in [0, 2 pi)
    float a = FLOW_TAU * flow_turns_at(h, time);
    return cos(a) * g0 + sin(a) * v;
}

vec3 flow_grad3(in uint h) { return flow_grad3_at(h, u_noise_time); }

float flow2(in vec2 p)
{
    // lattice cell and position in it
    vec2 pf = floor(p);
    ivec2 i0 = perlin_cell2(pf);
    ivec2 i1 = i0 + 1;
    vec2 f = p - pf;
    vec2 g = f - 1.0;
    vec2 u = perlin_fade5(f);
    // rotated gradients . offsets at the 4 corners
    float n00 = dot(flow_grad2(noise_hash2(ivec2(i0.x, i0.y))), vec2(f.x, f.y));
    float n10 = dot(flow_grad2(noise_hash2(ivec2(i1.x, i0.y))), vec2(g.x, f.y));
    float n01 = dot(flow_grad2(noise_hash2(ivec2(i0.x, i1.y))), vec2(f.x, g.y));
    float n11 = dot(flow_grad2(noise_hash2(ivec2(i1.x, i1.y))), vec2(g.x, g.y));
    // bilinear blend, normalised to |flow2| <= 1
    return FLOW2_SCALE * perlin_lerp(u.y, perlin_lerp(u.x, n00, n10), perlin_lerp(u.x, n01, n11));
}

float flow3(in vec3 p)
{
    // lattice cell and position in it
    vec3 pf = floor(p);
    ivec3 i0 = perlin_cell3(pf);
    ivec3 i1 = i0 + 1;
    vec3 f = p - pf;
    vec3 g = f - 1.0;
    vec3 u = perlin_fade5(f);
    // rotated gradients . offsets at the 8 corners
    uvec4 lo, hi;
    noise_hash3_cube(i0, i1, lo, hi);
    float n000 = dot(flow_grad3(lo.x), vec3(f.x, f.y, f.z));
    float n100 = dot(flow_grad3(lo.y), vec3(g.x, f.y, f.z));
    float n010 = dot(flow_grad3(lo.z), vec3(f.x, g.y, f.z));
    float n110 = dot(flow_grad3(lo.w), vec3(g.x, g.y, f.z));
    float n001 = dot(flow_grad3(hi.x), vec3(f.x, f.y, g.z));
    float n101 = dot(flow_grad3(hi.y), vec3(g.x, f.y, g.z));
    float n011 = dot(flow_grad3(hi.z), vec3(f.x, g.y, g.z));
    float n111 = dot(flow_grad3(hi.w), vec3(g.x, g.y, g.z));
    // trilinear blend, normalised to |flow3| <= 1
    float y0 = perlin_lerp(u.y, perlin_lerp(u.x, n000, n100), perlin_lerp(u.x, n010, n110));
    float y1 = perlin_lerp(u.y, perlin_lerp(u.x, n001, n101), perlin_lerp(u.x, n011, n111));
    return FLOW3_SCALE * perlin_lerp(u.z, y0, y1);
}

// flow3 and its analytic gradient at `time` seconds (any float whose whole part fits an int:
// time + 256 k is the same field), with the lattice shifted by `shift` cells before hashing
// (= flow3 at p + shift, without rounding a shifted point; three shifts give three
// decorrelated potentials, particles/vortex.glsl). Returns vec4(value, d/dx, d/dy, d/dz).
// The value is flow3's arithmetic, in flow3's order. Gradient of the blend
// sum_c W_c(u) (g_c . d_c): the same blend of the corner gradients g_c, plus fade'(f) times
// the blend of the corner values' differences along each axis; fade' = 30 f^2 (f - 1)^2.
vec4 flow3_grad_at(in vec3 p, in float time, in ivec3 shift)
{
    // lattice cell and position in it
    vec3 pf = floor(p);
    ivec3 i0 = perlin_cell3(pf) + shift;
    ivec3 i1 = i0 + 1;
    vec3 f = p - pf;
    vec3 g = f - 1.0;
    vec3 u = perlin_fade5(f);
    vec3 du = 30.0 * f * f * g * g;
    // rotated gradients and gradients . offsets at the 8 corners
    uvec4 lo, hi;
    noise_hash3_cube(i0, i1, lo, hi);
    vec3 g000 = flow_grad3_at(lo.x, time);
    vec3 g100 = flow_grad3_at(lo.y, time);
    vec3 g010 = flow_grad3_at(lo.z, time);
    vec3 g110 = flow_grad3_at(lo.w, time);
    vec3 g001 = flow_grad3_at(hi.x, time);
    vec3 g101 = flow_grad3_at(hi.y, time);
    vec3 g011 = flow_grad3_at(hi.z, time);
    vec3 g111 = flow_grad3_at(hi.w, time);
    float n000 = dot(g000, vec3(f.x, f.y, f.z));
    float n100 = dot(g100, vec3(g.x, f.y, f.z));
    float n010 = dot(g010, vec3(f.x, g.y, f.z));
    float n110 = dot(g110, vec3(g.x, g.y, f.z));
    float n001 = dot(g001, vec3(f.x, f.y, g.z));
    float n101 = dot(g101, vec3(g.x, f.y, g.z));
    float n011 = dot(g011, vec3(f.x, g.y, g.z));
    float n111 = dot(g111, vec3(g.x, g.y, g.z));
    // value: trilinear blend with the fade weights (flow3's order: x, then y, then z)
    float x00 = perlin_lerp(u.x, n000, n100);
    float x10 = perlin_lerp(u.x, n010, n110);
    float x01 = perlin_lerp(u.x, n001, n101);
    float x11 = perlin_lerp(u.x, n011, n111);
    float y0 = perlin_lerp(u.y, x00, x10);
    float y1 = perlin_lerp(u.y, x01, x11);
    float value = perlin_lerp(u.z, y0, y1);
    // gradient: the blended corner gradients ...
    vec3 gy0 = mix(mix(g000, g100, u.x), mix(g010, g110, u.x), u.y);
    vec3 gy1 = mix(mix(g001, g101, u.x), mix(g011, g111, u.x), u.y);
    vec3 grad = mix(gy0, gy1, u.z);
    // ... plus the fade weights' derivatives times the blended differences
    float dx0 = perlin_lerp(u.y, n100 - n000, n110 - n010);
    float dx1 = perlin_lerp(u.y, n101 - n001, n111 - n011);
    grad.x += du.x * perlin_lerp(u.z, dx0, dx1);
    grad.y += du.y * perlin_lerp(u.z, x10 - x00, x11 - x01);
    grad.z += du.z * (y1 - y0);
    return FLOW3_SCALE * vec4(value, grad);
}

// flow3 and its gradient at u_noise_time, unshifted: flow3_grad(p).x == flow3(p).
vec4 flow3_grad(in vec3 p) { return flow3_grad_at(p, u_noise_time, ivec3(0)); }

#endif  // NOISE_FLOW_GLSL
