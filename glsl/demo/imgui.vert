#version 410 core
// Dear ImGui's vertices: 2D positions in ImGui's display coordinates to clip space.
// in: in_position (pixels, y down, from u_display_pos), in_uv, in_color (RGBA8, normalized).
// out: v_uv, v_color (straight alpha, as ImGui writes it).
// Constants: the orthographic map of ImGui's OpenGL3 backend (display rect -> -1..1, y flipped).
uniform vec2 u_display_pos;    // ImDrawData.DisplayPos
uniform vec2 u_display_size;   // ImDrawData.DisplaySize

in vec2 in_position;
in vec2 in_uv;
in vec4 in_color;

out vec2 v_uv;
out vec4 v_color;

void main() {
    vec2 unit = (in_position - u_display_pos) / u_display_size;     // 0..1, y down
    gl_Position = vec4(unit.x * 2.0 - 1.0, 1.0 - unit.y * 2.0, 0.0, 1.0);
    v_uv = in_uv;
    v_color = in_color;
}
