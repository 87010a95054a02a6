// point_lights.glsl - diffuse light from the scene's point lights (the fire's flicker lights).
// Compiled only when POINT_LIGHTS (the array size, noisefx.passes.lights) is defined and > 0;
// otherwise point_lights_diffuse() is a constant zero the compiler folds away.
// Inputs: u_point_count lights; u_point_position[i] camera-relative (metres);
// u_point_color[i].rgb linear irradiance at 1 m, .a = radius^2 (falloff 1 / (d^2 + r^2)).
// Output: sum_i color_i * max(dot(n, l_i), 0) / (d_i^2 + r_i^2) at camera-relative point p.
#ifndef LIB_POINT_LIGHTS_GLSL
#define LIB_POINT_LIGHTS_GLSL

#if defined(POINT_LIGHTS) && POINT_LIGHTS > 0
uniform int u_point_count;
uniform vec3 u_point_position[POINT_LIGHTS];
uniform vec4 u_point_color[POINT_LIGHTS];

vec3 point_lights_diffuse(in vec3 p, in vec3 n)
{
    vec3 sum = vec3(0.0);
    for (int i = 0; i < POINT_LIGHTS; ++i) {
        if (i >= u_point_count) break;
        vec3 to = u_point_position[i] - p;
        float d2 = dot(to, to);
        float lambert = max(dot(n, to * inversesqrt(max(d2, 1e-12))), 0.0);
        sum += u_point_color[i].rgb * (lambert / (d2 + u_point_color[i].a));
    }
    return sum;
}
#else
vec3 point_lights_diffuse(in vec3 p, in vec3 n) { return vec3(0.0); }
#endif

#endif
