#version 410 core
// Limited sharpen (after the published description of FSR1's RCAS; our own code): each pixel
// moves away from the mean of its four neighbours, c + k (c - mean), with k at most
// RCAS_STRENGTH and at most what keeps every channel within the range of the five taps (so
// no overshoot, no ringing, and a flat image stays flat); one k for all channels (no hue
// shift). in: u_source (display-encoded, the output size, texelFetch); out: the same, sharpened.
// RCAS_STRENGTH comes from Python (noisefx.gl.upscale.SHARPEN_STRENGTH).
#ifndef RCAS_STRENGTH
#error "RCAS_STRENGTH must be defined (noisefx.gl.upscale)"
#endif

uniform sampler2D u_source;

out vec4 f_color;

const float RCAS_EPS = 1.0 / 65025.0;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 last = textureSize(u_source, 0) - 1;
    vec3 c = texelFetch(u_source, p, 0).rgb;
    vec3 n = texelFetch(u_source, clamp(p + ivec2(0, 1), ivec2(0), last), 0).rgb;
    vec3 s = texelFetch(u_source, clamp(p - ivec2(0, 1), ivec2(0), last), 0).rgb;
    vec3 e = texelFetch(u_source, clamp(p + ivec2(1, 0), ivec2(0), last), 0).rgb;
    vec3 w = texelFetch(u_source, clamp(p - ivec2(1, 0), ivec2(0), last), 0).rgb;
    vec3 lo_c = min(c, min(min(n, s), min(e, w)));
    vec3 hi_c = max(c, max(max(n, s), max(e, w)));
    vec3 d = c - 0.25 * (n + s + e + w);
    // room to the bound d points at; channels with no slope set no limit
    vec3 room = mix(c - lo_c, hi_c - c, step(0.0, d));
    vec3 limit = mix(room / max(abs(d), vec3(RCAS_EPS)), vec3(RCAS_STRENGTH),
                     lessThan(abs(d), vec3(RCAS_EPS)));
    float k = min(float(RCAS_STRENGTH), min(limit.r, min(limit.g, limit.b)));
    f_color = vec4(clamp(c + k * d, lo_c, hi_c), 1.0);
}
