#version 410 core
// Full-screen triangle wound clockwise: the fire pass culls front faces (its unit boxes draw
// their back faces), so this triangle is a back face and is drawn under the same state.
out vec2 v_uv;

void main()
{
    vec2 corner = vec2(float(gl_VertexID & 2), float((gl_VertexID << 1) & 2));  // (0,0) (0,2) (2,0)
    v_uv = corner;
    gl_Position = vec4(corner * 2.0 - 1.0, 1.0, 1.0);
}
