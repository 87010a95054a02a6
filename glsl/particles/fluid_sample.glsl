// particles/fluid_sample.glsl - the grid fluid's velocity (and temperature) at a point, for
// any stage (the particles' transform-feedback step samples it per particle).
// Uniforms: FluidGrid.bind(program) (app/effects/particles/fluid.py): u_fluid_velocity = the
// state texture (RGBA32F, cells + 1 texels per axis, GL_LINEAR: u, v, w of the staggered
// faces, temperature of the cells; see particles/fluid/grid.glsl), u_fluid_lo (the box's
// lower corner), u_fluid_inv_h (1 / cell size), u_fluid_cells, u_fluid_ambient.
// fluid_velocity(p): m/s at simulation-coordinate p (metres, world minus the pass's origin),
// each component trilinear between its own faces (clamped at the array's ends, like the
// solver's advection); vec3(0) outside the box. fluid_temperature(p): trilinear between
// cell centres; ambient outside the box.
#ifndef PARTICLES_FLUID_SAMPLE_GLSL
#define PARTICLES_FLUID_SAMPLE_GLSL

uniform sampler3D u_fluid_velocity;
uniform vec3 u_fluid_lo;
uniform vec3 u_fluid_inv_h;
uniform vec3 u_fluid_cells;
uniform float u_fluid_ambient;

bool fluid_inside(in vec3 g)
{
    return all(greaterThanEqual(g, vec3(0.0))) && all(lessThanEqual(g, u_fluid_cells));
}

vec3 fluid_velocity(in vec3 p)
{
    vec3 g = (p - u_fluid_lo) * u_fluid_inv_h;             // grid coordinates (cells)
    if (!fluid_inside(g)) return vec3(0.0);
    vec3 n = u_fluid_cells;
    vec3 size = n + 1.0;
    // texel (i, j, k) holds u at grid (i, j + 1/2, k + 1/2): its centre, (i + 1/2, ...) in
    // texels, is g + (1/2, 0, 0); clamp to the centres of the array's own texels
    vec3 tu = clamp(g + vec3(0.5, 0.0, 0.0), vec3(0.5), vec3(n.x + 0.5, n.y - 0.5, n.z - 0.5));
    vec3 tv = clamp(g + vec3(0.0, 0.5, 0.0), vec3(0.5), vec3(n.x - 0.5, n.y + 0.5, n.z - 0.5));
    vec3 tw = clamp(g + vec3(0.0, 0.0, 0.5), vec3(0.5), vec3(n.x - 0.5, n.y - 0.5, n.z + 0.5));
    return vec3(texture(u_fluid_velocity, tu / size).x,
                texture(u_fluid_velocity, tv / size).y,
                texture(u_fluid_velocity, tw / size).z);
}

float fluid_temperature(in vec3 p)
{
    vec3 g = (p - u_fluid_lo) * u_fluid_inv_h;
    if (!fluid_inside(g)) return u_fluid_ambient;
    vec3 t = clamp(g, vec3(0.5), u_fluid_cells - 0.5);    // cell i's centre is texel i's
    return texture(u_fluid_velocity, t / (u_fluid_cells + 1.0)).w;
}

#endif
