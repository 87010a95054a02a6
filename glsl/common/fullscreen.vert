#version 410 core
// Full-screen triangle from gl_VertexID (no vertex buffer).
// out: v_ndc, the clip-space xy of the fragment (-1..1 over the screen).
out vec2 v_ndc;

void main() {
    vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));  // (0,0) (2,0) (0,2)
    v_ndc = corner * 2.0 - 1.0;
    gl_Position = vec4(v_ndc, 1.0, 1.0);
}
