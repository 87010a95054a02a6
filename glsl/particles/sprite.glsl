// particles/sprite.glsl - one particle's sprite, as the points (sprite.vert / sprite.frag) and
// the compute splat (sprite_splat.comp) both draw it, so the two paths share this arithmetic.
// sprite_color: the emitter's colour fading to the smoke's with age / life, times the
//   brightness and (1 - f^2), f = age / life (linear HDR; unborn particles are never drawn).
// sprite_diameter: u_size_px / w clamped to [SPRITE_MIN_PX, SPRITE_MAX_PX] pixels
//   (w = clip w, the distance along the view axis).
// sprite_weight: the (1 - r^2)^2 falloff at d = the offset from the centre in units of the
//   radius (gl_PointCoord * 2 - 1 in the fragment), 0 outside the disc.
// Uniforms: app/effects/particles/particles.py and splat.py. Constants: MAX_EMITTERS and the
// SPRITE_*_PX limits come from Python (noisefx.effects.particles.limits.GLSL_DEFINES).
#ifndef PARTICLES_SPRITE_GLSL
#define PARTICLES_SPRITE_GLSL

#if !defined(MAX_EMITTERS) || !defined(SPRITE_MIN_PX) || !defined(SPRITE_MAX_PX)
#error "particles/sprite.glsl: the limits come from noisefx.effects.particles.limits"
#endif

uniform float u_size_px;            // sprite diameter (metres) * focal length (px)
uniform vec3 u_smoke;
uniform float u_brightness;
uniform vec3 u_emitter_color[MAX_EMITTERS];

vec3 sprite_color(in int k, in float age, in float life)
{
    float f = clamp(age / max(life, 1e-6), 0.0, 1.0);
    return u_brightness * mix(u_emitter_color[k], u_smoke, smoothstep(0.0, 0.6, f))
         * (1.0 - f * f);                            // fades out towards the end of its life
}

float sprite_diameter(in float w)
{
    return clamp(u_size_px / w, SPRITE_MIN_PX, SPRITE_MAX_PX);
}

float sprite_weight(in vec2 d)
{
    float r2 = dot(d, d);
    return r2 > 1.0 ? 0.0 : (1.0 - r2) * (1.0 - r2);
}

#endif  // PARTICLES_SPRITE_GLSL
