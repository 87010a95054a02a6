#version 410 core
// sample.frag - evaluates one registry noise function at NOISE_PACK points per texel
// (app/noise/sampler.py, app/noise/grid.py).
// Input: u_points (float32, texelFetch only), each row CHUNK_WIDTH points in numpy's (N, dim)
// row order (the sampler uploads the array as it is): NOISE_PACK 1 a NOISE_DIM-component
// texture, one point per texel; NOISE_PACK 4 RGBA32F, NOISE_DIM texels per 4 points
// (point-major: float k * NOISE_DIM + c of the texels is coordinate c of point k), see
// noise_points. Or with NOISE_GRID the grid point u_grid_start + (column, row) * u_grid_step
// (no input texture).
// Output: o_value (RGBA32F). NOISE_PACK 1: the function's 1, 3 or 4 components, the rest 0.
// NOISE_PACK 4 (scalar functions): texel (i, j) holds the values of the 4 consecutive points
// (4i .. 4i+3, j) of the input (or grid columns) - a quarter of the fragments, whose fixed cost
// on CPU rasterizers is a large share of one sample's; grid points of one texel share y, z, w.
// Far origins (NOISE_ORIGIN): points are local; u_noise_frac_origin is added to them and
// u_noise_cell_origin offsets the hash (app/noise/bindings.py sets both).
// The sampler replaces the two marker lines below with the function's #include and its call
// (an expression over `p`, or statements assigning `r`); NOISE_DIM / NOISE_OUT / NOISE_PACK
// are defines.
//@NOISE_INCLUDE

#if NOISE_DIM == 2
#define NOISE_POINT vec2
#define NOISE_SWIZZLE xy
#elif NOISE_DIM == 3
#define NOISE_POINT vec3
#define NOISE_SWIZZLE xyz
#else
#define NOISE_POINT vec4
#define NOISE_SWIZZLE xyzw
#endif

#if NOISE_OUT == 1
#define NOISE_RESULT float
#elif NOISE_OUT == 2
#define NOISE_RESULT vec2
#elif NOISE_OUT == 3
#define NOISE_RESULT vec3
#else
#define NOISE_RESULT vec4
#endif

#ifndef NOISE_PACK
#error "noise/sample.frag: NOISE_PACK comes from noisefx.noise.sampler.points_per_texel"
#endif
#if NOISE_PACK != 1 && (NOISE_PACK != 4 || NOISE_OUT != 1)
#error "NOISE_PACK must be 1, or 4 for scalar functions"
#endif

#ifdef NOISE_GRID
uniform vec4 u_grid_start;   // the point of column 0, row 0; x and y advance by u_grid_step
uniform vec2 u_grid_step;
#else
uniform sampler2D u_points;
#endif
#ifdef NOISE_ORIGIN
uniform ivec4 u_noise_cell_origin;    // far-origin path: lattice cell of the origin (hash offset)
uniform vec4 u_noise_frac_origin;     // origin minus that cell (small); points are local
#endif
layout(location = 0) out vec4 o_value;

vec4 noise_pack(in float v) { return vec4(v, 0.0, 0.0, 0.0); }
vec4 noise_pack(in vec2 v) { return vec4(v, 0.0, 0.0); }
vec4 noise_pack(in vec3 v) { return vec4(v, 0.0); }
vec4 noise_pack(in vec4 v) { return v; }

// the function at p (the pasted call)
NOISE_RESULT noise_eval(in NOISE_POINT p)
{
    NOISE_RESULT r;
//@NOISE_CALL
    return r;
}

// the NOISE_PACK points of this texel
void noise_points(out NOISE_POINT p[NOISE_PACK])
{
    ivec2 texel = ivec2(gl_FragCoord.xy);
    vec4 q[NOISE_PACK];
#ifdef NOISE_GRID
    vec4 row = u_grid_start;
    row.y += float(texel.y) * u_grid_step.y;
    for (int k = 0; k < NOISE_PACK; ++k) {
        q[k] = row;
        q[k].x += float(texel.x * NOISE_PACK + k) * u_grid_step.x;
    }
#elif NOISE_PACK == 4
    // point-major: the 4 points' 4 * NOISE_DIM floats fill NOISE_DIM texels from
    // (NOISE_DIM * i, j) on, in numpy's row order (no transpose on the CPU or here)
    int x = NOISE_DIM * texel.x;
    vec4 a = texelFetch(u_points, ivec2(x, texel.y), 0);
    vec4 b = texelFetch(u_points, ivec2(x + 1, texel.y), 0);
#if NOISE_DIM == 2
    q[0] = vec4(a.xy, 0.0, 0.0);
    q[1] = vec4(a.zw, 0.0, 0.0);
    q[2] = vec4(b.xy, 0.0, 0.0);
    q[3] = vec4(b.zw, 0.0, 0.0);
#elif NOISE_DIM == 3
    vec4 c = texelFetch(u_points, ivec2(x + 2, texel.y), 0);
    q[0] = vec4(a.xyz, 0.0);
    q[1] = vec4(a.w, b.xy, 0.0);
    q[2] = vec4(b.zw, c.x, 0.0);
    q[3] = vec4(c.yzw, 0.0);
#else
    q[0] = a;
    q[1] = b;
    q[2] = texelFetch(u_points, ivec2(x + 2, texel.y), 0);
    q[3] = texelFetch(u_points, ivec2(x + 3, texel.y), 0);
#endif
#else
    q[0] = texelFetch(u_points, texel, 0);
#endif
    for (int k = 0; k < NOISE_PACK; ++k) {
#ifdef NOISE_ORIGIN
        q[k] += u_noise_frac_origin;
#endif
        p[k] = q[k].NOISE_SWIZZLE;
    }
}

void main()
{
#ifdef NOISE_ORIGIN
    noise_cell_offset = u_noise_cell_origin;   // fractal sums replace it per octave
#endif
    NOISE_POINT p[NOISE_PACK];
    noise_points(p);
#if NOISE_PACK == 4
    o_value = vec4(noise_eval(p[0]), noise_eval(p[1]), noise_eval(p[2]), noise_eval(p[3]));
#else
    o_value = noise_pack(noise_eval(p[0]));
#endif
}
