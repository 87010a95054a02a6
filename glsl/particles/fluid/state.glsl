// particles/fluid/state.glsl - reading the state image u_state (declared by the kernel before
// this include, after particles/fluid/grid.glsl): clamped loads of one staggered array and its
// trilinear samples at grid coordinates. Twin: app/effects/particles/twin/fluid.py.
#ifndef PARTICLES_FLUID_STATE_GLSL
#define PARTICLES_FLUID_STATE_GLSL

// component a (0 u, 1 v, 2 w) at face index c, clamped into its own range
float load_face(in int a, in ivec3 c)
{
    return imageLoad(u_state, clamp(c, ivec3(0), face_max(a)))[a];
}

// trilinear sample of channel a at array coordinates x (index units), clamped to [0, top]
// (constant extrapolation beyond an array's ends)
float trilinear(in int a, in vec3 x, in ivec3 top)
{
    x = clamp(x, vec3(0.0), vec3(top));
    ivec3 i = min(ivec3(x), top - 1);            // floor, x >= 0; top >= 3 (cells >= 4)
    vec3 f = x - vec3(i);
    float c000 = imageLoad(u_state, i)[a];
    float c100 = imageLoad(u_state, i + ivec3(1, 0, 0))[a];
    float c010 = imageLoad(u_state, i + ivec3(0, 1, 0))[a];
    float c110 = imageLoad(u_state, i + ivec3(1, 1, 0))[a];
    float c001 = imageLoad(u_state, i + ivec3(0, 0, 1))[a];
    float c101 = imageLoad(u_state, i + ivec3(1, 0, 1))[a];
    float c011 = imageLoad(u_state, i + ivec3(0, 1, 1))[a];
    float c111 = imageLoad(u_state, i + ivec3(1, 1, 1))[a];
    float c00 = mix(c000, c100, f.x);
    float c10 = mix(c010, c110, f.x);
    float c01 = mix(c001, c101, f.x);
    float c11 = mix(c011, c111, f.x);
    return mix(mix(c00, c10, f.y), mix(c01, c11, f.y), f.z);
}

// velocity component a at grid coordinates g (face a's array sits half a cell off on the
// other two axes)
float sample_face(in int a, in vec3 g)
{
    return trilinear(a, g - 0.5 + 0.5 * vec3(FLUID_AXIS[a]), face_max(a));
}

// temperature at grid coordinates g (cell centres at i + 1/2)
float sample_temperature(in vec3 g)
{
    return trilinear(3, g - 0.5, u_cells - 1);
}

// velocity at the centre of cell c (clamped into the grid): the mean of its two faces per axis
vec3 centre_velocity(in ivec3 c)
{
    c = clamp(c, ivec3(0), u_cells - 1);
    return 0.5 * vec3(load_face(0, c) + load_face(0, c + FLUID_AXIS[0]),
                      load_face(1, c) + load_face(1, c + FLUID_AXIS[1]),
                      load_face(2, c) + load_face(2, c + FLUID_AXIS[2]));
}

#endif
