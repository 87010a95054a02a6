#version 410 core
// Edge-adaptive upscale (after the published description of FSR1's EASU; our own code):
// each output pixel filters the 12 source texels around it (a 4x4 block less its corners) with
// a Lanczos-2-like kernel rotated to the local edge direction, stretched along the edge and
// narrowed across it by how clear the edge is, then clamps to the 2x2 texels around it.
// in: u_source (display-encoded colour at the render size, NEAREST, texelFetch), u_ratio
//     (source size / output size per axis); out: display-encoded colour at the output size.
// Constants: EASU_EPS (the edge test's floor, 1/255^2: below one 8-bit level is flat); the
// kernel's polynomial (1 - t/4)^4 (1 - t/c^2), t = x^2, within 0.018 of Lanczos-2 for c = 1;
// EASU_C2_* and EASU_ALONG from a scan on scaled renders (showcase, landscape, particles_fire,
// occluders at 320x180 from scales 0.5 and 0.75) against the frame at scale 1, luma SSIM:
// c^2 0.9..1.3 at a clear edge, 1.75..3.5 on flat, the widening 0.2..0.8. Sharper kernels won
// on box-downsampled frames but lost on real low-resolution renders (their aliasing).

uniform sampler2D u_source;
uniform vec2 u_ratio;

out vec4 f_color;

const float EASU_EPS = 1.0 / 65025.0;
const float EASU_C2_EDGE = 1.0;   // the kernel's zero crossing squared (texels^2) at a clear
const float EASU_C2_FLAT = 1.75;  // ... edge (Lanczos-2-like), and where there is none
const float EASU_ALONG = 0.6;     // along a clear edge the kernel reaches 1 / (1 - 0.6) as far

ivec2 g_base;
ivec2 g_last;

vec3 easu_tap(in int x, in int y) {
    return texelFetch(u_source, clamp(g_base + ivec2(x, y), ivec2(0), g_last), 0).rgb;
}

float easu_luma(in vec3 c) {
    return dot(c, vec3(0.2126, 0.7152, 0.0722));
}

// one centre texel's gradient (xy) and edge clarity (z, 0..1) from its four neighbours:
// per axis |right - left| over the larger one-sided step, 1 for a step or a ramp, 0 for a
// line or noise one texel wide; the axes weighted by their share of the squared gradient
vec3 easu_edge(in float c, in float l, in float r, in float u, in float d) {
    vec2 g = vec2(r - l, d - u);
    vec2 step_max = vec2(max(abs(r - c), abs(c - l)), max(abs(d - c), abs(c - u)));
    vec2 s = clamp(abs(g) / max(step_max, vec2(EASU_EPS)), 0.0, 1.0);
    float g2 = dot(g, g);
    float clarity = g2 > EASU_EPS ? dot(s * s, g * g) / g2 : 0.0;
    return vec3(g, clarity);
}

// the kernel at squared distance t, its zero crossing at sqrt(c2): (1 - t/4)^4 (1 - t/c2),
// given 1 / c2
float easu_kernel(in float t, in float inv_c2) {
    float w = max(1.0 - 0.25 * t, 0.0);
    w *= w;
    return w * w * (1.0 - t * inv_c2);
}

// the kernel's frame: a tap at offset o from the base texel lies at o.x g_ax + o.y g_ay - g_q
// (the offset from the pixel's centre rotated to the edge and scaled by its axes)
vec2 g_ax;
vec2 g_ay;
vec2 g_q;
float g_inv_c2;

// one tap at offset (x, y) from the base texel: its kernel weight, added with its colour
void easu_add(inout vec3 sum, inout float wsum, in float x, in float y, in vec3 col) {
    vec2 r = x * g_ax + y * g_ay - g_q;
    float w = easu_kernel(dot(r, r), g_inv_c2);
    sum += col * w;
    wsum += w;
}

