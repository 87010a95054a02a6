#version 410 core
// A soft round sprite: (1 - r^2)^2 falloff over the point (particles/sprite.glsl), added in
// linear HDR (alpha 0: the premultiplied/additive blend adds the colour and keeps what is
// behind).
#include "particles/sprite.glsl"

in vec3 v_color;
out vec4 f_color;

void main()
{
    vec2 d = gl_PointCoord * 2.0 - 1.0;
    if (dot(d, d) > 1.0) discard;
    f_color = vec4(v_color * sprite_weight(d), 0.0);
}
