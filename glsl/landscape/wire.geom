#version 410 core
// Wireframe overlay (compiled only with landscape.wireframe): passes each tessellated
// triangle through with barycentric coordinates, so the fragment shader can draw its edges.
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

in Surface {
    vec3 rel;
    vec2 local;
#ifdef LANDSCAPE_NORMAL_SPLIT
    vec3 low;
#endif
    float level;
} te[];
out Surface {
    vec3 rel;
    vec2 local;
#ifdef LANDSCAPE_NORMAL_SPLIT
    vec3 low;
#endif
    float level;
} gs;
noperspective out vec3 g_bary;

void main()
{
    for (int k = 0; k < 3; ++k) {
        gs.rel = te[k].rel;
        gs.local = te[k].local;
#ifdef LANDSCAPE_NORMAL_SPLIT
        gs.low = te[k].low;
#endif
        gs.level = te[k].level;
        g_bary = vec3(k == 0, k == 1, k == 2);
        gl_Position = gl_in[k].gl_Position;
        EmitVertex();
    }
    EndPrimitive();
}
