#version 430 core
// particles/sprite_splat.comp - the particles' sprites splatted by compute instead of drawn as
// GL points (particles.sprites = "splat"): the same footprint, colour and depth test as
// sprite.vert / sprite.frag, summed exactly in fixed point. Two kernels:
// Splat (default, one invocation per particle): a live particle (age >= 0) whose centre lies
//   in the clip volume (as a GL point's vertex must) is projected; its sprite covers the
//   pixels whose centres lie in the square of side D = sprite_diameter(w) around its window
//   position c (half-open, [c - D/2, c + D/2) per axis, as llvmpipe rasterizes a point), each
//   with the weight sprite_weight(2 (pixel centre - c) / D) (gl_PointCoord * 2 - 1 of the
//   fragment). A covered pixel whose opaque depth (the depth copy) is not behind the
//   particle's window depth adds nothing (the points' depth test: GREATER under reversed-Z,
//   LESS otherwise). Each channel of colour * weight is rounded to fixed point,
//   uint(v * u_scale + 0.5), and added to the pixel's sums by atomicAdd: integer sums are exact
//   and independent of the order (bit-identical frames). A sprite whose pixel box is wider or
//   taller than SPRITE_SPLAT_TILE pixels is not drawn here but appended to the tile list (one
//   invocation's loop over up to 64 x 64 pixels would hold its whole SIMD batch). The box of
//   pixels covered by any sprite is kept (atomicMin / atomicMax, only where a sprite extends
//   it): the resolve draws only that box.
// Tiled (SPRITE_SPLAT_TILED, one work group of SPRITE_SPLAT_TILE^2 invocations per listed
//   sprite; groups loop over the list when it holds more than the dispatch's groups): the same
//   sprite, each invocation taking every SPRITE_SPLAT_TILE-th pixel of the box in x and y.
// u_scale is chosen in Python so that no pixel's 32-bit sum can overflow
// (app/effects/particles/splat.py: fixed_scale). The resolve (sprite_resolve.frag) adds the
// sums / u_scale into the HDR target and zeroes them.
// Bindings: storage blocks set by app/effects/particles/splat.py (Slots); the depth copy is a
// texture unit. Constants: MAX_EMITTERS, the state's layout, the work-group size, the tile and
// the words per pixel come from Python (noisefx.effects.particles.limits.GLSL_DEFINES);
// DEPTH_REVERSED from the host's depth convention.
#if !defined(PARTICLES_STATE_WORDS) || !defined(PARTICLES_STATE_POS_AGE) || !defined(PARTICLES_STATE_VEL_LIFE)
#error "particles/sprite_splat.comp: the state's layout comes from noisefx.effects.particles.limits"
#endif
#if !defined(SPRITE_SPLAT_GROUP) || !defined(SPRITE_SPLAT_TILE) || !defined(SPRITE_SPLAT_WORDS)
#error "particles/sprite_splat.comp: its layout comes from noisefx.effects.particles.limits"
#endif
#ifndef DEPTH_REVERSED
#error "particles/sprite_splat.comp: DEPTH_REVERSED comes from the host's depth convention"
#endif

#include "particles/emitters.glsl"
#include "particles/sprite.glsl"

#if defined(SPRITE_SPLAT_TILED)
layout(local_size_x = SPRITE_SPLAT_TILE, local_size_y = SPRITE_SPLAT_TILE) in;
#else
layout(local_size_x = SPRITE_SPLAT_GROUP) in;
#endif

layout(std430) readonly buffer SpriteState { uint state[]; };   // PARTICLES_STATE_WORDS each
layout(std430) buffer SpriteAccum { uint accum[]; };   // SPRITE_SPLAT_WORDS (r, g, b) per pixel
// the tile list: its indirect dispatch (groups x, y, z), its length, the particle indices
layout(std430) buffer SpriteTiles { uint tile_groups[3]; uint tile_count; uint tiles[]; };
// the box of pixels any sprite covers: min x, y, -, -, max x, y, -, - (the resolve's quad)
layout(std430) buffer SpriteBounds { uint bounds[8]; };

uniform sampler2D u_depth_copy;
uniform mat4 u_view_projection;     // camera-relative
uniform vec3 u_offset;              // origin - camera
uniform uint u_count;               // particles in the pool
uniform ivec2 u_size;               // the target, pixels
uniform float u_scale;              // fixed-point units per unit of linear HDR
uniform uint u_max_groups;          // the most work groups the tiled dispatch may ask for

struct Sprite {
    vec2 center;                    // window coordinates, pixels
    float diameter;                 // pixels
    float depth;                    // window depth of the particle
    vec3 color;                     // linear HDR at weight 1
    ivec2 lo, hi;                   // the covered pixel box on the target (inclusive)
};

