#version 430 core
// particles/sprite_resolve.vert - the quad of the sprite splat's resolve: two triangles
// (6 vertices from gl_VertexID) over the pixels lo .. hi (inclusive) that the splat's sprites
// covered (its bounds buffer bound as this uniform block); nothing (all at one point) when no
// sprite covered any (lo > hi). Out: gl_Position at depth 0 (the pass draws without depth test).
layout(std140) uniform SpriteBox { uvec4 u_box_lo; uvec4 u_box_hi; };

uniform vec2 u_target;              // the target's size, pixels

void main()
{
    // corners 0 (0,0) 1 (1,0) 2 (0,1) 3 (1,1): triangles 0 1 2 and 2 1 3
    const int corners[6] = int[6](0, 1, 2, 2, 1, 3);
    int v = corners[gl_VertexID];
    vec2 corner = vec2(float(v & 1), float(v >> 1));
    bool empty = any(greaterThan(u_box_lo.xy, u_box_hi.xy));
    vec2 px = mix(vec2(u_box_lo.xy), vec2(u_box_hi.xy) + 1.0, corner);
    gl_Position = vec4(empty ? vec2(-2.0) : px / u_target * 2.0 - 1.0, 0.0, 1.0);
}
