#version 430 core
// particles/fluid/gradient.comp - the projection's last step: u -= grad p on every free face
// ((p_after - p_before) / h; p = 0 beyond the open top); fixed faces (0 since advect.comp) and
// padding untouched. In place on the state; in: pressure, cell info.
// Twin: twin/fluid.py (subtract).
#include "particles/fluid/grid.glsl"
#include "particles/fluid/info.glsl"

layout(rgba32f, binding = FLUID_IMAGE_STATE) uniform image3D u_state;
layout(r32f, binding = FLUID_IMAGE_PRESSURE) uniform readonly image3D u_p;

void main()
{
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (any(greaterThan(c, u_cells))) return;
    int faces = int(imageLoad(u_info, c).z);
    if (faces == 0) return;
    vec4 s = imageLoad(u_state, c);
    // p of this cell; 0 beyond the open top (the only free face with c outside the cells)
    float p = c.y == u_cells.y ? 0.0 : imageLoad(u_p, c).r;
    if ((faces & 1) != 0) s.x -= (p - imageLoad(u_p, c - ivec3(1, 0, 0)).r) * u_inv_h.x;
    if ((faces & 2) != 0) s.y -= (p - imageLoad(u_p, c - ivec3(0, 1, 0)).r) * u_inv_h.y;
    if ((faces & 4) != 0) s.z -= (p - imageLoad(u_p, c - ivec3(0, 0, 1)).r) * u_inv_h.z;
    imageStore(u_state, c, s);
}
