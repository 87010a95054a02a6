// perlin_periodic.glsl - tileable improved Perlin noise in 2D and 3D (integer period per axis).
// Inputs: vec2/vec3 p; uniform ivec3 u_noise_period (2D uses .xy). A component >= 1 wraps the
//   lattice indices of that axis mod the period before hashing, so f(p + period e_k) == f(p);
//   a component <= 0 leaves the axis unwrapped (only the hash back-end's own period, 256/289/none).
// Outputs: float. Range: |perlin3_periodic| <= 1.0363538 (as perlin3_improved, which it equals
//   when no axis wraps), |perlin2_periodic| <= 0.70710677 (= float32(sqrt(1/2)); the diagonal
//   gradients of NOISE_GRAD2 all aligned at a cell centre). Reference scale, not normalised.
// Constants: quintic fade (Perlin 2002) - chosen over the 1985 cubic because tiles are used as
//   textures, where C2 shading matters; gradients noise_grad2 / noise_grad3 from hash.glsl.
//   Twin: app/noise/ref_perlin.py.
// Standalone (#define NOISE_STANDALONE, what noisefx.noise.glsl exports): the period is the
//   constant NOISE_PERIOD (an ivec3 constructor) instead of the uniform.
#ifndef NOISE_PERLIN_PERIODIC_GLSL
#define NOISE_PERLIN_PERIODIC_GLSL

#include "lib/noise/hash.glsl"
#include "lib/noise/perlin3d.glsl"

#ifdef NOISE_STANDALONE
#ifndef NOISE_PERIOD
#error "lib/noise/perlin_periodic.glsl: NOISE_STANDALONE needs NOISE_PERIOD (an ivec3)"
#endif
const ivec3 u_noise_period = NOISE_PERIOD;
#elif !defined(NOISE_UNIFORM_PERIOD)
#define NOISE_UNIFORM_PERIOD
uniform ivec3 u_noise_period;  // lattice cells per tile and axis; <= 0: axis not wrapped
#endif

// i mod n in [0, n) for any int i and n >= 1 (GLSL's % is undefined for negative operands).
int perlin_wrap(in int i, in int n)
{
    return i >= 0 ? int(uint(i) % uint(n)) : n - 1 - int(uint(-1 - i) % uint(n));
}

// Near and far corner index of one axis: wrapped into [0, n) when n >= 1, else c and c + 1.
ivec2 perlin_corners(in int c, in int n)
{
    if (n < 1) return ivec2(c, c + 1);
    int i0 = perlin_wrap(c, n);
    return ivec2(i0, i0 + 1 == n ? 0 : i0 + 1);
}

// Improved Perlin 2D on the square lattice, 4 corners with noise_grad2(noise_hash2(corner)).
float perlin2_square(in ivec2 i0, in ivec2 i1, in vec2 f, in vec2 u)
{
    // gradients . offsets at the 4 corners
    vec2 g = f - 1.0;
    float n00 = dot(noise_grad2(noise_hash2(ivec2(i0.x, i0.y))), vec2(f.x, f.y));
    float n10 = dot(noise_grad2(noise_hash2(ivec2(i1.x, i0.y))), vec2(g.x, f.y));
    float n01 = dot(noise_grad2(noise_hash2(ivec2(i0.x, i1.y))), vec2(f.x, g.y));
    float n11 = dot(noise_grad2(noise_hash2(ivec2(i1.x, i1.y))), vec2(g.x, g.y));
    // bilinear blend with the fade weights
    return perlin_lerp(u.y, perlin_lerp(u.x, n00, n10), perlin_lerp(u.x, n01, n11));
}

float perlin2_periodic(in vec2 p)
{
    // lattice cell, then wrap its corner indices per axis
    vec2 pf = floor(p);
    ivec2 c = perlin_cell2(pf);
    ivec2 x = perlin_corners(c.x, u_noise_period.x);
    ivec2 y = perlin_corners(c.y, u_noise_period.y);
    vec2 f = p - pf;
    return perlin2_square(ivec2(x.x, y.x), ivec2(x.y, y.y), f, perlin_fade5(f));
}

float perlin3_periodic(in vec3 p)
{
    // lattice cell, then wrap its corner indices per axis
    vec3 pf = floor(p);
    ivec3 c = perlin_cell3(pf);
    ivec2 x = perlin_corners(c.x, u_noise_period.x);
    ivec2 y = perlin_corners(c.y, u_noise_period.y);
    ivec2 z = perlin_corners(c.z, u_noise_period.z);
    vec3 f = p - pf;
    return perlin3_cube(ivec3(x.x, y.x, z.x), ivec3(x.y, y.y, z.y), f, perlin_fade5(f));
}

#endif  // NOISE_PERLIN_PERIODIC_GLSL
