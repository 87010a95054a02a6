#version 430 core
// particles/sprite_resolve.frag - the sprite splat's sums into the HDR target: per pixel the
// SPRITE_SPLAT_WORDS fixed-point sums (r, g, b) of sprite_splat.comp / u_scale, added by the
// pass's additive blend (alpha 0: what is behind is kept), and the sums zeroed for the next
// frame. Pixels nothing was added to are discarded (no blend). Drawn over the box of pixels the
// splat's sprites covered (sprite_resolve.vert); the sums outside it are zero. Bindings: the storage block is set by
// app/effects/particles/splat.py (Slots); SPRITE_SPLAT_WORDS comes from Python
// (noisefx.effects.particles.limits.GLSL_DEFINES).
#ifndef SPRITE_SPLAT_WORDS
#error "particles/sprite_resolve.frag: SPRITE_SPLAT_WORDS comes from noisefx.effects.particles.limits"
#endif

layout(std430) buffer SpriteAccum { uint accum[]; };

uniform int u_width;                // the target's width, pixels
uniform float u_inv_scale;          // 1 / the splat's fixed-point scale

out vec4 f_color;

void main()
{
    ivec2 p = ivec2(gl_FragCoord.xy);
    uint a = uint(SPRITE_SPLAT_WORDS) * uint(p.x + u_width * p.y);
    uvec3 q = uvec3(accum[a], accum[a + 1u], accum[a + 2u]);
    if (all(equal(q, uvec3(0u)))) discard;
    accum[a] = 0u;
    accum[a + 1u] = 0u;
    accum[a + 2u] = 0u;
    f_color = vec4(vec3(q) * u_inv_scale, 0.0);
}
