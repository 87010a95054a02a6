#version 410 core
// Fire unit, variant "flow3": its turbulence, then the march (fire/march.glsl).
#include "fire/turbulence_flow3.glsl"
#include "fire/march.glsl"
