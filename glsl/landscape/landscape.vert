#version 410 core
// Landscape control points: grid-local xz (metres) in, camera-relative displaced corner out
// (the control shader's edge metric and culling need the corners' true heights).
#include "landscape/common.glsl"

in vec2 in_local;
out vec2 v_local;
out vec3 v_rel;

void main()
{
    float h = landscape_height(in_local, landscape_octaves(u_octave_k,
                                                           landscape_lod_distance(in_local)));
    vec2 rel = landscape_rel(in_local);
    v_local = in_local;
    v_rel = vec3(rel.x, h - u_camera_height, rel.y);
}
