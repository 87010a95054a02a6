#version 430 core
// particles/fluid/divergence.comp - div u of each fluid cell (its six faces; 0 in solid
// cells), 1/s, and, with u_zero_pressure, the pressure's zero start (otherwise the last
// step's pressure is the first guess: warm start). In: state, cell info.
// Out: (divergence, the cell's inverse pressure diagonal) (what the iterations read),
// pressure. Twin: twin/fluid.py (divergence).
#include "particles/fluid/grid.glsl"
#include "particles/fluid/info.glsl"

layout(rgba32f, binding = FLUID_IMAGE_STATE) uniform readonly image3D u_state;
layout(rg32f, binding = FLUID_IMAGE_DIV) uniform writeonly image3D u_div;
layout(r32f, binding = FLUID_IMAGE_PRESSURE) uniform writeonly image3D u_p;

uniform int u_zero_pressure;     // 1: the projection starts from p = 0 (no warm start)

void main()
{
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (!in_cells(c)) return;
    vec4 info = imageLoad(u_info, c);
    float d = 0.0;
    if (info.x < 0.5) {
        vec4 s = imageLoad(u_state, c);
        d = (imageLoad(u_state, c + FLUID_AXIS[0]).x - s.x) * u_inv_h.x
            + (imageLoad(u_state, c + FLUID_AXIS[1]).y - s.y) * u_inv_h.y
            + (imageLoad(u_state, c + FLUID_AXIS[2]).z - s.z) * u_inv_h.z;
    }
    imageStore(u_div, c, vec4(d, info.y, 0.0, 0.0));
    if (u_zero_pressure != 0) imageStore(u_p, c, vec4(0.0));
}
