#version 410 core
// Landscape control points: grid-local xz (metres) in, camera-relative displaced corner out
// (the control shader's edge metric and culling need the corners' true heights). With
// LANDSCAPE_RINGS the corner arrives as integer cells of the finest patch size.
#include "landscape/common.glsl"

#ifdef LANDSCAPE_RINGS
in ivec4 in_cell;                 // corner cell x, z (finest patches, from the rings' origin),
                                  // the patch's span in cells, its edge flags
out ivec4 v_cell;
#else
in vec2 in_local;
#endif
out vec2 v_local;
out vec3 v_rel;

void main()
{
#ifdef LANDSCAPE_RINGS
    vec2 in_local = vec2(in_cell.xy) * u_patch_size;
    v_cell = in_cell;
#endif
    float h = landscape_height(in_local, landscape_octaves(u_octave_k,
                                                           landscape_lod_distance(in_local)));
    vec2 rel = landscape_rel(in_local);
    v_local = in_local;
    v_rel = vec3(rel.x, h - u_camera_height, rel.y);
}
