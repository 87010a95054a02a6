// particles/step.glsl - one simulation step of one particle: particles_step(the state in,
// the particle's index, the state out), shared by both steppers (particles.stepper): the
// transform-feedback wrapper particles/step.vert (the paper's path: the index is gl_VertexID,
// the state comes in as vertex attributes and goes out as captured varyings) and the compute
// kernel particles/step.comp (the index is gl_GlobalInvocationID.x, the state is read from one
// storage buffer and written to the other). The same code in both, so the pools agree bit for
// bit (tests/test_particles_stepper.py).
// State: position (simulation coordinates, metres) + age, velocity + lifetime, generation.
// 1. Age by u_dt (the host's step, clamped to max_dt). Unborn (age < 0): parked, not moved.
//    Born this step, dead (age >= life: age -= life) or NaN/Inf (position, velocity, age or
//    lifetime; counted in the Counters block): (re)spawned at its emitter from
//    particles_random(seed, index, gen + 1), gen + 1; a NaN/Inf lifetime (which would never
//    end) becomes its emitter's again (u_emitter_life).
//    A state that turns NaN/Inf during the step goes back to that same spawn (gen + 1 once).
// 2. Advance by the time lived in this step, T = min(u_dt, age), in n substeps,
//    n = clamp(ceil(|u(x, t0)| T / u_cfl_length), 1, u_max_substeps) (speed * h * finest
//    frequency <= cfl; a NaN or infinite speed: u_max_substeps), with the integrator
//    PARTICLES_INTEGRATOR (PARTICLES_EULER, PARTICLES_RK2 midpoint or PARTICLES_RK4)
//    through particles_field(x, dt_offset).
// 3. After every substep: inside a solid (occluders_sdf < 0) -> pushed out along the
//    gradient to the surface (+ PARTICLES_SKIN); below the ground (PARTICLES_GROUND) ->
//    pushed out along its normal. The velocity written is the step's displacement / time
//    lived, so it carries no motion into the solid or the ground either (it slides).
// Constants: the limits, shape and integrator ids and the skin come from Python
//   (noisefx.effects.particles.limits.GLSL_DEFINES); the state's records are the wrappers'
//   (its STATE), checked against it by tests/test_particles_limits.py.
// Twin: app/effects/particles/twin/step.py (the same step in float64 numpy).
#ifndef PARTICLES_STEP_GLSL
#define PARTICLES_STEP_GLSL

#include "particles/random.glsl"
#include "particles/emitters.glsl"
#include "particles/field.glsl"

#if !defined(PARTICLES_INTEGRATOR) || !defined(PARTICLES_EULER) || !defined(PARTICLES_RK2)
#error "particles/step.glsl: the integrator ids come from noisefx.effects.particles.limits"
#endif
#if !defined(PARTICLES_SHAPE_DISK) || !defined(PARTICLES_SHAPE_SPHERE)
#error "particles/step.glsl: the emitter shape ids come from noisefx.effects.particles.limits"
#endif
#if !defined(PARTICLES_SKIN) || !defined(PARTICLES_MAX_SUBSTEPS)
#error "particles/step.glsl: the skin and the loop bound come from noisefx.effects.particles"
#endif

uniform float u_dt;                 // this step, clamped
uniform uint u_seed;
uniform float u_cfl_length;         // cfl / finest frequency (metres); 0: no substeps
uniform int u_max_substeps;
uniform int u_emitter_shape[MAX_EMITTERS];   // PARTICLES_SHAPE_POINT, _DISK or _SPHERE
uniform vec3 u_emitter_center[MAX_EMITTERS]; // simulation coordinates
uniform vec3 u_emitter_normal[MAX_EMITTERS];
uniform float u_emitter_radius[MAX_EMITTERS];
uniform float u_emitter_life[MAX_EMITTERS];  // seconds: share / rate (EmitterLayout.life)

layout(std430) buffer ParticleCounters {
    uint nan_respawns;
    uint max_substeps_used;
    uint substeps_total;            // substeps beyond the first, summed
    uint ground_contacts;           // substeps that ended below the ground (PARTICLES_GROUND)
};

