#version 410 core
// A soft round sprite: (1 - r^2)^2 falloff over the point, added in linear HDR (alpha 0:
// the premultiplied/additive blend adds the colour and keeps what is behind).
in vec3 v_color;
out vec4 f_color;

void main()
{
    vec2 d = gl_PointCoord * 2.0 - 1.0;
    float r2 = dot(d, d);
    if (r2 > 1.0) discard;
    float w = (1.0 - r2) * (1.0 - r2);
    f_color = vec4(v_color * w, 0.0);
}
