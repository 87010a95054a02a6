#version 410 core
// Test pass "test_quad": a vertical quad (facing +z) from gl_VertexID, camera-relative.
uniform mat4 u_view_projection;   // camera-relative
uniform vec3 u_center;            // quad centre minus camera
uniform float u_half;

out vec3 v_rel;                   // fragment position relative to the camera

void main()
{
    const vec2 QUAD[6] = vec2[6](vec2(-1, -1), vec2(1, -1), vec2(1, 1),
                                 vec2(-1, -1), vec2(1, 1), vec2(-1, 1));
    v_rel = u_center + vec3(QUAD[gl_VertexID] * u_half, 0.0);
    gl_Position = u_view_projection * vec4(v_rel, 1.0);
}