#ifdef PARTICLES_GROUND
// the ground baked around the origin (noisefx.passes.ground.GroundMap): heights at nodes
// u_ground_lo + (i, j) * u_ground_cell (simulation xz), bilinear between them
uniform sampler2D u_ground;
uniform vec2 u_ground_lo;
uniform float u_ground_cell;
uniform int u_ground_cells;

// the bilinear ground's height and normal at x.xz; false outside the baked square
bool ground_at(in vec3 x, out float h, out vec3 n)
{
    vec2 g = (x.xz - u_ground_lo) / u_ground_cell;
    if (any(lessThan(g, vec2(0.0))) || any(greaterThanEqual(g, vec2(float(u_ground_cells)))))
        return false;
    ivec2 i = clamp(ivec2(floor(g)), ivec2(0), ivec2(u_ground_cells - 1));
    vec2 f = g - vec2(i);
    float h00 = texelFetch(u_ground, i, 0).r;
    float h10 = texelFetch(u_ground, i + ivec2(1, 0), 0).r;
    float h01 = texelFetch(u_ground, i + ivec2(0, 1), 0).r;
    float h11 = texelFetch(u_ground, i + ivec2(1, 1), 0).r;
    h = (h00 + (h10 - h00) * f.x) * (1.0 - f.y) + (h01 + (h11 - h01) * f.x) * f.y;
    float dhx = ((h10 - h00) * (1.0 - f.y) + (h11 - h01) * f.y) / u_ground_cell;
    float dhz = ((h01 - h00) * (1.0 - f.x) + (h11 - h10) * f.x) / u_ground_cell;
    n = normalize(vec3(-dhx, 1.0, -dhz));
    return true;
}
#endif

vec3 spawn_position(in int k, in uint index, in uint gen)
{
    float a = particles_random(u_seed, index, gen, 0u);
    float b = particles_random(u_seed, index, gen, 1u);
    float c = particles_random(u_seed, index, gen, 2u);
    vec3 centre = u_emitter_center[k];
    float r = u_emitter_radius[k];
    if (u_emitter_shape[k] == PARTICLES_SHAPE_DISK) {     // uniform over the area
        vec3 n = u_emitter_normal[k];
        vec3 t = normalize(abs(n.y) < 0.9 ? cross(n, vec3(0.0, 1.0, 0.0))
                                          : cross(n, vec3(1.0, 0.0, 0.0)));
        vec3 s = cross(n, t);
        float phi = 6.28318530718 * a;
        return centre + r * sqrt(b) * (cos(phi) * t + sin(phi) * s);
    }
    if (u_emitter_shape[k] == PARTICLES_SHAPE_SPHERE) {   // uniform over the volume
        float z = 2.0 * a - 1.0;
        float phi = 6.28318530718 * b;
        vec3 dir = vec3(sqrt(max(1.0 - z * z, 0.0)) * vec2(cos(phi), sin(phi)), z);
        return centre + r * pow(c, 1.0 / 3.0) * dir;
    }
    return centre;
}

// one substep from x at offset t; k1 = the field at (x, t), already evaluated
vec3 advance(in vec3 x, in float t, in float h, in vec3 k1)
{
#if PARTICLES_INTEGRATOR == PARTICLES_EULER
    return x + h * k1;
#elif PARTICLES_INTEGRATOR == PARTICLES_RK2
    vec3 k2 = particles_field(x + 0.5 * h * k1, t + 0.5 * h);
    return x + h * k2;
#else
    vec3 k2 = particles_field(x + 0.5 * h * k1, t + 0.5 * h);
    vec3 k3 = particles_field(x + 0.5 * h * k2, t + 0.5 * h);
    vec3 k4 = particles_field(x + h * k3, t + h);
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
#endif
}

