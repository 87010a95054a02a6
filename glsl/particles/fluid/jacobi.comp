#version 430 core
// particles/fluid/jacobi.comp - one Jacobi iteration of the pressure equation
// (particles/fluid/pressure.glsl): every cell from its neighbours' previous values.
// In: pressure (binding 4), divergence (3). Out: pressure (5).
#include "particles/fluid/grid.glsl"

layout(rg32f, binding = 3) uniform readonly image3D u_div;
layout(r32f, binding = 4) uniform readonly image3D u_p;
layout(r32f, binding = 5) uniform writeonly image3D u_p_out;

#include "particles/fluid/pressure.glsl"

void main()
{
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (!in_cells(c)) return;
    imageStore(u_p_out, c, vec4(relaxed(c)));
}
