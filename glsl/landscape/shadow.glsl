// shadow.glsl - soft sun shadows of the height field (Quilez's soft-shadow march, as in
// "Elevated"): from a surface point towards the sun, the smallest ratio of the ray's height
// above the terrain to the distance travelled, times the softness k, is the share of the sun
// that reaches the point (an occluder at distance t casts a penumbra about t / k wide).
// Inputs: grid-local xz (metres), the pixel's own octave count, the unit towards-sun
// direction, the pixel's n.l; the uniforms below. Out: sun visibility in [0, 1] (1: lit,
// smoothstepped). The ray starts on the marched field's own surface (its first
// u_shadow_octaves octaves), so the finer octaves of the rendered surface never shadow it,
// and an occluder counts once it rises u_shadow_bias (the most the unmarched octaves can add)
// above the ray; sample i is at u_shadow_start * u_shadow_growth^i (fine near the point, where
// a shadow's edge is sharp); a lane stops where its ray passes above the terrain's bound.
// The 2x2 pixel quad shares one march (GL_ARB_derivative_control, core in GL 4.5): pixel
// lane = (x & 1) | (y & 1) << 1 takes samples lane, lane + 4, ..., and the quad's smallest
// ratio (two fine-derivative exchanges) is every pixel's: a quarter of the samples per pixel,
// a shadow resolved per 2x2 pixels. Without the extension (or with LANDSCAPE_SHADOW_PER_PIXEL,
// for comparisons) every pixel marches every sample.
// The quad skips the march when none of its pixels faces the sun (a quad-uniform branch: the
// derivatives inside stay defined). Defines: LANDSCAPE_SHADOW_STEPS (samples).
// Tests: tests/test_landscape_look.py (a float64 twin of this, quad sharing included).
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

#if defined(GL_ARB_derivative_control) && !defined(LANDSCAPE_SHADOW_PER_PIXEL)
#define LANDSCAPE_SHADOW_LANES 4
// the quad's smallest (sign -1: largest) v: exchange with the x neighbour, then the y one
float shadow_quad_min(in float v, in int lane, in float sign)
{
    float w = sign * v;
    float dx = dFdxFine(w);
    w = min(w, (lane & 1) == 0 ? w + dx : w - dx);
    float dy = dFdyFine(w);
    w = min(w, (lane & 2) == 0 ? w + dy : w - dy);
    return sign * w;
}
#else
#define LANDSCAPE_SHADOW_LANES 1
float shadow_quad_min(in float v, in int lane, in float sign) { return v; }
#endif

// the smallest k * (ray height + bias - terrain) / t over this lane's samples (1 if larger)
float shadow_march(in vec2 local, in float octaves, in vec3 sun, in int lane)
{
    float y0 = landscape_height(local, octaves);
    float step_growth = pow(u_shadow_growth, float(LANDSCAPE_SHADOW_LANES));
    float t = u_shadow_start * pow(u_shadow_growth, float(lane));
    float lit = 1.0;
    for (int i = lane; i < LANDSCAPE_SHADOW_STEPS; i += LANDSCAPE_SHADOW_LANES) {
        // the ray at distance t: horizontal sun.xz * t, vertical sun.y * t
        float y = y0 + sun.y * t;
        if (y + u_shadow_bias > u_shadow_top || lit <= 0.0) {
            break;
        }
        float above = y + u_shadow_bias - landscape_height(local + sun.xz * t, octaves);
        lit = min(lit, u_shadow_softness * above / t);
        t *= step_growth;
    }
    return lit;
}

float landscape_sun_visibility(in vec2 local, in float count, in vec3 sun, in float facing)
{
#if LANDSCAPE_SHADOW_LANES == 4
    int lane = (int(gl_FragCoord.x) & 1) | ((int(gl_FragCoord.y) & 1) << 1);
#else
    int lane = 0;
#endif
    float lit = 1.0;
    if (shadow_quad_min(facing, lane, -1.0) > 0.0) {
        lit = shadow_quad_min(shadow_march(local, min(u_shadow_octaves, count), sun, lane),
                              lane, 1.0);
    }
    lit = clamp(lit, 0.0, 1.0);
    return lit * lit * (3.0 - 2.0 * lit);
}

#endif  // LANDSCAPE_SHADOW_GLSL
