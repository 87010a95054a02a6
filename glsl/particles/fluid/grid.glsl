// particles/fluid/grid.glsl - the fluid grid's shape and work groups, shared by its kernels.
// A staggered (MAC) grid of u_cells cells of size u_h (metres) from u_lo (simulation
// coordinates). "Grid coordinates" g = (x - u_lo) / u_h: cell (i, j, k) spans [i, i+1] x ...,
// the x-face (i, j, k) (u) sits at (i, j + 1/2, k + 1/2), y-faces (v) at (i + 1/2, j, k + 1/2),
// z-faces (w) at (i + 1/2, j + 1/2, k). The state texture (u_cells + 1 texels per axis) holds
// (u, v, w, T) at index (i, j, k): the three faces and the cell's temperature; indices outside
// an array's own range (face_max / u_cells - 1) are padding (0; T = ambient).
// Image units (bound just before each dispatch by app/effects/particles/fluid.py, so they are
// not Slots-managed; numbers from FLUID_IMAGES): FLUID_IMAGE_STATE (in / in place), _STATE_OUT,
// _INFO (cell info), _DIV (divergence), _PRESSURE (in / in place), _PRESSURE_OUT, _CURL.
#ifndef PARTICLES_FLUID_GRID_GLSL
#define PARTICLES_FLUID_GRID_GLSL

// the work group, the image units (FLUID_IMAGE_*) and the limits come from Python
// (noisefx.effects.particles.limits: FLUID_GROUP, FLUID_IMAGES) as defines
#if !defined(FLUID_GROUP_X) || !defined(FLUID_IMAGE_STATE) || !defined(FLUID_IMAGE_CURL)
#error "particles/fluid/grid.glsl: FLUID_GROUP_* and FLUID_IMAGE_* come from noisefx.effects.particles.limits"
#endif
layout(local_size_x = FLUID_GROUP_X, local_size_y = FLUID_GROUP_Y, local_size_z = FLUID_GROUP_Z) in;

uniform ivec3 u_cells;      // cells along x, y, z
uniform vec3 u_lo;          // the box's lower corner, simulation coordinates (metres)
uniform vec3 u_h;           // cell size, metres
uniform vec3 u_inv_h;       // 1 / u_h
uniform int u_open_top;     // 1: the y = hi wall is open (pressure 0 beyond it)

const ivec3 FLUID_AXIS[3] = ivec3[3](ivec3(1, 0, 0), ivec3(0, 1, 0), ivec3(0, 0, 1));

// largest index of the faces normal to axis a (one more than the cells along a)
ivec3 face_max(in int a)
{
    return u_cells - 1 + FLUID_AXIS[a];
}

bool in_cells(in ivec3 c)
{
    return all(greaterThanEqual(c, ivec3(0))) && all(lessThan(c, u_cells));
}

bool valid_face(in int a, in ivec3 f)
{
    return all(greaterThanEqual(f, ivec3(0))) && all(lessThanEqual(f, face_max(a)));
}

#endif
