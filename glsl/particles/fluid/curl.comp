#version 430 core
// particles/fluid/curl.comp - vorticity at cell centres for the confinement: omega = curl of
// the cell-centred velocity (central differences over 2h; neighbours clamped into the grid),
// |omega| in w; 0 in solid cells. In: state, cell info. Out: curl.
// Twin: twin/fluid.py (curl).
#include "particles/fluid/grid.glsl"
#include "particles/fluid/info.glsl"

layout(rgba32f, binding = FLUID_IMAGE_STATE) uniform readonly image3D u_state;
layout(rgba32f, binding = FLUID_IMAGE_CURL) uniform writeonly image3D u_curl;

#include "particles/fluid/state.glsl"

void main()
{
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (!in_cells(c)) return;
    if (solid(c)) {
        imageStore(u_curl, c, vec4(0.0));
        return;
    }
    vec3 dx = (centre_velocity(c + FLUID_AXIS[0]) - centre_velocity(c - FLUID_AXIS[0]))
              * (0.5 * u_inv_h.x);
    vec3 dy = (centre_velocity(c + FLUID_AXIS[1]) - centre_velocity(c - FLUID_AXIS[1]))
              * (0.5 * u_inv_h.y);
    vec3 dz = (centre_velocity(c + FLUID_AXIS[2]) - centre_velocity(c - FLUID_AXIS[2]))
              * (0.5 * u_inv_h.z);
    vec3 omega = vec3(dy.z - dz.y, dz.x - dx.z, dx.y - dy.x);
    imageStore(u_curl, c, vec4(omega, length(omega)));
}
