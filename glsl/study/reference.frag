#version 410 core
// The reference pass (noisefx.study.reference_pass): a fixed, ALU-bound full-screen shader
// timed beside every saved benchmark, so runs on different machines or under different loads can
// be compared as ratios. Its work never changes: 16 rounds of a sine-free integer-like hash and
// a few transcendental calls per pixel, no texture reads, no uniforms.
in vec2 v_ndc;
out vec4 color;

void main() {
    vec3 p = vec3(v_ndc * 17.0, 0.5);
    float acc = 0.0;
    for (int i = 0; i < 16; ++i) {
        p = fract(p * vec3(0.1031, 0.1030, 0.0973) + float(i) * 0.618034);
        p += dot(p, p.yzx + 33.33);
        acc += exp2(-abs(p.x - p.y)) * inversesqrt(1.0 + p.z * p.z);
    }
    color = vec4(vec3(fract(acc)), 1.0);
}
