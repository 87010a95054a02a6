#version 410 core
// Gradient sky with a sun disc and glow: the background of every scene.
// in: v_ndc; out: linear HDR radiance (x u_exposure; the host's output step tone-maps and
// encodes). The view ray comes from the camera-relative inverse view-projection (camera at the
// origin). Colour uniforms arrive as sRGB and are decoded here; elevation e = ray.y:
// zenith..horizon above the horizon, horizon..ground below. The glow lobes (exponents 256 and
// 24) are tuned by eye.
#include "lib/color.glsl"

in vec2 v_ndc;
out vec4 f_color;

uniform mat4 u_inverse_view_projection;   // camera-relative
uniform vec3 u_sun_direction;     // unit, towards the sun
uniform vec3 u_sun_color;
uniform float u_sun_intensity;
uniform float u_sun_cos_radius;   // cos of the disc's angular radius
uniform float u_sun_glow;         // 0..1
uniform vec3 u_zenith;
uniform vec3 u_horizon;
uniform vec3 u_ground;
uniform float u_exposure;
#ifdef SKY_GRADIENT
uniform sampler2D u_gradient;     // column 0, top row = zenith, bottom row = horizon
#endif

vec3 sky_color(in vec3 ray) {
    // vertical gradient
    float e = ray.y;
    if (e < 0.0) {
        return decode_srgb(mix(u_horizon, u_ground, 1.0 - pow(1.0 + e, 12.0)));
    }
#ifdef SKY_GRADIENT
    return decode_srgb(texture(u_gradient, vec2(0.5, sqrt(e))).rgb);
#else
    return decode_srgb(mix(u_horizon, u_zenith, pow(e, 0.5)));
#endif
}

void main() {
    // view ray through this pixel (any point on it: the camera sits at the origin)
    vec4 point = u_inverse_view_projection * vec4(v_ndc, 1.0, 1.0);
    vec3 ray = normalize(point.xyz / point.w);

    vec3 color = sky_color(ray);

    // sun: smooth-edged disc plus a forward-scattering glow
    float cos_angle = dot(ray, u_sun_direction);
    float edge = (1.0 - u_sun_cos_radius) * 0.15;
    float disc = smoothstep(u_sun_cos_radius - edge, u_sun_cos_radius + edge, cos_angle);
    float c = max(cos_angle, 0.0);
    float glow = u_sun_glow * (pow(c, 256.0) + 0.25 * pow(c, 24.0));
    color += decode_srgb(u_sun_color) * (disc * u_sun_intensity + glow);

    f_color = vec4(color * u_exposure, 1.0);
}
