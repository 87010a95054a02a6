#version 410 core
// fire/fire.frag - a fire unit (fragment stage): its turbulence, then the march (fire/march.glsl).
// The turbulence is the registered noise function fire.variant names; app/effects/fire/fire.py
// defines FIRE_<NAME> for it, and only that function's noise is included (and compiled):
//   FIRE_TURBULENCE4       turbulence4 of 4D simplex noise, the unit's time as w (the paper's)
//   FIRE_FLOW_TURBULENCE3  flow_turbulence3: octaves of 3D flow noise, its clock u_noise_time
//   FIRE_TURBULENCE3       turbulence3 of 3D simplex noise
// fire_turbulence(p): p = camera-relative point / noise scale; with NOISE_ORIGIN the per-octave
// far-origin split of (camera - rise t axis) / scale (and t speed as w) comes from the CPU, so
// no octave sees a large coordinate or time. Output: >= 0, at most the sum of the octave
// weights. Twins: the registry's (noisefx.effects.fire.fire.FirePass.turbulence_at).
#if defined(FIRE_TURBULENCE4)
#include "lib/noise/fractal.glsl"
float fire_turbulence(in vec3 p) { return turbulence4(vec4(p, 0.0)); }
#elif defined(FIRE_FLOW_TURBULENCE3)
#include "lib/noise/flow_turbulence.glsl"
float fire_turbulence(in vec3 p) { return flow_turbulence3(p); }
#elif defined(FIRE_TURBULENCE3)
#include "lib/noise/fractal.glsl"
float fire_turbulence(in vec3 p) { return turbulence3(p); }
#else
#error "fire/fire.frag: define FIRE_<NAME> of the turbulence (app/effects/fire/fire.py)"
#endif

#include "fire/march.glsl"
