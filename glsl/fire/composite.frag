#version 410 core
// Half-resolution fire -> full resolution, depth-aware: of the 4 half-resolution texels
// around the pixel, each is weighted by its bilinear weight times (1e-3 + exp(-(r / 0.02)^2)),
// r = the relative difference between its depth and the pixel's: fire marched past a log to
// the ground 10 % behind it does not leak onto the log (weight ~1e-3), and fire marched to the
// log's surface is not smeared onto the background next to it; on smooth surfaces (r ~ 1 %)
// the weights stay close to bilinear. Out: the premultiplied
// (light, 1 - transmittance) the host blends over the scene.
#include "lib/depth.glsl"

uniform sampler2D u_depth_copy;     // full resolution
uniform sampler2D u_half_color;     // premultiplied fire, half resolution
uniform sampler2D u_half_depth;     // r: the depth each half texel was marched against
uniform ivec2 u_half_size;

out vec4 f_color;

void main()
{
    ivec2 px = ivec2(gl_FragCoord.xy);
    float z = depth_distance(texelFetch(u_depth_copy, px, 0).r);
    vec2 p = (gl_FragCoord.xy) * 0.5 - 0.5;
    ivec2 b = ivec2(floor(p));
    vec2 f = p - vec2(b);
    vec4 sum = vec4(0.0);
    float weights = 0.0;
    for (int k = 0; k < 4; ++k) {
        ivec2 o = ivec2(k & 1, k >> 1);
        ivec2 q = clamp(b + o, ivec2(0), u_half_size - 1);
        float bil = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
        float zq = depth_distance(texelFetch(u_half_depth, q, 0).r);
        float r = abs(zq - z) / max(z, 1e-6) / 0.02;
        float w = (bil + 1e-4) * (1e-3 + exp(-r * r));
        sum += w * texelFetch(u_half_color, q, 0);
        weights += w;
    }
    f_color = sum / weights;
}