void main() {
    vec2 p = gl_FragCoord.xy * u_ratio - 0.5;     // output centre in source texel units
    vec2 cell = floor(p);
    vec2 f = p - cell;
    g_base = ivec2(cell);
    g_last = textureSize(u_source, 0) - 1;

    // the 12 taps, named by their offset from the base texel (x right, y up the texture)
    vec3 b = easu_tap(0, -1), c = easu_tap(1, -1);
    vec3 e = easu_tap(-1, 0), ff = easu_tap(0, 0), g = easu_tap(1, 0), h = easu_tap(2, 0);
    vec3 i = easu_tap(-1, 1), j = easu_tap(0, 1), k = easu_tap(1, 1), l = easu_tap(2, 1);
    vec3 n = easu_tap(0, 2), o = easu_tap(1, 2);
    float lb = easu_luma(b), lc = easu_luma(c), le = easu_luma(e), lf = easu_luma(ff);
    float lg = easu_luma(g), lh = easu_luma(h), li = easu_luma(i), lj = easu_luma(j);
    float lk = easu_luma(k), ll = easu_luma(l), ln = easu_luma(n), lo = easu_luma(o);

    // edge direction and clarity: the 2x2 centre texels' estimates, bilinearly weighted
    vec3 edge = easu_edge(lf, le, lg, lb, lj) * (1.0 - f.x) * (1.0 - f.y)
              + easu_edge(lg, lf, lh, lc, lk) * f.x * (1.0 - f.y)
              + easu_edge(lj, li, lk, lf, ln) * (1.0 - f.x) * f.y
              + easu_edge(lk, lj, ll, lg, lo) * f.x * f.y;
    vec2 dir = edge.xy;
    float d2 = dot(dir, dir);
    dir = d2 > EASU_EPS * EASU_EPS ? dir * inversesqrt(d2) : vec2(1.0, 0.0);
    float clarity = edge.z;

    // across the edge (along the gradient) the kernel narrows, up to sqrt 2 on diagonals (the
    // texel spacing there); along it, it widens by up to 1 / (1 - EASU_ALONG), both by how
    // clear the edge is; its negative lobe deepens as the edge gets clear
    float stretch = 1.0 / max(abs(dir.x), abs(dir.y));
    vec2 axis = vec2(1.0 + (stretch - 1.0) * clarity, 1.0 - EASU_ALONG * clarity);

    g_ax = vec2(dir.x, -dir.y) * axis;          // rotation (dir, its normal), then the axes
    g_ay = vec2(dir.y, dir.x) * axis;
    g_q = f.x * g_ax + f.y * g_ay;
    g_inv_c2 = 1.0 / mix(EASU_C2_FLAT, EASU_C2_EDGE, clarity);
    vec3 sum = vec3(0.0);
    float wsum = 0.0;
    easu_add(sum, wsum, 0.0, -1.0, b);
    easu_add(sum, wsum, 1.0, -1.0, c);
    easu_add(sum, wsum, -1.0, 0.0, e);
    easu_add(sum, wsum, 0.0, 0.0, ff);
    easu_add(sum, wsum, 1.0, 0.0, g);
    easu_add(sum, wsum, 2.0, 0.0, h);
    easu_add(sum, wsum, -1.0, 1.0, i);
    easu_add(sum, wsum, 0.0, 1.0, j);
    easu_add(sum, wsum, 1.0, 1.0, k);
    easu_add(sum, wsum, 2.0, 1.0, l);
    easu_add(sum, wsum, 0.0, 2.0, n);
    easu_add(sum, wsum, 1.0, 2.0, o);
    vec3 colour = sum / max(wsum, 1e-4);      // > 0: the centre taps outweigh the lobes
    // no ringing past the 2x2 texels around the pixel
    vec3 lo_c = min(min(ff, g), min(j, k));
    vec3 hi_c = max(max(ff, g), max(j, k));
    f_color = vec4(clamp(colour, lo_c, hi_c), 1.0);
}
