#version 430 core
// particles/voxel_splat.comp - the particles' voxelization (paper section 5): four kernels.
// Splat (default): every live particle (age >= 0, finite position) of the state buffer adds
//   its mass, u_unit in fixed point, to the 8 voxels around it with trilinear weights. A
//   particle's colour is its emitter's fading to the smoke colour, mix(e_k, smoke, s) with
//   s = smoothstep(0, 0.6, age / life) (as sprite.vert), so the colour of a voxel's mass
//   needs only how much of it is "emitter colour k" and how much "smoke": each voxel keeps
//   u_channels sums, one per distinct emitter colour and the smoke's last; a share m goes
//   m - round(s m) to its emitter's channel, round(s m) to the smoke's. Integer atomicAdd:
//   the sums are exact and independent of the order (bit-identical frames). The 8 shares are
//   split axis by axis in integers (x, then y, then z: m1 = round(f m), m0 = m - m1), so
//   they sum to u_unit exactly. Also the range of voxels touched (atomicMin / atomicMax, only
//   where a particle extends it; a work-group reduction in shared memory made the splat 1.4x
//   slower on llvmpipe, its barriers): the march's box.
// Dispatch (VOXEL_DISPATCH, one invocation): the work groups (indirect dispatches) of the
//   two kernels below: the resolve over the touched range widened by RESOLVE_MARGIN voxels
//   (clamped to the grid), the brick clear over the bricks that range covers; none when
//   nothing was touched.
// Brick clear (VOXEL_BRICKS): zeroes those bricks' occupancy.
// Resolve (VOXEL_RESOLVE): per voxel of the range, the sums -> RGBA32F (sigma * colour,
//   sigma), sigma = mass * u_sigma_per_unit (1/m: cross-section / voxel volume / u_unit),
//   colour = the channels' colours weighted by their sums; zeroes the sums for the next
//   frame; and a voxel with mass marks every brick (VOXEL_BRICK^3 voxels) whose samples'
//   trilinear lookups can reach it (voxels b B - 1 .. (b + 1) B of brick b, per axis), so
//   the march skips the others' samples without changing the image. Voxels and bricks
//   outside the range keep older frames' values: the march never reads them (its box is the
//   touched range + 1/2 voxel, so its lookups reach one voxel beyond, two with rounding).
// Voxel (i, j, k) spans [i, i+1] x ... in grid coordinates g = (x - u_lo) / u_h, its centre at
// g = (i, j, k) + 1/2, the texel the march's trilinear lookup puts there.
// Bindings: storage blocks set by app/effects/particles/voxels.py (Slots); the volume and the
// bricks are the image units VOXEL_IMAGE_VOLUME / VOXEL_IMAGE_BRICKS, bound just before the
// dispatches (image units are not Slots-managed).
// Constants: MAX_EMITTERS and the state's layout (PARTICLES_STATE_WORDS 32-bit words per
// particle, PARTICLES_STATE_POS_AGE / _VEL_LIFE the words where those fields start) come from
// Python (noisefx.effects.particles.limits.GLSL_DEFINES): nothing here may repeat them.
#if !defined(MAX_EMITTERS) || !defined(PARTICLES_STATE_WORDS)
#error "particles/voxel_splat.comp: the limits come from noisefx.effects.particles.limits"
#endif
#if !defined(PARTICLES_STATE_POS_AGE) || !defined(PARTICLES_STATE_VEL_LIFE)
#error "particles/voxel_splat.comp: the layout comes from noisefx.effects.particles.limits"
#endif

// Work groups, the brick size and the image units come from Python
// (noisefx.effects.particles.limits: SPLAT_GROUP, RESOLVE_GROUP, VOXEL_BRICK, VOXEL_IMAGES).
#if !defined(VOXEL_SPLAT_GROUP) || !defined(VOXEL_RESOLVE_GROUP_X) || !defined(VOXEL_BRICK) || !defined(VOXEL_IMAGE_VOLUME)
#error "particles/voxel_splat.comp: its layout comes from noisefx.effects.particles.limits"
#endif
#define RESOLVE_MARGIN 2
#define RESOLVE_GROUP uvec3(uint(VOXEL_RESOLVE_GROUP_X), uint(VOXEL_RESOLVE_GROUP_Y), uint(VOXEL_RESOLVE_GROUP_Z))

