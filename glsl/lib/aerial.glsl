// aerial.glsl - aerial perspective: the fog's colour tinted towards the sun (Quilez's fog with
// sun scattering: light scattered towards the eye is strongest looking into the sun).
// Inputs: the fog colour and the tint (linear), the unit view ray and the unit towards-sun
// direction, the tint's share at the sun and the lobe's exponent. Out: linear fog colour
// (between the fog colour and the tint). Constants: none (the exponent is the caller's).
#ifndef LIB_AERIAL_GLSL
#define LIB_AERIAL_GLSL

vec3 aerial_fog_color(in vec3 fog, in vec3 tint, in vec3 view, in vec3 sun,
                      in float strength, in float power)
{
    float towards = max(dot(view, sun), 0.0);
    return mix(fog, tint, strength * pow(towards, power));
}

#endif  // LIB_AERIAL_GLSL
