// particles/sprite.glsl - one particle's sprite, as the points (sprite.vert / sprite.frag) and
// the compute splat (sprite_splat.comp) both draw it, so the two paths share this arithmetic.
// sprite_color: the emitter's colour fading to the smoke's with age / life, times the
//   brightness and (1 - f^2), f = age / life (linear HDR; unborn particles are never drawn).
// sprite_diameter: u_size_px / w clamped to [SPRITE_MIN_PX, SPRITE_MAX_PX] pixels
//   (w = clip w, the distance along the view axis).
// SPRITE_LOOK (a setting of an emitter's look is on): the diameter is u_size_px x size_k x g / w
//   before the clamp, g = 1 + grow_k f, and the colour x smoothstep(0, fade_in_k, f) / g^2 (the
//   sprite's light spread over its area: a puff that widens dims, as a spreading plume's
//   column of smoke thins; u_emitter_look[k] = grow, fade_in, size); SPRITE_LIT (an emitter's albedo is not black): the colour adds
//   u_emitter_albedo[k] x the light reaching the particle, min(E, SPRITE_LIGHT_MAX) per
//   channel, E = the scene's point lights (isotropic, 1 / (d^2 + r^2): the fire below) +
//   u_sky_light (the sky and the sun from above, an up-facing receiver), before the fades.
//   Without either define the code is the plain sprite's, bit for bit.
// sprite_weight: the (1 - r^2)^2 falloff at d = the offset from the centre in units of the
//   radius (gl_PointCoord * 2 - 1 in the fragment), 0 outside the disc.
// Uniforms: app/effects/particles/particles.py and splat.py. Constants: MAX_EMITTERS and the
// SPRITE_*_PX limits come from Python (noisefx.effects.particles.limits.GLSL_DEFINES).
#ifndef PARTICLES_SPRITE_GLSL
#define PARTICLES_SPRITE_GLSL

#if !defined(MAX_EMITTERS) || !defined(SPRITE_MIN_PX) || !defined(SPRITE_MAX_PX)
#error "particles/sprite.glsl: the limits come from noisefx.effects.particles.limits"
#endif
#if defined(SPRITE_LIT) && !defined(SPRITE_LIGHT_MAX)
#error "particles/sprite.glsl: SPRITE_LIGHT_MAX comes from noisefx.effects.particles.limits"
#endif

uniform float u_size_px;            // sprite diameter (metres) * focal length (px)
uniform vec3 u_smoke;
uniform float u_brightness;
uniform vec3 u_emitter_color[MAX_EMITTERS];
#if defined(SPRITE_LOOK)
uniform vec3 u_emitter_look[MAX_EMITTERS];   // grow, fade_in, size at birth
#endif
#if defined(SPRITE_LIT)
#include "lib/point_lights.glsl"
uniform vec3 u_emitter_albedo[MAX_EMITTERS];
uniform vec3 u_sky_light;                    // linear irradiance from above

// the point lights' irradiance at camera-relative p on an isotropic receiver (no Lambert
// term: a puff of smoke faces every way); lib/point_lights.glsl declares the uniforms
vec3 sprite_point_light(in vec3 p)
{
    vec3 sum = vec3(0.0);
#if defined(POINT_LIGHTS) && POINT_LIGHTS > 0
    for (int i = 0; i < POINT_LIGHTS; ++i) {
        if (i >= u_point_count) break;
        vec3 to = u_point_position[i] - p;
        sum += u_point_color[i].rgb / (dot(to, to) + u_point_color[i].a);
    }
#endif
    return sum;
}
#endif

float sprite_age(in float age, in float life)
{
    return clamp(age / max(life, 1e-6), 0.0, 1.0);
}

// rel: the particle's camera-relative position (the point lights' frame)
vec3 sprite_color(in int k, in float age, in float life, in vec3 rel)
{
    float f = sprite_age(age, life);
    vec3 c = mix(u_emitter_color[k], u_smoke, smoothstep(0.0, 0.6, f));
#if defined(SPRITE_LIT)
    vec3 light = sprite_point_light(rel) + u_sky_light;
    c += u_emitter_albedo[k] * min(light, vec3(SPRITE_LIGHT_MAX));
#endif
#if defined(SPRITE_LOOK)
    float fade_in = u_emitter_look[k].y;
    if (fade_in > 0.0) c *= smoothstep(0.0, fade_in, f);
    float grown = 1.0 + u_emitter_look[k].x * f;
    c /= grown * grown;                              // a spreading puff keeps its light
#endif
    return u_brightness * c
         * (1.0 - f * f);                            // fades out towards the end of its life
}

float sprite_diameter(in float w, in int k, in float f)
{
#if defined(SPRITE_LOOK)
    vec3 look = u_emitter_look[k];
    return clamp(u_size_px * look.z * (1.0 + look.x * f) / w, SPRITE_MIN_PX, SPRITE_MAX_PX);
#else
    return clamp(u_size_px / w, SPRITE_MIN_PX, SPRITE_MAX_PX);
#endif
}

float sprite_weight(in vec2 d)
{
    float r2 = dot(d, d);
    return r2 > 1.0 ? 0.0 : (1.0 - r2) * (1.0 - r2);
}

#endif  // PARTICLES_SPRITE_GLSL