#if defined(VOXEL_RESOLVE) || defined(VOXEL_BRICKS)
layout(local_size_x = VOXEL_RESOLVE_GROUP_X, local_size_y = VOXEL_RESOLVE_GROUP_Y, local_size_z = VOXEL_RESOLVE_GROUP_Z) in;
#elif defined(VOXEL_DISPATCH)
layout(local_size_x = 1) in;
#else
layout(local_size_x = VOXEL_SPLAT_GROUP) in;
#endif

layout(std430) buffer VoxelAccum { uint accum[]; };     // u_channels words per voxel
layout(std430) buffer VoxelBounds { uint bounds[8]; };  // min voxel xyz, -, max voxel xyz, -

uniform ivec3 u_cells;
uniform int u_channels;             // distinct emitter colours + 1 (the smoke)

// the resolved range: touched voxels +- RESOLVE_MARGIN, in the grid (empty: lo > hi)
void resolve_range(out ivec3 lo, out ivec3 hi)
{
    lo = max(ivec3(min(uvec3(bounds[0], bounds[1], bounds[2]), uvec3(1u << 30)))
             - RESOLVE_MARGIN, ivec3(0));
    hi = min(ivec3(bounds[4], bounds[5], bounds[6]) + RESOLVE_MARGIN, u_cells - 1);
}

#if defined(VOXEL_DISPATCH)

layout(std430) writeonly buffer VoxelDispatch { uint groups[6]; };  // resolve xyz, bricks xyz

void main()
{
    ivec3 lo, hi;
    resolve_range(lo, hi);
    bool empty = any(greaterThan(lo, hi));
    uvec3 n = empty ? uvec3(0u) : (uvec3(hi - lo) + RESOLVE_GROUP) / RESOLVE_GROUP;
    uvec3 b = empty ? uvec3(0u)
            : (uvec3(hi / VOXEL_BRICK - lo / VOXEL_BRICK) + RESOLVE_GROUP) / RESOLVE_GROUP;
    groups[0] = n.x;
    groups[1] = n.y;
    groups[2] = n.z;
    groups[3] = b.x;
    groups[4] = b.y;
    groups[5] = b.z;
}

#elif defined(VOXEL_BRICKS)

layout(r8ui, binding = VOXEL_IMAGE_BRICKS) uniform writeonly uimage3D u_bricks;

void main()
{
    ivec3 lo, hi;
    resolve_range(lo, hi);
    ivec3 c = lo / VOXEL_BRICK + ivec3(gl_GlobalInvocationID);
    if (any(greaterThan(c, hi / VOXEL_BRICK))) return;
    imageStore(u_bricks, c, uvec4(0u));
}

#elif defined(VOXEL_RESOLVE)

layout(rgba32f, binding = VOXEL_IMAGE_VOLUME) uniform writeonly image3D u_volume;
layout(r8ui, binding = VOXEL_IMAGE_BRICKS) uniform writeonly uimage3D u_bricks;
uniform float u_sigma_per_unit;     // extinction (1/m) of one fixed-point unit of mass
uniform vec3 u_channel_color[MAX_EMITTERS + 1];   // linear colour per channel (smoke last)

void main()
{
    ivec3 lo, hi;
    resolve_range(lo, hi);
    ivec3 c = lo + ivec3(gl_GlobalInvocationID);
    if (any(greaterThan(c, hi))) return;
    uint v = uint(u_channels) * uint(c.x + u_cells.x * (c.y + u_cells.y * c.z));
    float mass = 0.0;
    vec3 rgb = vec3(0.0);
    for (int k = 0; k < u_channels; ++k) {
        float m = float(accum[v + uint(k)]);
        mass += m;
        rgb += m * u_channel_color[k];
        accum[v + uint(k)] = 0u;
    }
    imageStore(u_volume, c, vec4(rgb, mass) * u_sigma_per_unit);
    if (mass == 0.0) return;
    // bricks b with b B - 1 <= c <= (b + 1) B: from ceil(c / B) - 1 to floor((c + 1) / B)
    ivec3 b0 = max((c + VOXEL_BRICK - 1) / VOXEL_BRICK - 1, ivec3(0));
    ivec3 b1 = min((c + 1) / VOXEL_BRICK, (u_cells - 1) / VOXEL_BRICK);
    for (int z = b0.z; z <= b1.z; ++z)
        for (int y = b0.y; y <= b1.y; ++y)
            for (int x = b0.x; x <= b1.x; ++x)
                imageStore(u_bricks, ivec3(x, y, z), uvec4(1u));
}

