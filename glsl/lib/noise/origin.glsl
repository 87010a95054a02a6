// origin.glsl - the far-origin entry of render passes: noise at camera-relative points.
// A pass sends points relative to the camera in noise units (local = (world - camera) / scale,
// small float32) and binds the camera's split (noisefx.noise.bindings / FrameInputs.noise_origin):
// u_noise_cell_origin (lattice cell of camera / scale, added inside every hash) and
// u_noise_frac_origin (the small remainder). noise_origin_point3/4(local) sets the cell offset
// and returns local + remainder: pass that to a single-octave function. Fractal sums
// (lib/noise/fractal.glsl) take the per-octave split themselves: call them with the local point
// (the bindings send a zero single-octave origin for them). Without NOISE_ORIGIN: identity.
// Include after the noise function's own file (it needs lib/noise/hash.glsl).
#ifndef NOISE_ORIGIN_GLSL
#define NOISE_ORIGIN_GLSL

#ifdef NOISE_ORIGIN
uniform ivec4 u_noise_cell_origin;
uniform vec4 u_noise_frac_origin;

vec3 noise_origin_point3(in vec3 local)
{
    noise_cell_offset = u_noise_cell_origin;
    return local + u_noise_frac_origin.xyz;
}
vec4 noise_origin_point4(in vec4 local)
{
    noise_cell_offset = u_noise_cell_origin;
    return local + u_noise_frac_origin;
}
#else
vec3 noise_origin_point3(in vec3 local) { return local; }
vec4 noise_origin_point4(in vec4 local) { return local; }
#endif

#endif  // NOISE_ORIGIN_GLSL
