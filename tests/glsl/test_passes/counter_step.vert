#version 410 core
// Test pass "test_counter", one simulation step by transform feedback: every cell's value
// x' = fract(1.618034 x + h / 65536), h a pcg-style hash of (cell, step, seed), so the state
// after N steps depends on every step in order (a wrong replay or rewind shows).
in float in_value;
out float out_value;

uniform uint u_step;
uniform uint u_seed;

uint mix_bits(in uint v)
{
    v = v * 747796405u + 2891336453u;
    uint w = ((v >> ((v >> 28u) + 4u)) ^ v) * 277803737u;
    return (w >> 22u) ^ w;
}

void main()
{
    uint h = mix_bits(uint(gl_VertexID) ^ mix_bits(u_step ^ mix_bits(u_seed)));
    out_value = fract(in_value * 1.618034 + float(h & 0xFFFFu) / 65536.0);
}
