#version 410 core
// Test pass "test_quad": premultiplied colour x alpha, optionally modulated by noise at
// camera-relative points (the far-origin path) and faded where it nears what the opaque phase
// drew (read from the host's depth copy).
#include "lib/color.glsl"
#include "lib/depth.glsl"
#ifdef QUAD_NOISE
#include "lib/noise/fractal.glsl"
#include "lib/noise/origin.glsl"
uniform float u_noise_scale;
#endif

in vec3 v_rel;
out vec4 f_color;

uniform vec3 u_color;             // sRGB
uniform float u_alpha;
uniform float u_soft;             // fade distance in front of the depth copy (0: none)
uniform sampler2D u_depth_copy;

void main()
{
    float a = u_alpha;
#ifdef QUAD_NOISE
    vec3 local = v_rel / u_noise_scale;
#if QUAD_NOISE == 1
    a *= 0.5 + 0.5 * simplex3(noise_origin_point3(local));
#else
    a *= 0.5 + 0.5 * fbm3(local);
#endif
#endif
    if (u_soft > 0.0) {
        float scene = depth_distance(texelFetch(u_depth_copy, ivec2(gl_FragCoord.xy), 0).r);
        float here = depth_distance(gl_FragCoord.z);
        a *= clamp((scene - here) / u_soft, 0.0, 1.0);
    }
    f_color = vec4(decode_srgb(u_color) * a, a);
}
