#version 430 core
// particles/fluid/jacobi.comp - one Jacobi iteration of the pressure equation
// (particles/fluid/pressure.glsl): every cell from its neighbours' previous values.
// In: pressure, divergence. Out: pressure.
#include "particles/fluid/grid.glsl"

layout(rg32f, binding = FLUID_IMAGE_DIV) uniform readonly image3D u_div;
layout(r32f, binding = FLUID_IMAGE_PRESSURE) uniform readonly image3D u_p;
layout(r32f, binding = FLUID_IMAGE_PRESSURE_OUT) uniform writeonly image3D u_p_out;

#include "particles/fluid/pressure.glsl"

void main()
{
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (!in_cells(c)) return;
    imageStore(u_p_out, c, vec4(relaxed(c)));
}
