#version 410 core
// sample.frag - evaluates one registry noise function per texel (app/noise/sampler.py).
// Input: u_points (RGBA32F, one point per texel, texelFetch only; unused components 0), or with
// NOISE_GRID the pixel's grid point u_grid_start + (i, j) * u_grid_step (no input texture).
// Output: o_value (RGBA32F): the function's 1, 3 or 4 components, the rest 0.
// The sampler replaces the two marker lines below with the function's #include and its call
// (an expression over `p`, or statements assigning `r`); NOISE_DIM / NOISE_OUT are defines.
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

#ifdef NOISE_GRID
uniform vec4 u_grid_start;   // the point of pixel (0, 0); x and y advance by u_grid_step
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

void main()
{
    // fetch this texel's point
#ifdef NOISE_GRID
    vec4 q = u_grid_start;
    q.xy += (gl_FragCoord.xy - 0.5) * u_grid_step;   // pixel centres are at i + 0.5
    NOISE_POINT p = q.NOISE_SWIZZLE;
#else
    NOISE_POINT p = texelFetch(u_points, ivec2(gl_FragCoord.xy), 0).NOISE_SWIZZLE;
#endif
#ifdef NOISE_ORIGIN
    noise_cell_offset = u_noise_cell_origin;   // fractal sums replace it per octave
    p += u_noise_frac_origin.NOISE_SWIZZLE;
#endif
    // evaluate
    NOISE_RESULT r;
//@NOISE_CALL
    o_value = noise_pack(r);
}
