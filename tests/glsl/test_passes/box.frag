#version 410 core
// Test pass "test_box": flat Lambert shading with the scene's sun, linear HDR out.
#include "lib/color.glsl"

in vec3 v_normal;
out vec4 f_color;

uniform vec3 u_color;        // sRGB
uniform vec3 u_sun_direction;
uniform vec3 u_sun_color;    // sRGB
uniform float u_ambient;

void main()
{
    float lambert = max(dot(normalize(v_normal), u_sun_direction), 0.0);
    vec3 light = decode_srgb(u_sun_color) * lambert * (1.0 - u_ambient) + vec3(u_ambient);
    f_color = vec4(decode_srgb(u_color) * light, 1.0);
}
