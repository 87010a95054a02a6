#version 410 core
// Landscape control shader: one level per patch edge from that edge's size on screen, inner
// levels the larger of the two opposite outer ones, frustum culling against a box that holds
// the largest displacement (levels 0 drop the patch).
// In: 4 corners (x0z0, x1z0, x0z1, x1z1) camera-relative. Out: per-patch grid-local origin.
// LANDSCAPE_RINGS: patches of several sizes; edges where the size changes take matched even
// levels (rings.glsl).
// Spacing: fractional_odd (in landscape.tese): levels vary continuously (vertices slide, no
// pop) and reach 1 (two triangles for a far patch; fractional_even's minimum is 2 segments).
#ifdef LANDSCAPE_COUNTERS
#extension GL_ARB_shader_storage_buffer_object : require
#endif
#include "landscape/common.glsl"
#ifdef LANDSCAPE_RINGS
#include "landscape/rings.glsl"
#endif

layout(vertices = 4) out;

in vec2 v_local[];
in vec3 v_rel[];
patch out vec2 tc_origin;
#ifdef LANDSCAPE_RINGS
in ivec4 v_cell[];
patch out ivec4 tc_cell;          // corner 0's cell, span, edge flags (rings.glsl)
#endif

uniform mat4 u_view_projection;   // camera-relative
uniform float u_focal_px;         // pixels per unit of size / distance
uniform float u_target_px;
uniform float u_max_level;        // min(landscape.max_level, GL_MAX_TESS_GEN_LEVEL)
uniform float u_uniform_level;
uniform float u_height_lo;        // lowest possible height - camera y, metres
uniform float u_height_hi;        // highest possible height - camera y, metres
uniform float u_near;
uniform float u_far;

#ifdef LANDSCAPE_COUNTERS
layout(std430) buffer LandscapeCounters {
    uint c_patches;       // patches that reached the control shader
    uint c_culled;        // of those, dropped by the frustum test
    uint c_max_level;     // largest level used, x 1000
    uint c_min_level;     // smallest level used, x 1000
};
#endif

// level of the edge a-b: projected diameter of the sphere around it / target size
float edge_level(in vec3 a, in vec3 b)
{
#ifdef LANDSCAPE_UNIFORM
    return min(u_uniform_level, u_max_level);
#else
    float px = u_focal_px * distance(a, b) / max(length(0.5 * (a + b)), 1e-4);
    return clamp(px / u_target_px, 1.0, u_max_level);
#endif
}

#ifdef LANDSCAPE_RINGS
// edge e's level where the patch size changes: from the coarse edge's end points (both sides
// see the same ones) at the height bound's middle; k segments per fine edge, 2k coarse
float rings_level(in ivec4 c, in int e, in float level)
{
    int flag = rings_flag(c.w, e);
    if (flag == 0) return level;
    ivec2 coarse = rings_coarse_edge(c, e);
    int line = rings_edge_line(c, e);
    bool along_x = (e == 1 || e == 3);
    vec2 a = along_x ? vec2(coarse.x, line) : vec2(line, coarse.x);
    vec2 b = along_x ? vec2(coarse.x + coarse.y, line) : vec2(line, coarse.x + coarse.y);
    float y = u_height_mid - u_camera_height;
    vec2 ra = landscape_rel(a * u_patch_size), rb = landscape_rel(b * u_patch_size);
    float x = edge_level(vec3(ra.x, y, ra.y), vec3(rb.x, y, rb.y));
    float k_max = max(2.0, 2.0 * floor(u_max_level / 4.0));
    float k = clamp(2.0 * ceil(x / 4.0), 2.0, k_max);
    return flag == LANDSCAPE_EDGE_FINE ? k : 2.0 * k;
}
#endif

// true when the patch's displacement box lies outside one frustum plane
bool outside_frustum()
{
    vec2 lo = min(min(v_rel[0].xz, v_rel[1].xz), min(v_rel[2].xz, v_rel[3].xz));
    vec2 hi = max(max(v_rel[0].xz, v_rel[1].xz), max(v_rel[2].xz, v_rel[3].xz));
    int left = 0, right = 0, below = 0, above = 0, near = 0, far = 0;
    for (int k = 0; k < 8; ++k) {
        vec3 p = vec3((k & 1) != 0 ? hi.x : lo.x, (k & 2) != 0 ? u_height_hi : u_height_lo,
                      (k & 4) != 0 ? hi.y : lo.y);
        vec4 c = u_view_projection * vec4(p, 1.0);
        left += int(c.x < -c.w);
        right += int(c.x > c.w);
        below += int(c.y < -c.w);
        above += int(c.y > c.w);
        near += int(c.w < u_near);     // w = view depth for a perspective projection
        far += int(c.w > u_far);
    }
    return left == 8 || right == 8 || below == 8 || above == 8 || near == 8 || far == 8;
}

void main()
{
    if (gl_InvocationID == 0) {
        tc_origin = v_local[0];
        bool culled = false;
#ifdef LANDSCAPE_CULLING
        culled = outside_frustum();
#endif
        // outer edges: 0 = u0 (x0z0-x0z1), 1 = v0 (x0z0-x1z0), 2 = u1, 3 = v1
        float e0 = edge_level(v_rel[0], v_rel[2]);
        float e1 = edge_level(v_rel[0], v_rel[1]);
        float e2 = edge_level(v_rel[1], v_rel[3]);
        float e3 = edge_level(v_rel[2], v_rel[3]);
#ifdef LANDSCAPE_RINGS
        tc_cell = v_cell[0];
        e0 = rings_level(v_cell[0], 0, e0);
        e1 = rings_level(v_cell[0], 1, e1);
        e2 = rings_level(v_cell[0], 2, e2);
        e3 = rings_level(v_cell[0], 3, e3);
#endif
        float s = culled ? 0.0 : 1.0;
        gl_TessLevelOuter[0] = s * e0;
        gl_TessLevelOuter[1] = s * e1;
        gl_TessLevelOuter[2] = s * e2;
        gl_TessLevelOuter[3] = s * e3;
        gl_TessLevelInner[0] = s * max(e1, e3);   // along u (x): the v0 and v1 edges
        gl_TessLevelInner[1] = s * max(e0, e2);   // along v (z)
#ifdef LANDSCAPE_COUNTERS
        atomicAdd(c_patches, 1u);
        if (culled) {
            atomicAdd(c_culled, 1u);
        } else {
            float top = max(max(e0, e1), max(e2, e3));
            float bottom = min(min(e0, e1), min(e2, e3));
            atomicMax(c_max_level, uint(top * 1000.0 + 0.5));
            atomicMin(c_min_level, uint(bottom * 1000.0 + 0.5));
        }
#endif
    }
}