#else

layout(std430) readonly buffer VoxelState { uint state[]; };   // PARTICLES_STATE_WORDS each
#include "particles/emitters.glsl"

uniform uint u_count;               // particles in the pool
uniform uint u_row;                 // invocations per row of the 2D dispatch
uniform vec3 u_lo;                  // the grid's lower corner, simulation coordinates
uniform vec3 u_inv_h;               // 1 / voxel size, 1/m
uniform uint u_unit;                // one particle's mass in fixed point (a power of two)
uniform int u_emitter_channel[MAX_EMITTERS];   // the channel of each emitter's colour

void add(in ivec3 c, in uint m, in float s, in uint channel)
{
    if (m == 0u || any(lessThan(c, ivec3(0))) || any(greaterThanEqual(c, u_cells))) return;
    uint v = uint(u_channels) * uint(c.x + u_cells.x * (c.y + u_cells.y * c.z));
    uint smoke = min(uint(s * float(m) + 0.5), m);
    if (smoke != m) atomicAdd(accum[v + channel], m - smoke);
    if (smoke != 0u) atomicAdd(accum[v + uint(u_channels - 1)], smoke);
}

// m1 = round(f m), m0 = m - m1: two integer shares summing to m exactly
uvec2 split(in uint m, in float f)
{
    uint m1 = min(uint(f * float(m) + 0.5), m);
    return uvec2(m - m1, m1);
}

void main()
{
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * u_row;
    if (i >= u_count) return;
    uint b = uint(PARTICLES_STATE_WORDS) * i;
    uint pa = b + uint(PARTICLES_STATE_POS_AGE);
    vec4 pos_age = uintBitsToFloat(uvec4(state[pa], state[pa + 1u], state[pa + 2u],
                                         state[pa + 3u]));
    float life = max(uintBitsToFloat(state[b + uint(PARTICLES_STATE_VEL_LIFE) + 3u]), 1e-6);
    // grid coordinates of the particle relative to the voxel centres
    vec3 g = (pos_age.xyz - u_lo) * u_inv_h - 0.5;
    // unborn (age < 0, or NaN), non-finite or with no voxel in reach: nothing to add
    if (!(pos_age.w >= 0.0 && all(greaterThanEqual(g, vec3(-1.0)))
          && all(lessThan(g, vec3(u_cells))))) return;
    vec3 c0 = floor(g);
    ivec3 i0 = ivec3(c0);
    vec3 f = g - c0;
    int k = particle_emitter(int(i));
    uint channel = uint(u_emitter_channel[k]);
    float s = smoothstep(0.0, 0.6, clamp(pos_age.w / life, 0.0, 1.0));

    // the touched range, only where this particle extends it (the bounds only shrink / grow
    // monotonically during a splat, so a stale read can cost an atomic, never miss one)
    uvec3 a = uvec3(max(i0, ivec3(0)));
    uvec3 z = uvec3(min(i0 + 1, u_cells - 1));
    if (a.x < bounds[0]) atomicMin(bounds[0], a.x);
    if (a.y < bounds[1]) atomicMin(bounds[1], a.y);
    if (a.z < bounds[2]) atomicMin(bounds[2], a.z);
    if (z.x > bounds[4]) atomicMax(bounds[4], z.x);
    if (z.y > bounds[5]) atomicMax(bounds[5], z.y);
    if (z.z > bounds[6]) atomicMax(bounds[6], z.z);

    // the 8 shares: x, then y, then z
    uvec2 mx = split(u_unit, f.x);
    for (int x = 0; x < 2; ++x) {
        uvec2 my = split(mx[x], f.y);
        for (int y = 0; y < 2; ++y) {
            uvec2 mz = split(my[y], f.z);
            add(i0 + ivec3(x, y, 0), mz[0], s, channel);
            add(i0 + ivec3(x, y, 1), mz[1], s, channel);
        }
    }
}

#endif
