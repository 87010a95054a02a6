#version 430 core
// particles/fluid/rbgs.comp - one colour of a red-black Gauss-Seidel iteration of the
// pressure equation (particles/fluid/pressure.glsl), over-relaxed (SOR: p += omega (p_GS -
// p); omega = 1 plain Gauss-Seidel), in place: the cells with
// (i + j + k) % 2 == u_parity, whose six neighbours all have the other colour, so the result
// does not depend on the order the invocations run in. Invocation x covers every other cell
// (half the threads of a full grid). In place on the pressure; in: divergence.
#include "particles/fluid/grid.glsl"

layout(rg32f, binding = FLUID_IMAGE_DIV) uniform readonly image3D u_div;
layout(r32f, binding = FLUID_IMAGE_PRESSURE) uniform image3D u_p;

#include "particles/fluid/pressure.glsl"

uniform int u_parity;        // 0: red (first), 1: black
uniform float u_omega;       // over-relaxation: 1 Gauss-Seidel, (1, 2) SOR

void main()
{
    ivec3 id = ivec3(gl_GlobalInvocationID);
    ivec3 c = ivec3(2 * id.x + ((id.y + id.z + u_parity) & 1), id.y, id.z);
    if (!in_cells(c)) return;
    float p = imageLoad(u_p, c).r;
    imageStore(u_p, c, vec4(p + u_omega * (relaxed(c) - p)));
}
