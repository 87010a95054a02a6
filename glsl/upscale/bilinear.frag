#version 410 core
// Plain bilinear upscale, the control the edge-adaptive one is measured against: the source
// sampled with LINEAR filtering at the output pixel's centre (clamped to the edge).
// in: u_source (display-encoded colour at the render size, LINEAR), u_output (output size);
// out: display-encoded colour at the output size.

uniform sampler2D u_source;
uniform vec2 u_output;

out vec4 f_color;

void main() {
    f_color = vec4(texture(u_source, gl_FragCoord.xy / u_output).rgb, 1.0);
}
