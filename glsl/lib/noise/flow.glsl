// flow.glsl - flow noise (Perlin & Neyret 2001): improved Perlin noise whose lattice gradients
//   rotate with time, each at its own rate, so the pattern swirls instead of sliding.
// Inputs: vec2/vec3 p; uniform float u_noise_time = seconds wrapped on the CPU into
//   [0, FLOW_PERIOD) (app.noise.ref_flow.wrap_time, in double): every rate is a whole number of
//   turns per FLOW_PERIOD = 256 s, so the wrap is exact, and float32 keeps 1.5e-5 s resolution.
// Outputs: float, normalised: |flow2| <= 1, |flow3| <= 1 (1/scale = sup over the cell of
//   sum_i w_i |g| |d_i|, reached at the cell centre: |g| sqrt(1/2) in 2D, sqrt(2) sqrt(3/4) in 3D).
// Constants: rates m/256 turns/s, m = +-(16 + 5k), k = 0..7 (0.39 .. 1.25 rad/s); quintic fade
//   (Perlin 2002); gradients noise_grad2 / noise_grad3 from hash.glsl. Twin: app/noise/ref_flow.py.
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

#ifndef NOISE_UNIFORM_TIME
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

// Rotation angle of a lattice point at u_noise_time, in turns, wrapped to [0, 1):
// the whole seconds contribute (ti m mod 256) / 256 exactly, the fraction tf m / 256 (< 0.2).
float flow_turns(in uint h)
{
    int m = flow_rate(h);
    float ti = floor(u_noise_time);
    float tf = u_noise_time - ti;
    float whole = float((int(ti) * m) & 255) * (1.0 / 256.0);
    return fract(whole + tf * float(m) * (1.0 / 256.0));
}

vec2 flow_grad2(in uint h)
{
    // rotate the base gradient by a = 2 pi turns, a in [0, 2 pi)
    float a = FLOW_TAU * flow_turns(h);
    float c = cos(a);
    float s = sin(a);
    vec2 g = noise_grad2(h);
    return vec2(c * g.x - s * g.y, s * g.x + c * g.y);
}

vec3 flow_grad3(in uint h)
{
    // base edge gradient and the perpendicular partner spanning its rotation plane
    vec3 g0 = noise_grad3(h);
    vec3 n = vec3(equal(g0, vec3(0.0)));
    vec2 cs = FLOW_PLANES[(h * 0x9E3779B1u) >> 30u];
    vec3 v = cs.x * cross(n, g0) + (cs.y * FLOW_SQRT2) * n;
    // rotate within that plane by a = 2 pi turns, a in [0, 2 pi)
    float a = FLOW_TAU * flow_turns(h);
    return cos(a) * g0 + sin(a) * v;
}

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

#endif  // NOISE_FLOW_GLSL
