#version 410 core
// The sky's full-screen triangle at the far plane (NDC depth 1 under standard depth, 0 under
// reversed-Z): drawn after the opaque passes with the depth test passing at equal depth, it
// covers only the pixels nothing was drawn on. Out: v_ndc, as common/fullscreen.vert.
#ifndef DEPTH_REVERSED
#error "DEPTH_REVERSED must be defined (noisefx.gl.depth.DepthConvention.define)"
#endif
out vec2 v_ndc;

void main() {
    vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));  // (0,0) (2,0) (0,2)
    v_ndc = corner * 2.0 - 1.0;
#if DEPTH_REVERSED
    gl_Position = vec4(v_ndc, 0.0, 1.0);
#else
    gl_Position = vec4(v_ndc, 1.0, 1.0);
#endif
}
