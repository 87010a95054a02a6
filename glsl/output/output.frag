#version 410 core
// The output step: the scene's linear HDR colour -> exposure and tone map -> display encoding.
// in: v_ndc (fullscreen.vert); u_hdr (RGBA16F, linear light, texelFetch at this pixel).
// out: display-encoded colour for the RGBA8 output target (alpha 1).
// Constants: the knee and gamma of lib/color.glsl (tonemap is the identity below 0.8).
#include "lib/color.glsl"

uniform sampler2D u_hdr;
uniform float u_exposure;     // render.exposure

out vec4 f_color;

void main() {
    vec3 linear = texelFetch(u_hdr, ivec2(gl_FragCoord.xy), 0).rgb;
    f_color = vec4(encode_srgb(tonemap(linear, u_exposure)), 1.0);
}
