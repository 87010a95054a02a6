#version 410 core
// Landscape shading: per-pixel normal from the analytic gradient of the height noise (its own
// octave LOD, finer than the geometry's: the geometric normal would shimmer as fractional
// tessellation slides vertices; with LANDSCAPE_NORMAL_SPLIT the octaves below the split come
// interpolated from the evaluation shader; LANDSCAPE_SHOW_NORMALS outputs the normal and the
// split as alpha), slope/height materials with noise-broken transitions, sun
// plus sky light, distance fog to the horizon colour, and the optional wireframe overlay
// (edges coloured by tessellation level, blue = 1 to red = 64 on a log scale). With
// POINT_LIGHTS > 0 the scene's point lights (the fire's) add their diffuse light before fog.
// LANDSCAPE_SHADOWS: the sun term times the height field's soft shadow (landscape/shadow.glsl);
// LANDSCAPE_AERIAL: the fog's colour tinted towards the sun (lib/aerial.glsl).
// Out: linear HDR radiance (the host's output step tone-maps).
#ifdef LANDSCAPE_SHADOWS
#extension GL_ARB_derivative_control : enable
#endif
#include "landscape/common.glsl"
#include "lib/color.glsl"
#include "lib/point_lights.glsl"
#ifdef LANDSCAPE_SHADOWS
#include "landscape/shadow.glsl"
#endif
#ifdef LANDSCAPE_AERIAL
#include "lib/aerial.glsl"
uniform vec3 u_aerial_color;      // linear tint
uniform float u_aerial_strength;  // its share looking into the sun
uniform float u_aerial_power;     // the lobe's exponent
#endif

in Surface {
    vec3 rel;
    vec2 local;
#ifdef LANDSCAPE_NORMAL_SPLIT
    vec3 low;
#endif
#ifdef LANDSCAPE_WIREFRAME
    float level;
#endif
} s;
#ifdef LANDSCAPE_WIREFRAME
noperspective in vec3 g_bary;
#endif
out vec4 f_color;

uniform vec3 u_sun_direction;     // unit, towards the sun
uniform vec3 u_sun_color;         // linear, x intensity
uniform float u_ambient;
uniform vec3 u_fog_color;         // linear
uniform float u_fog_end;          // metres
uniform vec3 u_grass;             // linear albedos
uniform vec3 u_rock;
uniform vec3 u_snow;
uniform float u_rock_slope;
uniform float u_snow_line;        // metres, world height
uniform float u_break_freq;       // frequency of the break-up octave (LANDSCAPE_BREAK_OCTAVE)

// one simplex2 sample at octave LANDSCAPE_BREAK_OCTAVE's frequency and far-origin split
float break_noise(in vec2 local)
{
    NOISE_OCTAVE_BEGIN(LANDSCAPE_BREAK_OCTAVE);
    return simplex2(local * (u_inv_noise_scale * u_break_freq)
                    + NOISE_OCTAVE_OFFSET2(LANDSCAPE_BREAK_OCTAVE));
}

#ifdef LANDSCAPE_WIREFRAME
vec3 level_color(in float level)
{
    float t = clamp(log2(max(level, 1.0)) / 6.0, 0.0, 1.0);
    return mix(mix(vec3(0.1, 0.3, 1.0), vec3(0.1, 1.0, 0.2), smoothstep(0.0, 0.5, t)),
               vec3(1.0, 0.15, 0.1), smoothstep(0.5, 1.0, t));
}
#endif

void main()
{
    float d = length(s.rel);
#ifdef LANDSCAPE_NORMAL_SPLIT
    // the octaves below the split came interpolated from the vertices: only the rest here
    vec2 g = s.low.xy + landscape_grad_above(s.local, s.low.z, landscape_octaves(u_normal_k, d));
    vec3 n = normalize(vec3(-g.x, 1.0, -g.y));
#else
    vec3 hg = landscape_height_grad(s.local, landscape_octaves(u_normal_k, d));
    vec3 n = normalize(vec3(-hg.y, 1.0, -hg.z));
#endif
#ifdef LANDSCAPE_SHOW_NORMALS
#ifdef LANDSCAPE_NORMAL_SPLIT
    f_color = vec4(n, s.low.z);       // alpha: the interpolated split (octaves per vertex)
#else
    f_color = vec4(n, 0.0);
#endif
    return;
#endif

    // materials: grass -> rock with slope, snow above the line (less on steep rock)
    float b = break_noise(s.local);
    float slope = 1.0 - n.y;
    float height = s.rel.y + u_camera_height;
    float rockiness = smoothstep(u_rock_slope - 0.06, u_rock_slope + 0.06, slope + 0.07 * b);
    float snowiness = smoothstep(u_snow_line - 20.0, u_snow_line + 20.0, height + 45.0 * b)
                    * (1.0 - smoothstep(0.45, 0.7, slope));
    vec3 albedo = mix(mix(u_grass, u_rock, rockiness), u_snow, snowiness);

    // light: sun (Lambert) + sky (hemisphere, tinted by the horizon colour)
    float sun = max(dot(n, u_sun_direction), 0.0);
#ifdef LANDSCAPE_SHADOWS
    sun *= landscape_sun_visibility(s.local, landscape_octaves(u_octave_k, d), u_sun_direction,
                                    sun);                 // uniform flow: the quad shares it
#endif
    vec3 light = u_sun_color * sun
               + u_ambient * u_fog_color * (0.6 + 0.4 * n.y);
    vec3 color = albedo * light;
#if defined(POINT_LIGHTS) && POINT_LIGHTS > 0
    color += albedo * point_lights_diffuse(s.rel, n);
#endif

    // fog: 99.5 % at u_fog_end, so the grid's edge meets the horizon
    float fog = 1.0 - exp(-5.3 * (d / u_fog_end) * (d / u_fog_end));
#ifdef LANDSCAPE_AERIAL
    vec3 fog_color = aerial_fog_color(u_fog_color, u_aerial_color, s.rel / d, u_sun_direction,
                                      u_aerial_strength, u_aerial_power);
#else
    vec3 fog_color = u_fog_color;
#endif
    color = mix(color, fog_color, fog);

#ifdef LANDSCAPE_WIREFRAME
    vec3 w = fwidth(g_bary);
    vec3 edge = smoothstep(vec3(0.0), 1.5 * w, g_bary);
    float line = 1.0 - min(min(edge.x, edge.y), edge.z);
    color = mix(color, level_color(s.level), 0.85 * line);
#endif
    f_color = vec4(color, 1.0);
}
