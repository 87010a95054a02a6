#version 410 core
// Point sprites of the current particle state: camera-relative position (simulation coordinates
// + origin - camera, the offset computed in float64 on the CPU), size from distance, colour
// from the emitter's and the smoke colour by age / life (particles/sprite.glsl, shared with the
// compute splat). Unborn particles are not drawn.
// Input: the step's state buffer (pos_age, vel_life; the generation skipped). Output: gl_Position,
// gl_PointSize in [SPRITE_MIN_PX, SPRITE_MAX_PX] px, v_color (linear HDR). MAX_EMITTERS and the
// sizes come from Python (noisefx.effects.particles.limits, through particles/emitters.glsl and
// particles/sprite.glsl).
#include "particles/emitters.glsl"
#include "particles/sprite.glsl"

layout(location = 0) in vec4 in_pos_age;
layout(location = 1) in vec4 in_vel_life;

uniform mat4 u_view_projection;     // camera-relative
uniform vec3 u_offset;              // origin - camera

out vec3 v_color;

void main()
{
    int k = particle_emitter(gl_VertexID);
    float age = in_pos_age.w;
    vec3 rel = in_pos_age.xyz + u_offset;
    vec4 clip = u_view_projection * vec4(rel, 1.0);
    if (age < 0.0 || clip.w <= 0.0) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);     // outside the clip volume: not drawn
        gl_PointSize = 1.0;
        v_color = vec3(0.0);
        return;
    }
    v_color = sprite_color(k, age, in_vel_life.w, rel);
    gl_Position = clip;
    gl_PointSize = sprite_diameter(clip.w, k, sprite_age(age, in_vel_life.w));
}