// particle i's sprite; false when it adds nothing (unborn, behind the camera, outside the clip
// volume or with no pixel on the target)
bool sprite_of(in uint i, out Sprite sp)
{
    uint b = uint(PARTICLES_STATE_WORDS) * i;
    uint pa = b + uint(PARTICLES_STATE_POS_AGE);
    vec4 pos_age = uintBitsToFloat(uvec4(state[pa], state[pa + 1u], state[pa + 2u],
                                         state[pa + 3u]));
    float life = uintBitsToFloat(state[b + uint(PARTICLES_STATE_VEL_LIFE) + 3u]);
    vec4 clip = u_view_projection * vec4(pos_age.xyz + u_offset, 1.0);
#if DEPTH_REVERSED
    float z_lo = 0.0;               // clip control zero-to-one: 0 <= z <= w
#else
    float z_lo = -clip.w;
#endif
    // (NaN fails every comparison: not drawn)
    if (!(pos_age.w >= 0.0 && clip.w > 0.0 && abs(clip.x) <= clip.w && abs(clip.y) <= clip.w
          && clip.z >= z_lo && clip.z <= clip.w)) return false;
    vec3 ndc = clip.xyz / clip.w;
    sp.center = (ndc.xy * 0.5 + 0.5) * vec2(u_size);
#if DEPTH_REVERSED
    sp.depth = ndc.z;
#else
    sp.depth = ndc.z * 0.5 + 0.5;
#endif
    int k = particle_emitter(int(i));
    sp.diameter = sprite_diameter(clip.w, k, sprite_age(pos_age.w, life));
    sp.color = sprite_color(k, pos_age.w, life, pos_age.xyz + u_offset);
    // pixel p is covered when c - D/2 <= p + 1/2 < c + D/2
    vec2 half_d = vec2(0.5 * sp.diameter);
    sp.lo = max(ivec2(ceil(sp.center - half_d - 0.5)), ivec2(0));
    sp.hi = min(ivec2(ceil(sp.center + half_d - 0.5)) - 1, u_size - 1);
    return all(lessThanEqual(sp.lo, sp.hi));
}

void add_pixel(in Sprite sp, in ivec2 p)
{
    float w = sprite_weight((vec2(p) + 0.5 - sp.center) * (2.0 / sp.diameter));
    if (w <= 0.0) return;
    float opaque = texelFetch(u_depth_copy, p, 0).r;
#if DEPTH_REVERSED
    if (!(sp.depth > opaque)) return;
#else
    if (!(sp.depth < opaque)) return;
#endif
    uvec3 q = uvec3(sp.color * w * u_scale + 0.5);
    uint a = uint(SPRITE_SPLAT_WORDS) * uint(p.x + u_size.x * p.y);
    if (q.r != 0u) atomicAdd(accum[a], q.r);
    if (q.g != 0u) atomicAdd(accum[a + 1u], q.g);
    if (q.b != 0u) atomicAdd(accum[a + 2u], q.b);
}

#if defined(SPRITE_SPLAT_TILED)

void main()
{
    ivec2 t = ivec2(gl_LocalInvocationID.xy);
    for (uint j = gl_WorkGroupID.x; j < tile_count; j += gl_NumWorkGroups.x) {
        Sprite sp;
        if (!sprite_of(tiles[j], sp)) continue;
        for (int y = sp.lo.y + t.y; y <= sp.hi.y; y += SPRITE_SPLAT_TILE)
            for (int x = sp.lo.x + t.x; x <= sp.hi.x; x += SPRITE_SPLAT_TILE)
                add_pixel(sp, ivec2(x, y));
    }
}

#else

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= u_count) return;
    Sprite sp;
    if (!sprite_of(i, sp)) return;
    // the box only grows during a splat: a stale read can cost an atomic, never miss one
    uvec2 a = uvec2(sp.lo), z = uvec2(sp.hi);
    if (a.x < bounds[0]) atomicMin(bounds[0], a.x);
    if (a.y < bounds[1]) atomicMin(bounds[1], a.y);
    if (z.x > bounds[4]) atomicMax(bounds[4], z.x);
    if (z.y > bounds[5]) atomicMax(bounds[5], z.y);
    if (any(greaterThan(sp.hi - sp.lo, ivec2(SPRITE_SPLAT_TILE - 1)))) {
        uint slot = atomicAdd(tile_count, 1u);
        tiles[slot] = i;
        if (slot < u_max_groups) atomicAdd(tile_groups[0], 1u);
        return;
    }
    for (int y = sp.lo.y; y <= sp.hi.y; ++y)
        for (int x = sp.lo.x; x <= sp.hi.x; ++x)
            add_pixel(sp, ivec2(x, y));
}

#endif
