#version 410 core
// Half-resolution depth for the fire's march: each texel takes one of its 2x2 full-resolution
// depths, the nearest on a checkerboard of texels and the farthest on the other, so both sides
// of an edge appear among the 4 texels the composite upsamples from (nearest-only would cut
// the fire behind every edge, farthest-only would let it glow over near edges).
// Out: r = the window depth (the same convention as the depth copy), a = 1 (replaces under
// the premultiplied blend the host set).
uniform sampler2D u_depth_copy;     // full resolution
uniform ivec2 u_full_size;

out vec4 f_color;

void main()
{
    ivec2 half_px = ivec2(gl_FragCoord.xy);
    ivec2 base = half_px * 2;
    ivec2 top = u_full_size - 1;
    float d0 = texelFetch(u_depth_copy, min(base, top), 0).r;
    float d1 = texelFetch(u_depth_copy, min(base + ivec2(1, 0), top), 0).r;
    float d2 = texelFetch(u_depth_copy, min(base + ivec2(0, 1), top), 0).r;
    float d3 = texelFetch(u_depth_copy, min(base + ivec2(1, 1), top), 0).r;
    float hi = max(max(d0, d1), max(d2, d3));
    float lo = min(min(d0, d1), min(d2, d3));
#if DEPTH_REVERSED
    float nearest = hi;             // reversed-Z: larger is nearer
    float farthest = lo;
#else
    float nearest = lo;
    float farthest = hi;
#endif
    bool even = ((half_px.x + half_px.y) & 1) == 0;
    f_color = vec4(even ? nearest : farthest, 0.0, 0.0, 1.0);
}
