#version 410 core
// Test pass "test_box": a cube of 36 vertices from gl_VertexID (no buffer), camera-relative.
// out: v_normal (world axis of the face).
uniform mat4 u_view_projection;   // camera-relative
uniform vec3 u_center;            // box centre minus camera (float64 on the CPU)
uniform vec3 u_half;              // half extents

out vec3 v_normal;

void main()
{
    int face = gl_VertexID / 6;           // 0..5: +x, -x, +y, -y, +z, -z
    int corner = gl_VertexID % 6;         // two triangles
    const vec2 QUAD[6] = vec2[6](vec2(-1, -1), vec2(1, -1), vec2(1, 1),
                                 vec2(-1, -1), vec2(1, 1), vec2(-1, 1));
    float side = (face & 1) == 0 ? 1.0 : -1.0;
    int axis = face / 2;
    vec2 q = QUAD[corner] * vec2(side, 1.0);   // keep counter-clockwise from outside
    vec3 p = vec3(0.0);
    p[axis] = side;
    p[(axis + 1) % 3] = q.x;
    p[(axis + 2) % 3] = q.y;
    vec3 n = vec3(0.0);
    n[axis] = side;
    v_normal = n;
    gl_Position = u_view_projection * vec4(u_center + p * u_half, 1.0);
}
