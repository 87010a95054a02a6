// rings.glsl - the rings' patches of several sizes (landscape.layout = "rings"), stitched
// without a crack where the size doubles. Layout and flags: app/effects/landscape/grid.py
// (LANDSCAPE_EDGE_FINE / LANDSCAPE_EDGE_COARSE come from there as defines).
//
// A patch is ivec4(x0, z0, span, flags): its first corner in cells of the finest patch size
// u_patch_size (from the rings' origin), its side in cells (a power of two), and 2 bits per
// edge e (gl_TessLevelOuter order: 0 = x0 side, 1 = z0 side, 2 = x1 side, 3 = z1 side).
// Where the size doubles, one coarse edge meets two fine edges. Both sides take the level
// from the same numbers (the coarse edge's two end points, at the height bound's middle):
// each fine edge gets k segments and the coarse edge 2k, k even (fractional_even spacing
// cuts an edge at an even integer level into equal segments), and every vertex on such an
// edge is put at the same float position on both sides by rings_along (the segment index j
// of 2k along the coarse edge; whole cells exactly), so the two meshes share their vertices.
#ifndef LANDSCAPE_RINGS_GLSL
#define LANDSCAPE_RINGS_GLSL

int rings_flag(in int flags, in int e) { return (flags >> (2 * e)) & 3; }

// the coarse edge under edge e of patch c: (first cell along it, its length in cells)
ivec2 rings_coarse_edge(in ivec4 c, in int e)
{
    int start = (e == 0 || e == 2) ? c.y : c.x;        // x sides run along z, z sides along x
    if (rings_flag(c.w, e) == LANDSCAPE_EDGE_FINE) {
        int len = 2 * c.z;
        return ivec2(start & ~(len - 1), len);          // floor to the coarse cell (2's complement)
    }
    return ivec2(start, c.z);
}

// the cell coordinate across edge e (the line it lies on)
int rings_edge_line(in ivec4 c, in int e)
{
    if (e == 0) return c.x;
    if (e == 1) return c.y;
    if (e == 2) return c.x + c.z;
    return c.y + c.z;
}

// position along a size-change edge, metres: segment j of n along the coarse edge (first cell
// s0, lc cells long); a vertex on a whole cell is that cell exactly (the corners' value)
float rings_along(in int s0, in int lc, in int j, in int n)
{
    int num = j * lc;
    if (num % n == 0) return float(s0 + num / n) * u_patch_size;
    precise float x = float(s0) * u_patch_size + (float(j) / float(n)) * (float(lc) * u_patch_size);
    return x;
}

// grid-local xz of the tessellated vertex uv of patch c (evaluation shader)
vec2 rings_local(in ivec4 c, in vec2 uv)
{
    float size = float(c.z) * u_patch_size;
    vec2 lo = vec2(c.xy) * u_patch_size;
    vec2 hi = vec2(c.xy + c.z) * u_patch_size;
    vec2 local = lo + uv * size;
    local = mix(local, lo, equal(uv, vec2(0.0)));       // corners and borders: exact cells
    local = mix(local, hi, equal(uv, vec2(1.0)));
    for (int e = 0; e < 4; ++e) {
        int flag = rings_flag(c.w, e);
        bool along_x = (e == 1 || e == 3);
        float across = along_x ? uv.y : uv.x;
        float t = along_x ? uv.x : uv.y;
        if (flag == 0 || across != ((e >= 2) ? 1.0 : 0.0)) continue;
        ivec2 coarse = rings_coarse_edge(c, e);
        int n = int(round(gl_TessLevelOuter[e]));      // segments of this edge
        int j = int(round(t * float(n)));
        if (flag == LANDSCAPE_EDGE_FINE) {              // this edge is half the coarse one
            j += ((along_x ? c.x : c.y) - coarse.x) / c.z * n;
            n *= 2;
        }
        float x = rings_along(coarse.x, coarse.y, j, n);
        if (along_x) local.x = x; else local.y = x;
    }
    return local;
}

#endif  // LANDSCAPE_RINGS_GLSL