// keep x out of the solids: pushed out along the SDF gradient to the surface + skin; then
// above the ground: below it, pushed out along its normal by the distance to its tangent
// plane (+ skin)
void collide(inout vec3 x)
{
    if (u_occluder_count > 0) {
        float d = occluders_sdf(x);
        if (d < 0.0) x -= (d - PARTICLES_SKIN) * occluders_normal(x);
    }
#ifdef PARTICLES_GROUND
    float h;
    vec3 n;
    if (ground_at(x, h, n) && x.y < h) {
        x -= ((x.y - h) * n.y - PARTICLES_SKIN) * n;     // along the normal: it slides
        float h2;
        vec3 n2;
        // on a curved or steep ground the tangent plane's point can still be below the
        // ground at its new (x, z): lifted straight up onto it
        if (ground_at(x, h2, n2) && x.y < h2 + PARTICLES_SKIN) x.y = h2 + PARTICLES_SKIN;
        atomicAdd(ground_contacts, 1u);
    }
#endif
}

bool finite3(in vec3 v) { return !(any(isnan(v)) || any(isinf(v))); }

// the step of particle `index` from (pos_age, vel_life, generation): the next state
void particles_step(in vec4 pos_age, in vec4 vel_life, in uint generation, in uint index,
                    out vec4 next_pos_age, out vec4 next_vel_life, out uint next_gen)
{
    int i = int(index);
    int k = particle_emitter(i);
    vec3 x = pos_age.xyz;
    vec3 v = vel_life.xyz;
    float life = vel_life.w;
    float age = pos_age.w + u_dt;
    uint gen = generation;
    bool born_now = pos_age.w < 0.0 && age >= 0.0;
    // one spawn position per step (generation gen + 1) for whichever rule needs it: llvmpipe's
    // vertex stage runs every branch for every particle, so each call site costs ~3 ms/200k
#ifdef PARTICLES_PROFILE_NO_SPAWN
    vec3 fresh = u_emitter_center[k];     // a profile's variant only (studies/profile.py)
#else
    vec3 fresh = spawn_position(k, index, gen + 1u);
#endif
    bool bad_life = isnan(life) || isinf(life);
    bool bad = !(finite3(x) && finite3(v)) || isnan(age) || isinf(age) || bad_life;
    bool dead = !bad && age >= life;
    if (bad) {
        atomicAdd(nan_respawns, 1u);
        age = 0.0;
    }
    if (bad_life) life = u_emitter_life[k];
    if (dead) age = life > 0.0 ? mod(age, life) : 0.0;
    bool renewed = bad || dead || born_now;
    if (renewed) {
        gen += 1u;
        x = fresh;
        v = vec3(0.0);
    }
    if (age >= 0.0) {
        float lived = min(u_dt, age);            // time since birth within this step
        float t = u_dt - lived;                  // offset of the start within the step
        if (lived > 0.0) {
            vec3 start = x;
            vec3 k1 = particles_field(x, t);      // also the first substep's first stage
            float speed = length(k1);
            int n = 1;
            if (u_cfl_length > 0.0) {
                float want = ceil(speed * lived / u_cfl_length);
                // a NaN field: clamp() of NaN is undefined in GLSL (llvmpipe gave 1); take
                // the cap, as +inf does (the particle breaks and respawns below either way)
                if (isnan(want)) want = float(u_max_substeps);
                n = int(clamp(want, 1.0, float(u_max_substeps)));
            }
            float h = lived / float(n);
            for (int s = 0; s < PARTICLES_MAX_SUBSTEPS; ++s) {
                if (s >= n) break;
                float ts = t + float(s) * h;
                if (s > 0) k1 = particles_field(x, ts);
                x = advance(x, ts, h, k1);
                collide(x);
            }
            v = (x - start) / lived;
            if (n > 1) {                // atomics cost ~8 ms per 200k on llvmpipe: only
                atomicMax(max_substeps_used, uint(n));     // the particles that substep
                atomicAdd(substeps_total, uint(n - 1));    // count (extra substeps)
            }
            if (!(finite3(x) && finite3(v))) {       // broke: back to the same fresh spawn
                atomicAdd(nan_respawns, 1u);
                if (!renewed) gen += 1u;
                age = 0.0;
                x = fresh;
                v = vec3(0.0);
            }
        }
    }
    next_pos_age = vec4(x, age);
    next_vel_life = vec4(v, life);
    next_gen = gen;
}

#endif  // PARTICLES_STEP_GLSL
