#version 410 core
// Fire unit, variant "simplex3": its turbulence, then the march (fire/march.glsl).
#include "fire/turbulence_simplex3.glsl"
#include "fire/march.glsl"
