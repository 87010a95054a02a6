// depth.glsl - view distance from a window depth of the host's depth buffer (or its copy).
// Inputs: depth in [0, 1] as read from the depth texture; u_depth_near / u_depth_far: the
// camera's clip distances. Output: distance along the view axis (-z in view space).
// DEPTH_REVERSED 1 (reversed-Z, float depth): depth = near (far - d) / ((far - near) d);
// 0 (GL standard): NDC z = 2 depth - 1. The define comes from Python only
// (noisefx.gl.depth.DepthConvention.define); nothing here may repeat it.
#ifndef LIB_DEPTH_GLSL
#define LIB_DEPTH_GLSL

#ifndef DEPTH_REVERSED
#error "lib/depth.glsl: DEPTH_REVERSED comes from noisefx.gl.depth.DepthConvention.define"
#endif

uniform float u_depth_near;
uniform float u_depth_far;

float depth_distance(in float depth)
{
#if DEPTH_REVERSED
    return u_depth_far * u_depth_near / (u_depth_near + depth * (u_depth_far - u_depth_near));
#else
    float ndc = 2.0 * depth - 1.0;
    return 2.0 * u_depth_far * u_depth_near
         / (u_depth_far + u_depth_near - ndc * (u_depth_far - u_depth_near));
#endif
}

#endif
