#version 410 core
// Landscape evaluation shader: a tessellated vertex at grid-local origin + uv * patch size
// (exact on shared edges; with LANDSCAPE_RINGS also across a size change: rings.glsl), displaced by the fractal height with the distance's octave count.
// Out: the Surface block: camera-relative position, grid-local xz (per-pixel normals); with
// LANDSCAPE_NORMAL_SPLIT the gradient of the normal's octaves below the split, and the split.
#include "landscape/common.glsl"

#ifdef LANDSCAPE_RINGS
#include "landscape/rings.glsl"
// even levels: a size change needs k segments on each fine edge and 2k on the coarse one
layout(quads, fractional_even_spacing, ccw) in;
patch in ivec4 tc_cell;
#else
layout(quads, fractional_odd_spacing, ccw) in;
#endif

patch in vec2 tc_origin;
uniform mat4 u_view_projection;   // camera-relative

out Surface {
    vec3 rel;             // camera-relative position, metres
    vec2 local;           // grid-local xz, metres
#ifdef LANDSCAPE_NORMAL_SPLIT
    vec3 low;             // the normal's octaves below the split: dh/dx, dh/dz; the split
#endif
#ifdef LANDSCAPE_WIREFRAME
    float level;          // the patch's larger inner level
#endif
} te;

void main()
{
#ifdef LANDSCAPE_RINGS
    vec2 local = rings_local(tc_cell, gl_TessCoord.xy);
#else
    vec2 local = tc_origin + gl_TessCoord.xy * u_patch_size;
#endif
    float count = landscape_octaves(u_octave_k, landscape_lod_distance(local));
    vec2 rel = landscape_rel(local);
#ifdef LANDSCAPE_NORMAL_SPLIT
    // the split from the distance at the height bound's middle (the height is not known yet)
    float split = landscape_split(landscape_lod_distance(local));
    vec3 hg = landscape_height_low_grad(local, count, split);
    float h = hg.x;
    te.low = vec3(hg.yz, split);
#else
    float h = landscape_height(local, count);
#endif
    te.rel = vec3(rel.x, h - u_camera_height, rel.y);
    te.local = local;
#ifdef LANDSCAPE_WIREFRAME
    te.level = max(gl_TessLevelInner[0], gl_TessLevelInner[1]);
#endif
    gl_Position = u_view_projection * vec4(te.rel, 1.0);
}
