#version 410 core
// Point sprites of the current particle state: camera-relative position (simulation coordinates
// + origin - camera, the offset computed in float64 on the CPU), size from distance, colour
// from the emitter's and the smoke colour by age / life. Unborn particles are not drawn.
// Input: the step's state buffer (pos_age, vel_life; the generation skipped). Output: gl_Position,
// gl_PointSize in [1, 64] px, v_color (linear HDR). MAX_EMITTERS comes from Python
// (noisefx.effects.particles.limits, through particles/emitters.glsl).
#include "particles/emitters.glsl"

layout(location = 0) in vec4 in_pos_age;
layout(location = 1) in vec4 in_vel_life;

uniform mat4 u_view_projection;     // camera-relative
uniform vec3 u_offset;              // origin - camera
uniform float u_size_px;            // sprite diameter (metres) * focal length (px)
uniform vec3 u_smoke;
uniform float u_brightness;
uniform vec3 u_emitter_color[MAX_EMITTERS];

out vec3 v_color;

void main()
{
    int k = particle_emitter(gl_VertexID);
    float age = in_pos_age.w;
    float life = max(in_vel_life.w, 1e-6);
    vec3 rel = in_pos_age.xyz + u_offset;
    vec4 clip = u_view_projection * vec4(rel, 1.0);
    if (age < 0.0 || clip.w <= 0.0) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);     // outside the clip volume: not drawn
        gl_PointSize = 1.0;
        v_color = vec3(0.0);
        return;
    }
    float f = clamp(age / life, 0.0, 1.0);
    v_color = u_brightness * mix(u_emitter_color[k], u_smoke, smoothstep(0.0, 0.6, f))
            * (1.0 - f * f);                         // fades out towards the end of its life
    gl_Position = clip;
    gl_PointSize = clamp(u_size_px / clip.w, 1.0, 64.0);
}
