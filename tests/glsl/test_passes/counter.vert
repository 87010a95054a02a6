#version 410 core
// Test pass "test_counter": one bar per cell along the bottom of the screen, brightness = state.
in float in_value;          // per instance: the cell's state
out float v_value;

uniform int u_cells;

void main()
{
    const vec2 QUAD[6] = vec2[6](vec2(0, 0), vec2(1, 0), vec2(1, 1),
                                 vec2(0, 0), vec2(1, 1), vec2(0, 1));
    vec2 q = QUAD[gl_VertexID];
    float x = (float(gl_InstanceID) + q.x) / float(u_cells);
    v_value = in_value;
    gl_Position = vec4(x * 2.0 - 1.0, -1.0 + 0.4 * q.y, 0.5, 1.0);
}
