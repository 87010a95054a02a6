// Colour handling shared by all passes.
// Scene files give sRGB colours; shaders work in linear light:
//   decode_srgb(): sRGB -> linear (gamma 2.2 approximation)
//   tonemap(): linear -> [0,1): identity below the knee 0.8, exponential shoulder above (C1),
//              so in-range colours come out as the artist picked them and bright sun saturates
//   encode_srgb(): linear -> display (gamma 1/2.2)
#ifndef LIB_COLOR_GLSL
#define LIB_COLOR_GLSL

const float TONEMAP_KNEE = 0.8;

vec3 decode_srgb(in vec3 c) {
    return pow(max(c, vec3(0.0)), vec3(2.2));
}

vec3 tonemap(in vec3 c, in float exposure) {
    vec3 x = max(c * exposure, vec3(0.0));
    vec3 shoulder = TONEMAP_KNEE + (1.0 - TONEMAP_KNEE)
                  * (1.0 - exp(-(x - TONEMAP_KNEE) / (1.0 - TONEMAP_KNEE)));
    return mix(x, shoulder, step(vec3(TONEMAP_KNEE), x));
}

vec3 encode_srgb(in vec3 c) {
    return pow(clamp(c, 0.0, 1.0), vec3(1.0 / 2.2));
}

#endif
