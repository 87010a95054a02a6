#version 430 core
// particles/fluid/confine.comp - vorticity confinement (Fedkiw, Stam, Jensen 2001): at each
// cell f = epsilon h (N x omega), N = grad|omega| / |grad|omega|| (central differences,
// clamped; 0 where the gradient vanishes), h the mean cell edge; a face takes the mean of its
// two cells' (the cell below at the open top) and u += dt f, clamped to +-max_speed; fixed
// faces stay 0. In place on the state; in: curl, cell info.
// Twin: twin/fluid.py (confine).
#include "particles/fluid/grid.glsl"
#include "particles/fluid/info.glsl"

layout(rgba32f, binding = FLUID_IMAGE_STATE) uniform image3D u_state;
layout(rgba32f, binding = FLUID_IMAGE_CURL) uniform readonly image3D u_curl;

uniform float u_confine_dt;      // vorticity * mean cell edge * dt
uniform float u_max_speed;

float curl_norm(in ivec3 c)
{
    return imageLoad(u_curl, clamp(c, ivec3(0), u_cells - 1)).w;
}

// N x omega at cell c (inside the grid; 0 in solid cells, whose omega is 0)
vec3 confinement(in ivec3 c)
{
    vec3 grad = vec3(curl_norm(c + FLUID_AXIS[0]) - curl_norm(c - FLUID_AXIS[0]),
                     curl_norm(c + FLUID_AXIS[1]) - curl_norm(c - FLUID_AXIS[1]),
                     curl_norm(c + FLUID_AXIS[2]) - curl_norm(c - FLUID_AXIS[2]))
                * (0.5 * u_inv_h);
    float len = length(grad);
    if (!(len > 0.0)) return vec3(0.0);
    return cross(grad / len, imageLoad(u_curl, c).xyz);
}

void main()
{
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (any(greaterThan(c, u_cells))) return;
    vec4 state = imageLoad(u_state, c);
    vec4 info = imageLoad(u_info, c);
    for (int a = 0; a < 3; ++a) {
        if (!face_free(info, a)) continue;
        ivec3 before = c - FLUID_AXIS[a];
        float f = c[a] == u_cells[a] ? confinement(before)[a]
                                     : 0.5 * (confinement(before)[a] + confinement(c)[a]);
        state[a] = clamp(state[a] + u_confine_dt * f, -u_max_speed, u_max_speed);
    }
    imageStore(u_state, c, state);
}
