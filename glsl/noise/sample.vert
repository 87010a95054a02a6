#version 410 core
// sample.vert - one triangle covering the viewport (no vertex buffer: gl_VertexID 0..2).
// Used by app/noise/sampler.py; every fragment evaluates one noise sample in sample.frag.
void main()
{
    vec2 corner = vec2(float((gl_VertexID & 1) << 2), float((gl_VertexID & 2) << 1)) - 1.0;
    gl_Position = vec4(corner, 0.0, 1.0);
}
