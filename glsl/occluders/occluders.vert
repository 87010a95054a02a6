#version 410 core
// Occluders: one instance per solid, drawing its bounding box (36 vertices from gl_VertexID,
// counter-clockwise seen from outside; the pass culls front faces, so the box's back faces
// rasterize, also with the camera inside it). The fragment shader ray casts the exact surface.
// in: u_occluder_* (lib/occluders.glsl, camera-relative); out: v_rel, the camera-relative
// point on the box (a point on the pixel's view ray), v_index, the solid.
#include "lib/occluders.glsl"

uniform mat4 u_view_projection;   // camera-relative

out vec3 v_rel;
flat out int v_index;

void main()
{
    int i = gl_InstanceID;
    int face = gl_VertexID / 6;           // 0..5: +x, -x, +y, -y, +z, -z
    int corner = gl_VertexID % 6;         // two triangles
    const vec2 QUAD[6] = vec2[6](vec2(-1, -1), vec2(1, -1), vec2(1, 1),
                                 vec2(-1, -1), vec2(1, 1), vec2(-1, 1));
    float side = (face & 1) == 0 ? 1.0 : -1.0;
    int axis = face / 2;
    vec2 q = QUAD[corner] * vec2(side, 1.0);   // counter-clockwise from outside
    vec3 p = vec3(0.0);
    p[axis] = side;
    p[(axis + 1) % 3] = q.x;
    p[(axis + 2) % 3] = q.y;
    // 0.1 % + 0.1 mm larger than the solid: silhouette pixels are never lost to rounding
    vec3 half_extent = occluder_bounds(i) * 1.001 + 1e-4;
    v_rel = u_occluder_center[i] + u_occluder_axes[i] * (p * half_extent);
    v_index = i;
    gl_Position = u_view_projection * vec4(v_rel, 1.0);
}
