#version 430 core
// particles/fluid/solids.comp - the static cell info (particles/fluid/info.glsl), once per
// grid, one texel per state texel: x = 1 where the cell's centre is inside an occluder or
// below the ground (FLUID_GROUND)
// (occluders_sdf < 0 at simulation coordinates: the occluder uniforms are made relative to
// the simulation origin), y = 1 / diagonal of the pressure equation (sum of 1/h^2 over the
// faces towards fluid neighbours, and the open top; 0 for solid or enclosed cells), z = the
// free faces' bits (a face is fixed on a closed wall or beside a solid cell).
// Out: cell info. Twin: twin/fluid.py (cell_info).
#include "particles/fluid/grid.glsl"
#include "lib/occluders.glsl"

layout(rgba32f, binding = FLUID_IMAGE_INFO) uniform writeonly image3D u_info;

uniform vec3 u_inv_h2;       // 1 / h^2 per axis
#ifdef FLUID_GROUND
uniform sampler2D u_ground;  // (nx, nz): the ground's height at each column's centre, sim. y
#endif

bool solid_at(in ivec3 c)
{
    vec3 centre = u_lo + (vec3(c) + 0.5) * u_h;
#ifdef FLUID_GROUND
    if (centre.y < texelFetch(u_ground, c.xz, 0).r) return true;    // below the ground
#endif
    return occluders_sdf(centre) < 0.0;
}

// the a-face at index f (inside its range) is free: not on a closed wall, no solid beside it
bool free_face(in int a, in ivec3 f)
{
    ivec3 e = FLUID_AXIS[a];
    if (f[a] == 0) return false;
    if (f[a] == u_cells[a]) return a == 1 && u_open_top != 0 && !solid_at(f - e);
    return !solid_at(f - e) && !solid_at(f);
}

void main()
{
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (any(greaterThan(c, u_cells))) return;
    int faces = 0;
    for (int a = 0; a < 3; ++a) {
        if (valid_face(a, c) && free_face(a, c)) faces |= 1 << a;
    }
    float s = 0.0;
    float inv_diag = 0.0;
    if (in_cells(c)) {
        s = solid_at(c) ? 1.0 : 0.0;
        float diag = 0.0;
        for (int a = 0; a < 3; ++a) {
            for (int side = -1; side <= 1; side += 2) {
                ivec3 n = c + side * FLUID_AXIS[a];
                if (in_cells(n)) {
                    if (!solid_at(n)) diag += u_inv_h2[a];
                } else if (a == 1 && side > 0 && u_open_top != 0) {
                    diag += u_inv_h2[a];
                }
            }
        }
        inv_diag = (s > 0.5 || diag == 0.0) ? 0.0 : 1.0 / diag;
    }
    imageStore(u_info, c, vec4(s, inv_diag, float(faces), 0.0));
}
