#version 410 core
// Fire unit, variant "simplex4": its turbulence, then the march (fire/march.glsl).
#include "fire/turbulence_simplex4.glsl"
#include "fire/march.glsl"
