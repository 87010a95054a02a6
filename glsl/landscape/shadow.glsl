// shadow.glsl - soft sun shadows of the height field (Quilez's soft-shadow march, as in
// "Elevated"): from a surface point towards the sun, the smallest ratio of the ray's height
// above the terrain to the distance travelled, times the softness k, is the share of the sun
// that reaches the point (an occluder at distance t casts a penumbra about t / k wide).
// Inputs: grid-local xz (metres), the pixel's own octave count, the unit towards-sun
// direction; the uniforms below. Out: sun visibility in [0, 1] (1: lit, smoothstepped).
// The ray starts on the marched field's own surface (its first u_shadow_octaves octaves), so
// the finer octaves of the rendered surface never shadow it, and an occluder counts once it
// rises u_shadow_bias (the most the unmarched octaves can add) above the ray; the samples'
// spacing grows geometrically from u_shadow_start to u_shadow_distance (fine near the point,
// where a shadow's edge is sharp); the march ends where the ray passes above the terrain's
// bound.
// Defines: LANDSCAPE_SHADOW_STEPS (samples). Tests: tests/test_landscape_look.py.
#ifndef LANDSCAPE_SHADOW_GLSL
#define LANDSCAPE_SHADOW_GLSL

#include "landscape/common.glsl"

#ifndef LANDSCAPE_SHADOW_STEPS
#error "landscape/shadow.glsl: LANDSCAPE_SHADOW_STEPS comes from landscape.shadows.steps"
#endif

uniform float u_shadow_octaves;   // octaves of the marched terrain (at most the pixel's)
uniform float u_shadow_softness;  // k
uniform float u_shadow_start;     // metres: the first sample's distance
uniform float u_shadow_growth;    // ratio of successive distances: (distance / start)^(1/(steps-1))
uniform float u_shadow_top;       // metres, world: the terrain's upper bound
uniform float u_shadow_bias;      // metres: the highest the unmarched octaves reach

float landscape_sun_visibility(in vec2 local, in float count, in vec3 sun)
{
    float octaves = min(u_shadow_octaves, count);
    float y0 = landscape_height(local, octaves);
    float lit = 1.0;
    float t = u_shadow_start;
    for (int i = 0; i < LANDSCAPE_SHADOW_STEPS; ++i) {
        // the ray at distance t: horizontal sun.xz * t, vertical sun.y * t
        float y = y0 + sun.y * t;
        if (y + u_shadow_bias > u_shadow_top || lit <= 0.0) {
            break;
        }
        float above = y + u_shadow_bias - landscape_height(local + sun.xz * t, octaves);
        lit = min(lit, u_shadow_softness * above / t);
        t *= u_shadow_growth;
    }
    lit = clamp(lit, 0.0, 1.0);
    return lit * lit * (3.0 - 2.0 * lit);
}

#endif  // LANDSCAPE_SHADOW_GLSL
