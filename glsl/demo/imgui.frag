#version 410 core
// Dear ImGui's fragments: vertex colour times the bound texture (the font atlas or an image).
// in: v_uv, v_color (imgui.vert); u_texture (RGBA8, bilinear: ImGui's baked lines need it).
// out: straight-alpha colour; the renderer blends SRC_ALPHA, ONE_MINUS_SRC_ALPHA (alpha: ONE,
// ONE_MINUS_SRC_ALPHA), as ImGui expects.
uniform sampler2D u_texture;

in vec2 v_uv;
in vec4 v_color;

out vec4 f_color;

void main() {
    f_color = v_color * texture(u_texture, v_uv);
}
