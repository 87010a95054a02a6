#version 410 core
// Test probe of lib/occluders.glsl: occluders_sdf and occluders_normal at the camera-relative
// point in texel (x, y) of u_points (RGBA32F, xyz). Out (RGBA32F): (sdf, normal.xyz).
#include "lib/occluders.glsl"

uniform sampler2D u_points;
out vec4 f_out;

void main()
{
    vec3 p = texelFetch(u_points, ivec2(gl_FragCoord.xy), 0).xyz;
    f_out = vec4(occluders_sdf(p), occluders_normal(p));
}
