// particles/emitters.glsl - which emitter a particle belongs to: emitter k owns the particles
// u_emitter_first[k] .. u_emitter_first[k + 1] - 1 (its share of the pool, in order).
// Input: a particle index (gl_VertexID in the step and the sprites, the invocation in the
// splat). Output: particle_emitter(index) in [0, u_emitter_count), the last emitter whose
// first index is <= index. Uniforms: app/effects/particles/params.py (EmitterLayout).
// Constants: MAX_EMITTERS comes from Python (noisefx.effects.particles.limits.GLSL_DEFINES,
// given to every particles program): nothing here may repeat it.
#ifndef PARTICLES_EMITTERS_GLSL
#define PARTICLES_EMITTERS_GLSL

#ifndef MAX_EMITTERS
#error "particles/emitters.glsl: MAX_EMITTERS comes from noisefx.effects.particles.limits"
#endif

uniform int u_emitter_count;
uniform int u_emitter_first[MAX_EMITTERS];   // first particle index of each emitter

int particle_emitter(in int index)
{
    int k = 0;
    for (int e = 1; e < MAX_EMITTERS; ++e)
        if (e < u_emitter_count && index >= u_emitter_first[e]) k = e;
    return k;
}

#endif  // PARTICLES_EMITTERS_GLSL
