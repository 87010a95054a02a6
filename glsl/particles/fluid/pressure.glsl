// particles/fluid/pressure.glsl - one relaxation of the pressure equation at a fluid cell:
// sum over the faces of (p_n - p) / h^2 = div u, with p_n = 0 beyond the open top (Dirichlet)
// and no term across a fixed face (Neumann: solid neighbours hold p = 0 and their term is
// absent from the diagonal, which solids.comp stored inverted in the cell info and
// divergence.comp copied beside div u; 0 for solid and enclosed cells). The kernel declares
// u_p (binding 4) and u_div (binding 3, rg32f) before this include. Twin: twin/fluid.py (relax).
#ifndef PARTICLES_FLUID_PRESSURE_GLSL
#define PARTICLES_FLUID_PRESSURE_GLSL

uniform vec3 u_inv_h2;       // 1 / h^2 per axis

float p_at(in ivec3 c)
{
    return in_cells(c) ? imageLoad(u_p, c).r : 0.0;
}

float relaxed(in ivec3 c)
{
    vec2 rhs = imageLoad(u_div, c).xy;          // div u, 1 / diagonal
    if (rhs.y == 0.0) return 0.0;
    float sum = u_inv_h2.x * (p_at(c - FLUID_AXIS[0]) + p_at(c + FLUID_AXIS[0]))
                + u_inv_h2.y * (p_at(c - FLUID_AXIS[1]) + p_at(c + FLUID_AXIS[1]))
                + u_inv_h2.z * (p_at(c - FLUID_AXIS[2]) + p_at(c + FLUID_AXIS[2]));
    return (sum - rhs.x) * rhs.y;
}

#endif
