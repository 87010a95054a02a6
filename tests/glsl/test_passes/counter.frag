#version 410 core
// Test pass "test_counter": grey bars, linear HDR out.
in float v_value;
out vec4 f_color;

void main()
{
    f_color = vec4(vec3(v_value), 1.0);
}
