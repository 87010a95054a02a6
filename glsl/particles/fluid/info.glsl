// particles/fluid/info.glsl - the static cell info (solids.comp), one texel per state texel:
// x = 1 in solid cells (centre inside an occluder), y = 1 / (the pressure equation's
// diagonal) in fluid cells (0 in solid or enclosed ones), z = bit a set when the a-face at
// this index exists and is free (bit 0 u, 1 v, 2 w). A face is fixed (normal velocity 0,
// Neumann for the pressure) on a closed wall or beside a solid cell: free-slip, only the
// normal component is held. Include after particles/fluid/grid.glsl.
#ifndef PARTICLES_FLUID_INFO_GLSL
#define PARTICLES_FLUID_INFO_GLSL

layout(rgba32f, binding = FLUID_IMAGE_INFO) uniform readonly image3D u_info;

bool solid(in ivec3 c)
{
    return imageLoad(u_info, c).x > 0.5;
}

bool face_free(in vec4 info, in int a)
{
    return ((int(info.z) >> a) & 1) != 0;
}

#endif
